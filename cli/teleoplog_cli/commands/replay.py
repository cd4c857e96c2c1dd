"""`teleoplog replay`, `teleoplog batch replay` and `teleoplog demo`."""

from __future__ import annotations

import math
from pathlib import Path

import click

from teleoplog.predict.preset_names import PRESETS
from teleoplog.replay.config import (
    DEFAULT_REFERENCE_LOWPASS_S,
    MESH_URIS,
    PAPER_FORWARD_DELAY,
    PREDICTORS,
    ROBOT_SIDES,
    ReplayConfig,
)
from teleoplog_cli.commands.batch import batch_options, run_batch
from teleoplog_cli.options import (
    COUNT,
    DELAY_S,
    SEED,
    WORKERS,
    apply_options,
    output_file,
    output_folder,
)
from teleoplog_cli.progress import StageProgress


def replay_options(function):
    """The options shared by `replay` and `batch replay`."""
    options = [
        click.option("--model", type=click.Path(path_type=Path),
                     help="A model from `teleoplog train` (needed by --predictor promp)."),
        click.option("--predictor", type=click.Choice(PREDICTORS), default="promp",
                     show_default=True),
        click.option("--forward-delay", default=PAPER_FORWARD_DELAY, show_default=True,
                     help="Forward delay model, e.g. 'paper:tau_fd=0.75', "
                          "'normal:mean=0.5,std=0.05', 'constant:0.3' (docs/network.md)."),
        click.option("--loss", "forward_loss", default=None,
                     help="Forward packet loss, e.g. 'bernoulli:p=0.01', "
                          "'gilbert-elliott:p=0.01,r=0.3'."),
        click.option("--duplicate", "forward_duplicate", default=None,
                     help="Probability of duplicating a packet, e.g. 0.01."),
        click.option("--delays-from", type=click.Path(path_type=Path), default=None,
                     help="Replay the forward delays recorded in a robot-side log "
                          "(`record udp`: by sequence number, with its losses) or a CSV "
                          "of delays, instead of --forward-delay (--loss and --duplicate "
                          "add to it)."),
        click.option("--backward-delay", "backward_delay_s", type=DELAY_S, default=0.75,
                     show_default=True, help="Deterministic backward delay tau_b,D in s."),
        click.option("--backward-delay-model", default=None,
                     help="A jittery backward delay model (replaces --backward-delay)."),
        click.option("--jitter-buffer", "jitter_buffer_s", type=DELAY_S, default=0.0,
                     show_default=True, help="Operator-side jitter buffer length d in s (S7)."),
        click.option("--adaptive-buffer", is_flag=True,
                     help="An adaptive jitter buffer instead of a fixed one."),
        click.option("--no-ik", is_flag=True, help="Skip the whole-body IK: the robot achieves "
                                                   "the reference exactly."),
        click.option("--no-undelayed-pass", is_flag=True,
                     help="Skip Table S2's non-delayed pass (the robot driven without delay, "
                          "one more IK step per tick): feedback RMS is then against the "
                          "operator's stream."),
        click.option("--robot-side", type=click.Choice(ROBOT_SIDES), default="kinematic",
                     show_default=True, help="simulated: MuJoCo executes the IK's commands."),
        click.option("--mesh-uris", type=click.Choice(MESH_URIS), default="file",
                     show_default=True,
                     help="How /robot_description refers to the meshes: file:// URIs of this "
                          "machine (viewers draw them) or the URDF's package:// URIs (no "
                          "machine path in the output, e.g. for golden logs)."),
        click.option("--reference-lowpass", "reference_lowpass_s", type=DELAY_S,
                     default=None, show_default=f"{DEFAULT_REFERENCE_LOWPASS_S} with the IK, "
                                                 "0 with --no-ik",
                     help="Low-pass the robot side's references with this time constant "
                          "(s): smooths the staircase a jittery network makes and the "
                          "compensation's catch-up, which a simulated robot cannot follow "
                          "(docs/simulation.md); 0: none, as in the paper."),
        click.option("--seed", type=SEED, default=0, show_default=True),
        click.option("--preset", type=click.Choice(PRESETS), default="default",
                     show_default=True,
                     help="paper: the paper's S1 and S17-S29 as printed, every documented "
                          "deviation switched back (docs/architecture.md)."),
    ]
    return apply_options(function, options)


def _config(options: dict, ctx: click.Context) -> ReplayConfig:
    delays_from = options.pop("delays_from")
    given = ctx.get_parameter_source("forward_delay") not in (
        click.core.ParameterSource.DEFAULT, click.core.ParameterSource.DEFAULT_MAP)
    if delays_from and given:
        raise click.UsageError("--delays-from and --forward-delay exclude each other (the "
                               "trace gives the forward delays; --loss and --duplicate add "
                               "to it)")
    no_ik = options.pop("no_ik")
    no_undelayed_pass = options.pop("no_undelayed_pass")
    options.pop("model")
    return ReplayConfig.preset(options.pop("preset"), **options, ik=not no_ik,
                               undelayed_pass=not no_undelayed_pass,
                               delays_from=str(delays_from) if delays_from else None)


@click.command()
@click.argument("log", type=click.Path(path_type=Path))
@click.option("--out", required=True, callback=output_file, help="Output MCAP.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@replay_options
@click.pass_context
def replay(ctx: click.Context, log: Path, out: Path, as_json: bool, **options) -> None:
    """Replay an operator LOG under a synthetic network, through predictor and IK."""
    from teleoplog import strict_json
    from teleoplog.replay.api import fall_warning, replay_log

    model = options["model"]
    config = _config(options, ctx)
    with StageProgress(announce=False) as progress:
        progress.stage(f"replay {log.name}: ticks")

        def on_tick(done: int, total: int) -> None:
            if total != progress.total:
                progress.set_total(total)
            progress.step(done - progress.done)

        _, summary = replay_log(log, out, model, config, on_tick)
    fell = fall_warning(log, summary)
    if fell:
        click.echo(f"teleoplog: warning: {fell}", err=True)
    if as_json:
        click.echo(strict_json.dumps(summary, indent=2))
        return
    rms = summary["feedback_rms"]
    hands = [c for c in rms if "hand" in c]
    click.echo(f"wrote {out}: {summary['ticks']} ticks, task {summary['task']}, "
               f"modes {summary['modes']}")
    against = {"undelayed": "the robot without delay",
               "operator": "the operator's stream"}[summary["feedback_reference"]]
    click.echo(f"feedback RMS against {against} (cm): "
               + ", ".join(f"{c} {_cm(rms[c])}" for c in hands))


def _cm(value: float | None) -> str:
    """Metres as centimetres; n/a when the feedback never met the operator's motion."""
    return "n/a" if value is None or not math.isfinite(value) else f"{value * 100:.2f}"


def _operator_line(result) -> str:
    """Against the operator's own stream: the channels the IK cannot follow even undelayed."""
    known = {c: v for c, v in result.undelayed_rms.items() if math.isfinite(v)}
    if not known:
        return "(the robot's motion without delay could not be evaluated)"
    worst = max(known, key=known.get)
    if known[worst] == 0.0:
        return "(no IK: the non-delayed motion is the operator's own)"
    from teleoplog.channels import is_cartesian

    ratios = [row["ratio"] for row in result.table_vs_operator.values()
              if math.isfinite(row["ratio"])]
    error = known[worst]
    amount = f"{error * 100:.2f} cm" if is_cartesian(worst) else f"{error:.3f} rad"
    return (f"(the non-delayed motion is the robot's without delay; the IK alone is off the "
            f"operator's stream by up to {amount} on {worst}; "
            f"against the operator's stream the ratios are {min(ratios):.2f}-{max(ratios):.2f}: "
            f"table_s2_vs_operator.json)")


@click.command(name="replay")
@batch_options
@replay_options
@click.pass_context
def batch_replay(ctx: click.Context, paths: tuple[Path, ...], out: Path, workers: int,
                 scheduler: str | None, force: bool, **options) -> None:
    """Replay every log of PATHS into OUT (same relative layout); exit 1 if any failed."""
    from teleoplog.batch import check_workers
    from teleoplog.replay.api import fall_warning, load_model, replay_job
    from teleoplog.replay.loop import check_network

    model = options["model"]
    config = _config(options, ctx)
    check_workers(workers)
    check_network(config)  # a bad delay spec is one error, not one per job
    load_model(model, config.predictor)  # a bad model is one error, not one per job
    ctx.exit(run_batch("replay", "replayed", replay_job, paths, out,
                       {"model": str(model) if model else None, "config": config.to_dict()},
                       workers, scheduler, force, warning=fall_warning))


@click.command()
@click.option("--out", type=click.Path(path_type=Path), default=Path("demo_out"),
              callback=output_folder,
              show_default=True, help="Where the model, replays and table go.")
@click.option("--workers", type=WORKERS, default=2, show_default=True)
@click.option("--seed", type=SEED, default=0, show_default=True)
@click.option("--preset", type=click.Choice(PRESETS), default="default", show_default=True,
              help="paper: the paper's S1 and S17-S29 as printed (docs/architecture.md).")
@click.option("--limit", type=COUNT, default=None,
              help="Replay at most N test motions (taken in turn from each task).")
def demo(out: Path, workers: int, seed: int, preset: str, limit: int | None) -> None:
    """Train on the sample logs, replay the test motions at 1.5 s round trip with and
    without compensation, and print a Table S2-like summary."""
    from teleoplog.analysis.render.text import format_table_s2
    from teleoplog.demo import run_demo

    out.mkdir(parents=True, exist_ok=True)  # an output folder it cannot make fails first
    with StageProgress() as progress:
        result = run_demo(out, workers=workers, seed=seed,
                          progress=lambda _result: progress.step(), on_stage=progress.stage,
                          preset=preset, limit=limit)
    click.echo(format_table_s2(result.table, "Feedback RMS against the non-delayed motion "
                               f"(mean round trip 1.5 s, {result.motions} test motions)"))
    click.echo(_operator_line(result))
    click.echo(f"task recognised in {result.recognised}/{result.motions} test motions; "
               f"outputs in {out}/")
    click.echo(f"open the Rerun recording of one motion: rerun {result.recording}")


COMMANDS = [replay, demo]
BATCH_COMMANDS = [batch_replay]
