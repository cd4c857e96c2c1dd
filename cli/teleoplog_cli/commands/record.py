"""`teleoplog record`: make logs, from the synthetic generator or from live UDP."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog.data.tasks import DATASETS
from teleoplog.data.variability_names import HUMAN, VARIABILITIES
from teleoplog_cli.lazy import LazyGroup
from teleoplog_cli.options import SEED, output_folder


@click.group(cls=LazyGroup, lazy_commands={"udp": "net"}, attribute="RECORD_SUBCOMMANDS")
def record() -> None:
    """Record operator streams as MCAP logs."""


@record.command()
@click.option("--dataset", type=click.Choice(DATASETS + ("all",)), default="multiple-tasks",
              show_default=True, help="Which of the paper's datasets (Appendix II).")
@click.option("--out", type=click.Path(path_type=Path), required=True,
              callback=output_folder,
              help="Output folder: OUT/<split>/<task>/<n>.mcap (OUT/<dataset>/... for all).")
@click.option("--seed", type=SEED, default=0, show_default=True)
@click.option("--variability", type=click.Choice(VARIABILITIES), default=HUMAN,
              show_default=True,
              help="human: the spread of human operators, calibrated on the paper's Table "
                   "S1; tidy: the generator's own variation only (the sample logs before "
                   "issue 20).")
def synth(dataset: str, out: Path, seed: int, variability: str) -> None:
    """Generate synthetic demonstrations shaped like the paper's datasets."""
    from teleoplog.data.demo_logs import write_dataset

    datasets = DATASETS if dataset == "all" else (dataset,)
    for name in datasets:
        target = out / name if dataset == "all" else out
        written = write_dataset(name, target, seed, variability)
        splits = {s: sum(1 for p in written if p.relative_to(target).parts[0] == s)
                  for s in ("train", "test")}
        click.echo(f"{name}: wrote {len(written)} logs ({splits['train']} train, "
                   f"{splits['test']} test) to {target}")


COMMANDS = [record]
