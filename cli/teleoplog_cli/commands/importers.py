"""`teleoplog import`: other recordings into demonstration logs (docs/importers.md)."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog.data.importers.layout import DEFAULT_RATE_HZ, SPLITS
from teleoplog_cli.options import NON_NEGATIVE_COUNT, SAMPLE_RATE_HZ, output_folder

_OUT = click.option("--out", type=click.Path(path_type=Path), required=True,
                    callback=output_folder,
                    help="Output folder: OUT/<split>/<task>/<n>.mcap.")
_RATE = click.option("--rate", "rate_hz", type=SAMPLE_RATE_HZ,
                     default=DEFAULT_RATE_HZ, show_default=True,
                     help="Sample rate of the files (they hold no time column), Hz.")
_SPLIT = click.option("--split", type=click.Choice(SPLITS), default="train", show_default=True,
                      help="Split the logs are filed under.")
_TASK = click.option("--task", default=None, help="Task label (default: from the source name).")


def _report(kind: str, written: list[Path], out: Path) -> None:
    splits = {s: sum(1 for p in written if p.parts[-3] == s) for s in SPLITS}  # <split>/<task>/n
    click.echo(f"{kind}: wrote {len(written)} logs ({splits['train']} train, "
               f"{splits['test']} test) to {out}")


@click.group(name="import")
def import_group() -> None:
    """Import recordings (the paper's dataset, Xsens CSV, ROS bags, live recordings) as
    MCAP logs."""


@import_group.command()
@click.argument("sources", nargs=-1, required=True, type=click.Path(path_type=Path))
@_OUT
@_SPLIT
@click.option("--test-last", type=NON_NEGATIVE_COUNT, default=None,
              help="File the last K demonstrations of each task under test, the rest train.")
@click.option("--degrees", is_flag=True, help="N.csv postures are in degrees (default: rad).")
@_RATE
def andydata(sources: tuple[Path, ...], out: Path, split: str, test_last: int | None,
             degrees: bool, rate_hz: float) -> None:
    """The paper's dataset (Zenodo 5913573): datasetMultipleTasks|Obstacles|Goals folders."""
    from teleoplog.data.importers.andydata import import_andydata

    written = import_andydata(sources, out, split=split, test_last=test_last, degrees=degrees,
                              rate_hz=rate_hz)
    _report("andydata", written, out)


@import_group.command()
@click.argument("sources", nargs=-1, required=True, type=click.Path(path_type=Path))
@_OUT
@_RATE
@_TASK
@_SPLIT
def xsens(sources: tuple[Path, ...], out: Path, rate_hz: float, task: str | None,
          split: str) -> None:
    """Xsens MVN segment poses (pN.csv, 161 columns), files or folders, as /operator/segments."""
    from teleoplog.data.importers.xsens import import_xsens

    written = import_xsens(sources, out, rate_hz=rate_hz, task=task, split=split)
    _report("xsens", written, out)


@import_group.command()
@click.argument("bags", nargs=-1, required=True, type=click.Path(path_type=Path))
@_OUT
@click.option("--joints", default=None,
              help="Comma-separated joint order (default: the first message's).")
@click.option("--joint-topic", default=None, help="JointState topic, if the bag has several.")
@_TASK
@_SPLIT
def rosbag(bags: tuple[Path, ...], out: Path, joints: str | None, joint_topic: str | None,
           task: str | None, split: str) -> None:
    """ROS 1 (.bag) or ROS 2 (folder, .mcap) bags: JointState and TF topics."""
    from teleoplog.data.importers.rosbag import import_rosbag

    names = [j.strip() for j in joints.split(",") if j.strip()] if joints else None
    written = import_rosbag(bags, out, joints=names, joint_topic=joint_topic, task=task,
                            split=split)
    _report("rosbag", written, out)


@import_group.command()
@click.argument("sources", nargs=-1, required=True, type=click.Path(path_type=Path))
@_OUT
@click.option("--task", default=None, help="Task label (default: from the file name).")
@_SPLIT
@click.option("--topic", default=None, help="The packet topic, if the log has several.")
def received(sources: tuple[Path, ...], out: Path, task: str | None, split: str,
             topic: str | None) -> None:
    """What `record udp` received, as operator logs (one sample per packet that arrived,
    at its send stamp; losses are gaps)."""
    from teleoplog.data.importers.received import import_received

    written = import_received(sources, out, task=task, split=split, topic=topic)
    _report("received", written, out)


COMMANDS = [import_group]
