"""`teleoplog retarget` and `teleoplog track`: human log -> references -> IK (S1)."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog_cli.commands.batch import batch_options, run_batch
from teleoplog_cli.options import NON_NEGATIVE_COUNT, SCALE, apply_options, output_file

_MODEL = click.option("--model", "model_name", default="iCubGazeboV2_7", show_default=True,
                      help="icub-models robot.")
_JSON = click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")


def _retarget_options(function):
    """The options shared by `retarget` and `batch retarget`."""
    options = [
        _MODEL,
        click.option("--topic", default=None,
                     help="Segment topic (default: /operator/segments)."),
        click.option("--hand-scale", type=SCALE, default=0.4,
                     show_default=True, help="Scaling of the hands' translations."),
        click.option("--waist-scale", type=SCALE,
                     default=0.4, show_default=True,
                     help="Scaling of the waist height's changes."),
        click.option("--com-anchor", type=click.Choice(["initial", "absolute"]),
                     default="initial", show_default=True,
                     help="CoM rebuilt relative to the first sample, or absolute."),
    ]
    return apply_options(function, options)


def _track_options(function):
    """The options shared by `track` and `batch track`."""
    options = [
        _MODEL,
        click.option("--topic", default=None,
                     help="Named-vector topic to track (default: /operator/reference)."),
        click.option("--settle-ticks", type=NON_NEGATIVE_COUNT, default=300,
                     show_default=True,
                     help="IK ticks bringing the home posture onto the first reference."),
        click.option("--support", type=click.Choice(["com", "zmp"]), default="com",
                     show_default=True,
                     help="Balance rows: static CoM projection, or also the ZMP."),
    ]
    return apply_options(function, options)


@click.command()
@click.argument("human_log", type=click.Path(path_type=Path))
@click.option("--out", required=True, callback=output_file,
              help="Output MCAP: the references on /operator/reference.")
@_retarget_options
@_JSON
def retarget(human_log: Path, out: Path, model_name: str, topic: str | None, hand_scale: float,
             waist_scale: float, com_anchor: str, as_json: bool) -> None:
    """Retarget HUMAN_LOG's Xsens segments to robot references (S2, 0.4 scaling, CoM offset)."""
    import numpy as np

    from teleoplog import strict_json
    from teleoplog.retarget import RetargetConfig
    from teleoplog.retarget.logs import retarget_log

    config = RetargetConfig(hand_scale=hand_scale, waist_scale=waist_scale,
                            com_anchor=com_anchor)
    path, reference = retarget_log(human_log, out, model_name, config, topic)
    ranges = {c: float(v) for c, v in zip(reference.channels, np.ptp(reference.values, axis=0),
                                          strict=True)}
    if as_json:
        click.echo(strict_json.dumps({"out": str(path), "samples": len(reference.stamps_ns),
                               "ranges": ranges}, indent=2))
        return
    click.echo(f"{path}: {len(reference.stamps_ns)} references; hands move up to "
               f"{max(ranges[c] for c in ranges if '_hand_' in c) * 100:.1f} cm, torso pitch "
               f"{ranges['torso_pitch']:.2f} rad")


@click.command()
@click.argument("reference_log", type=click.Path(path_type=Path))
@click.option("--out", required=True, callback=output_file,
              help="Output MCAP: joint states, achieved references, IK status, frames.")
@_track_options
@_JSON
def track(reference_log: Path, out: Path, model_name: str, topic: str | None,
          settle_ticks: int, support: str, as_json: bool) -> None:
    """Track REFERENCE_LOG with the whole-body IK (S1); write what the robot did."""
    from teleoplog import strict_json
    from teleoplog.control import IKConfig
    from teleoplog.control.track import track_log

    path, summary = track_log(reference_log, out, model_name, IKConfig(support_method=support),
                              topic, settle_ticks)
    if as_json:
        click.echo(strict_json.dumps(summary, indent=2))
        return
    click.echo(f"{path}: {summary['ticks']} ticks ({summary['duration_s']:.2f} s); hand RMS "
               f"{summary['hand_rms_m'] * 1000:.1f} mm, CoM x error <= "
               f"{summary['com_x_max_error_m'] * 1000:.3f} mm, feet drift <= "
               f"{summary['sole_max_drift_m'] * 1000:.3f} mm, {summary['relaxed_ticks']} "
               f"relaxed ticks")

@click.command(name="retarget")
@batch_options
@_retarget_options
@click.pass_context
def batch_retarget(ctx: click.Context, paths: tuple[Path, ...], out: Path, workers: int,
                   scheduler: str | None, force: bool, model_name: str, topic: str | None,
                   hand_scale: float, waist_scale: float, com_anchor: str) -> None:
    """Retarget every human log of PATHS into OUT (same layout); exit 1 if any failed."""
    from teleoplog.retarget import RetargetConfig
    from teleoplog.retarget.logs import retarget_job

    config = RetargetConfig(hand_scale=hand_scale, waist_scale=waist_scale,
                            com_anchor=com_anchor)
    ctx.exit(run_batch("retarget", "retargeted", retarget_job, paths, out,
                       {"model": model_name, "topic": topic, "config": config.to_dict()},
                       workers, scheduler, force))


@click.command(name="track")
@batch_options
@_track_options
@click.pass_context
def batch_track(ctx: click.Context, paths: tuple[Path, ...], out: Path, workers: int,
                scheduler: str | None, force: bool, model_name: str, topic: str | None,
                settle_ticks: int, support: str) -> None:
    """Track every reference log of PATHS into OUT (same layout); exit 1 if any failed."""
    from teleoplog.control import IKConfig
    from teleoplog.control.track import track_job

    config = IKConfig(support_method=support)
    ctx.exit(run_batch("track", "tracked", track_job, paths, out,
                       {"model": model_name, "topic": topic, "settle_ticks": settle_ticks,
                        "config": config.to_dict()}, workers, scheduler, force))


COMMANDS = [retarget, track]
BATCH_COMMANDS = [batch_retarget, batch_track]
