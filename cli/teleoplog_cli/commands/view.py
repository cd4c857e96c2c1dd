"""`teleoplog view`: a replay output as a Rerun recording (robot, overlays, predictor state)."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog_cli.options import output_file


@click.command()
@click.argument("replay_log", type=click.Path(path_type=Path))
@click.option("--rrd", default=None, callback=output_file,
              help="Where to write the recording (default: OUT.rrd beside OUT.mcap).")
@click.option("--spawn", is_flag=True,
              help="Also open the recording in the Rerun viewer (needs a display).")
@click.option("--robot-model", default=None,
              help="icub-models robot to draw (default: the one the replay used).")
def view(replay_log: Path, rrd: Path | None, spawn: bool, robot_model: str | None) -> None:
    """Turn a replay output (`teleoplog replay ... --out OUT.mcap`) into a Rerun recording.

    The iCub's meshes animated by the joint states, the hands' and CoM's ideal, delayed,
    predicted, commanded, achieved and feedback positions, per-channel overlays and their
    errors, tau_f, tau_b, the predictor's mode, task, beta and alpha, and camera frames.
    """
    from teleoplog.viz.recording import display_available, open_viewer, write_view

    result = write_view(replay_log, rrd, robot_model=robot_model)
    click.echo(f"wrote {result.rrd} ({result.ticks} ticks"
               + ("" if result.robot_drawn else ", no robot")
               + (f", cameras: {', '.join(result.cameras)}" if result.cameras else "") + ")")
    for note in result.notes:
        click.echo(f"note: {note}")
    if not spawn:
        return
    if display_available():
        open_viewer(result.rrd)
        click.echo("opened in the Rerun viewer")
    else:
        click.echo(f"no display (DISPLAY/WAYLAND_DISPLAY unset): not opening a viewer; "
                   f"open it where there is one with `rerun {result.rrd}`")


COMMANDS = [view]
