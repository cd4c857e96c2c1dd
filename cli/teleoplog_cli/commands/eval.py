"""`teleoplog eval`: Tables S1 and S2, Fig. S7/S8 and the delay sweep on test logs."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog.predict.preset_names import PRESETS
from teleoplog.replay.config import PAPER_BACKWARD_DELAY_S, PAPER_FORWARD_DELAY
from teleoplog_cli.options import COUNT, DELAY_S, SEED, WORKERS, output_folder
from teleoplog_cli.progress import StageProgress


@click.command("eval")
@click.argument("paths", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--model", type=click.Path(path_type=Path), required=True,
              help="The ProMP model (`teleoplog train`) of the predictor.")
@click.option("--json", "fmt", flag_value="json", help="Print the report as JSON.")
@click.option("--markdown", "fmt", flag_value="markdown", help="Print Markdown tables.")
@click.option("--csv", "fmt", flag_value="csv", help="Print one CSV row per table cell.")
@click.option("--out", type=click.Path(path_type=Path), default=None, callback=output_folder,
              help="Folder for report.json/.md/.csv, the figures (PNG), the Table S2 "
                   "replays and the LSTM cache.")
@click.option("--forward-delay", default=PAPER_FORWARD_DELAY, show_default=True,
              help="Forward delay model of the Table S2 replays (as `replay`).")
@click.option("--backward-delay", "backward_delay_s", type=DELAY_S,
              default=PAPER_BACKWARD_DELAY_S, show_default=True,
              help="Backward delay tau_b in s of the Table S2 replays.")
@click.option("--no-ik", is_flag=True, help="Replays skip the whole-body IK (faster).")
@click.option("--workers", type=WORKERS, default=1, show_default=True,
              help="Parallel replay processes.")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Network seed.")
@click.option("--limit", type=COUNT, default=None,
              help="Evaluate at most N test motions (taken in turn from each task).")
@click.option("--group-by", "grouping", type=click.Choice(["scenario", "task", "none"]),
              default="scenario", show_default=True, help="Rows of the tables.")
@click.option("--skip", "skipped", multiple=True, type=click.Choice(["s1", "s2", "ahead"]),
              help="Leave a part out (repeatable).")
@click.option("--horizons", default="1,2", show_default=True,
              help="Prediction horizons of Fig. S7/S8, in s.")
@click.option("--train", "train_paths", multiple=True, type=click.Path(path_type=Path),
              help="LSTM training logs [default: the model's training files].")
@click.option("--no-lstm", is_flag=True, help="Leave the LSTM baseline out.")
@click.option("--lstm-epochs", type=COUNT, default=100, show_default=True)
@click.option("--lstm-seeds", type=COUNT, default=10, show_default=True)
@click.option("--sweep", default=None,
              help="Delay sweep over mean round trips START:STOP:STEP in s (e.g. "
                   "0.2:4.0:0.2); --no-ik and --sweep-limit recommended.")
@click.option("--sweep-limit", type=COUNT, default=None,
              help="Motions in the sweep [default: --limit].")
@click.option("--preset", type=click.Choice(PRESETS), default="default", show_default=True,
              help="paper: the paper's S1 and S17-S29 as printed (docs/architecture.md).")
def eval_command(paths: tuple[Path, ...], model: Path, fmt: str | None, out: Path | None,
                 forward_delay: str, backward_delay_s: float, no_ik: bool, workers: int,
                 seed: int, limit: int | None, grouping: str, skipped: tuple[str, ...],
                 horizons: str, train_paths: tuple[Path, ...], no_lstm: bool,
                 lstm_epochs: int, lstm_seeds: int, sweep: str | None,
                 sweep_limit: int | None, preset: str) -> None:
    """Evaluate MODEL's predictions on test LOGS or folders: Table S1 (error after observing
    part of a motion), Table S2 (feedback error with and without compensation), Fig. S7/S8
    (point predicted 1 s / 2 s ahead: ProMP, LSTM, constant velocity, delayed) and an
    optional delay sweep."""
    from teleoplog.analysis.ahead import AheadConfig
    from teleoplog.analysis.evaluation import PARTS, EvalConfig, run_evaluation
    from teleoplog.analysis.feedback import parse_sweep
    from teleoplog.analysis.lstm import LSTMConfig
    from teleoplog.analysis.render import RENDERERS, write_report
    from teleoplog.errors import ConfigError
    from teleoplog.replay.config import ReplayConfig

    try:
        horizon_values = tuple(float(h) for h in horizons.split(",") if h.strip())
    except ValueError:
        raise ConfigError(f"bad --horizons {horizons!r}: use e.g. 1,2") from None
    config = EvalConfig(
        replay=ReplayConfig.preset(preset, forward_delay=forward_delay,
                                   backward_delay_s=backward_delay_s, ik=not no_ik, seed=seed),
        grouping=grouping, limit=limit, workers=workers,
        parts=tuple(p for p in PARTS if p not in skipped),
        ahead=AheadConfig(horizons_s=horizon_values),
        lstm=None if no_lstm else LSTMConfig(epochs=lstm_epochs, n_seeds=lstm_seeds),
        sweep_s=parse_sweep(sweep) if sweep else (), sweep_limit=sweep_limit)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)  # an output folder it cannot make fails first
    progress = StageProgress()
    with progress:
        report = run_evaluation(paths, model, config, out_dir=out,
                                train_paths=train_paths or None, on_stage=progress.stage,
                                tick=progress.step)
    if out is not None:
        for path in write_report(report, out):
            progress.echo(f"wrote {path}")
    click.echo(RENDERERS[fmt or "text"](report), nl=fmt == "json")


@click.command("results")
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="The Markdown page (its images go to images/results/ beside it) "
                   "[default: docs/results.md; with --preset paper docs/results-paper.md].")
@click.option("--work", type=click.Path(path_type=Path), default=None,
              callback=output_folder,
              help="Models, replays, reports and the LSTM cache [default: results_work; "
                   "with --preset paper results_work_paper].")
@click.option("--sample-logs", type=click.Path(path_type=Path), default=None,
              help="The sample datasets [default: the source tree's sample_logs/].")
@click.option("--workers", type=WORKERS, default=2, show_default=True)
@click.option("--quick", is_flag=True, help="A fast smoke version (few motions, short LSTM, "
                                            "two sweep points, no IK).")
@click.option("--preset", type=click.Choice(PRESETS), default="default", show_default=True,
              help="paper: the paper's S1 and S17-S29 as printed (docs/architecture.md).")
@click.option("--real-motion/--no-real-motion", default=None,
              help="The section on the shared Xsens recordings (about a minute; a line "
                   "saying why when they are absent) [default: on; off with --quick].")
def results_command(out: Path | None, work: Path | None, sample_logs: Path | None,
                    workers: int, quick: bool, preset: str, real_motion: bool | None) -> None:
    """Evaluate the three sample datasets and write the results page (docs/results.md),
    next to the paper's Tables S1 and S2 (about 10 minutes on 2 cores)."""
    from teleoplog.analysis.results import ResultsConfig, generate_results
    from teleoplog.demo import sample_logs_dir

    suffix = "" if preset == "default" else f"-{preset}"
    out = out or Path(f"docs/results{suffix}.md")
    work = work or Path(f"results_work{suffix.replace('-', '_')}")
    logs = sample_logs or sample_logs_dir()
    config = (ResultsConfig.quick(logs, work, workers, preset, bool(real_motion)) if quick
              else ResultsConfig(logs, work, workers, preset=preset,
                                 real_motion=real_motion is not False))
    with StageProgress() as progress:
        path = generate_results(out, config, progress.stage, progress.step)
    click.echo(f"wrote {path}")


COMMANDS = [eval_command, results_command]
