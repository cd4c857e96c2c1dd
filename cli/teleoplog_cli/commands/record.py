"""`teleoplog record`: make logs, from the synthetic generator or from live UDP."""

from __future__ import annotations

import importlib
from pathlib import Path

import click

from teleoplog.data.demo_logs import write_dataset
from teleoplog.data.synth import DATASETS
from teleoplog_cli.options import SEED, output_folder


@click.group()
def record() -> None:
    """Record operator streams as MCAP logs."""


@record.command()
@click.option("--dataset", type=click.Choice(DATASETS + ("all",)), default="multiple-tasks",
              show_default=True, help="Which of the paper's datasets (Appendix II).")
@click.option("--out", type=click.Path(path_type=Path), required=True,
              callback=output_folder,
              help="Output folder: OUT/<split>/<task>/<n>.mcap (OUT/<dataset>/... for all).")
@click.option("--seed", type=SEED, default=0, show_default=True)
def synth(dataset: str, out: Path, seed: int) -> None:
    """Generate synthetic demonstrations shaped like the paper's datasets."""
    datasets = DATASETS if dataset == "all" else (dataset,)
    for name in datasets:
        target = out / name if dataset == "all" else out
        written = write_dataset(name, target, seed)
        splits = {s: sum(1 for p in written if p.relative_to(target).parts[0] == s)
                  for s in ("train", "test")}
        click.echo(f"{name}: wrote {len(written)} logs ({splits['train']} train, "
                   f"{splits['test']} test) to {target}")


def _add_network_subcommands() -> None:
    """`record udp` lives with the network code; attach it when it is there."""
    try:
        module = importlib.import_module("teleoplog_cli.commands.net")
    except ModuleNotFoundError:
        return
    for command in getattr(module, "RECORD_SUBCOMMANDS", []):
        record.add_command(command)


_add_network_subcommands()

COMMANDS = [record]
