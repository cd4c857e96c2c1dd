"""`teleoplog info`: what a log or a folder of logs holds."""

from __future__ import annotations

from pathlib import Path

import click


@click.command()
@click.argument("paths", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print a JSON list, one object per file.")
@click.option("--check", is_flag=True,
              help="Read and check every chunk (CRC-32), not only the file's summary.")
def info(paths: tuple[Path, ...], as_json: bool, check: bool) -> None:
    """Topics, types, counts, rates, duration and metadata of MCAP logs (files or folders).

    A finished log is described from its summary and indexes, without reading its
    chunks; --check reads them all and reports any that is damaged.
    """
    from teleoplog.data.files import find_logs
    from teleoplog.log.summary import format_summary, summarize

    summaries = [summarize(p, check=check) for p in find_logs(paths)]
    if as_json:
        from teleoplog import strict_json

        click.echo(strict_json.dumps(summaries, indent=2))
        return
    for summary in summaries:
        click.echo(format_summary(summary))
    if len(summaries) > 1:
        total = sum(s["duration_s"] for s in summaries)
        click.echo(f"{len(summaries)} logs, {total:.1f} s in all")


COMMANDS = [info]
