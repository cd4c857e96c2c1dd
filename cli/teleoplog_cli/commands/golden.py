"""`teleoplog golden check|update MANIFEST`: golden-log regression tests."""

from __future__ import annotations

from pathlib import Path

import click


@click.group()
def golden() -> None:
    """Golden-log regression: replay kept cases and compare with their outputs."""


@golden.command()
@click.argument("manifest", type=click.Path(path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print every diff report as JSON.")
@click.pass_context
def check(ctx: click.Context, manifest: Path, as_json: bool) -> None:
    """Re-run every case of MANIFEST and diff it; exit 0 if all match, 1 if not."""
    from teleoplog import strict_json
    from teleoplog.analysis.golden import check_goldens

    reports = check_goldens(manifest)
    if as_json:
        click.echo(strict_json.dumps([r.to_json() for r in reports], indent=2))
    else:
        for report in reports:
            status = "ok  " if report.ok else "FAIL"
            click.echo(f"{status} {Path(report.a).name}")
            if not report.ok:
                click.echo("  " + report.format().replace("\n", "\n  "))
    ctx.exit(0 if all(r.ok for r in reports) else 1)


@golden.command()
@click.argument("manifest", type=click.Path(path_type=Path))
def update(manifest: Path) -> None:
    """Re-generate the golden outputs of MANIFEST (after reviewing the change!)."""
    from teleoplog.analysis.golden import update_goldens

    for path in update_goldens(manifest):
        click.echo(f"wrote {path}")


COMMANDS = [golden]
