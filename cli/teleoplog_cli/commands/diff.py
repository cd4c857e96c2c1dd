"""`teleoplog diff`: compare two logs per topic and channel; exit 0 same, 1 different."""

from __future__ import annotations

from pathlib import Path

import click

from teleoplog_cli.options import TOLERANCE


@click.command()
@click.argument("a", type=click.Path(path_type=Path))
@click.argument("b", type=click.Path(path_type=Path))
@click.option("--topics", multiple=True, help="Only these topics (repeat or comma-separate).")
@click.option("--tolerance", "tolerances", multiple=True,
              help="ATOL (default) or PATTERN=ATOL[,RTOL]; PATTERN is a topic, a channel or "
                   "topic:channel glob. Repeatable; the last match wins.")
@click.option("--rtol", type=TOLERANCE, default=0.0, show_default=True,
              help="Default relative tolerance (of max |A| per channel).")
@click.option("--ignore-structure", is_flag=True,
              help="Accept different message counts and channel orders.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option("--all", "show_all", is_flag=True, help="List every channel, not only failures.")
@click.pass_context
def diff(ctx: click.Context, a: Path, b: Path, topics: tuple[str, ...],
         tolerances: tuple[str, ...], rtol: float, ignore_structure: bool, as_json: bool,
         show_all: bool) -> None:
    """Compare logs A and B: exit 0 within tolerance, 1 beyond, 2 on bad input."""
    from teleoplog import strict_json
    from teleoplog.analysis.diff import ToleranceRules, diff_logs, parse_topics

    report = diff_logs(a, b, parse_topics(topics), ToleranceRules.parse(tolerances, rtol),
                       check_structure=not ignore_structure)
    click.echo(strict_json.dumps(report.to_json(), indent=2) if as_json
               else report.format(show_all))
    ctx.exit(0 if report.ok else 1)


COMMANDS = [diff]
