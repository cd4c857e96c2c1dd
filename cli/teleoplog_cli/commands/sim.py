"""`teleoplog simulate`: execute a log's joint commands on the MuJoCo iCub."""

from __future__ import annotations

import warnings
from pathlib import Path

import click

from teleoplog.errors import ConfigError
from teleoplog_cli.options import CAMERA_RATE_HZ, TIMESTEP_S, output_file

MAX_CAMERA_PIXELS = 4096
"""The largest camera image side (pixels) --camera-size takes."""


def _camera_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"camera size must look like 160x120, got {text!r}") from None
    if not (1 <= width <= MAX_CAMERA_PIXELS and 1 <= height <= MAX_CAMERA_PIXELS):
        raise ConfigError(f"camera size must be 1 to {MAX_CAMERA_PIXELS} pixels a side, "
                          f"got {text!r}")
    return width, height


@click.command()
@click.argument("joint_log", type=click.Path(path_type=Path))
@click.option("--out", required=True, callback=output_file,
              help="Output MCAP: what the simulated robot did (docs/simulation.md).")
@click.option("--topic", default="/robot/joint_states", show_default=True,
              help="The sensor_msgs/JointState topic holding the joint commands.")
@click.option("--cameras/--no-cameras", default=True, show_default=True,
              help="Render the head and third-person cameras.")
@click.option("--camera-rate", type=CAMERA_RATE_HZ, default=10.0, show_default=True, help="Hz.")
@click.option("--camera-size", default="160x120", show_default=True, help="WIDTHxHEIGHT.")
@click.option("--image-format", type=click.Choice(["jpeg", "png"]), default="jpeg",
              show_default=True)
@click.option("--timestep", type=TIMESTEP_S, default=0.002, show_default=True,
              help="Physics step in s (each 10 ms tick is several of them).")
@click.option("--from-home", is_flag=True,
              help="Start from the home posture instead of the first command's.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
def simulate(joint_log: Path, out: Path, topic: str, cameras: bool, camera_rate: float,
             camera_size: str, image_format: str, timestep: float, from_home: bool,
             as_json: bool) -> None:
    """Execute the joint commands of JOINT_LOG with physics; write the robot's streams."""
    from teleoplog import strict_json
    from teleoplog.sim import CameraConfig, CamerasUnavailable, ModelConfig, SimConfig
    from teleoplog.sim.robot_log import simulate_log

    width, height = _camera_size(camera_size)
    config = SimConfig(
        model=ModelConfig(timestep=timestep),
        cameras=CameraConfig(enabled=cameras, width=width, height=height, rate_hz=camera_rate,
                             image_format=image_format),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CamerasUnavailable)  # reported in the summary
        path, summary = simulate_log(joint_log, out, config, topic,
                                     start_from_first_command=not from_home)
    if as_json:
        click.echo(strict_json.dumps(summary, indent=2))
        return
    fell = (f"FELL at {summary['fall_time_ns'] / 1e9:.2f} s" if summary["fell"]
            else "stayed standing")
    click.echo(f"{path}: {summary['ticks']} ticks ({summary['duration_s']:.2f} s), {fell}; "
               f"worst tracking RMS {summary['worst_tracking_rms_rad']:.4f} rad "
               f"({summary['worst_tracking_joint']}); {summary['camera_frames']} camera frames")
    if summary["cameras_unavailable"]:
        click.echo(f"cameras skipped: {summary['cameras_unavailable']}", err=True)


COMMANDS = [simulate]
