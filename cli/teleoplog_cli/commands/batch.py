"""`teleoplog batch`: one command over every log of folders, on a process pool or Dask.

The subcommands live beside their single-log commands (`batch replay` in replay.py,
`batch retarget` and `batch track` in control.py, each module's ``BATCH_COMMANDS``) and
share :func:`run_batch`; they are imported only when used (``BATCH_MODULES``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from teleoplog_cli.lazy import LazyGroup
from teleoplog_cli.options import WORKERS, apply_options, output_folder
from teleoplog_cli.progress import StageProgress

BATCH_MODULES = {"replay": "replay", "retarget": "control", "track": "control"}
"""`batch` subcommand -> its module in teleoplog_cli/commands/ (listed in BATCH_COMMANDS)."""


@click.group(cls=LazyGroup, lazy_commands=BATCH_MODULES, attribute="BATCH_COMMANDS")
def batch() -> None:
    """Run a command over every log of folders, in parallel."""


def batch_options(function):
    """PATHS, --out, --workers, --scheduler and --force: what every batch command takes."""
    options = [
        click.argument("paths", nargs=-1, required=True, type=click.Path(path_type=Path)),
        click.option("--out", type=click.Path(path_type=Path), required=True,
                     callback=output_folder,
                     help="Output folder (the inputs' layout below their folders)."),
        click.option("--workers", type=WORKERS, default=1, show_default=True,
                     help="Local worker processes."),
        click.option("--scheduler", default=None,
                     help="A Dask scheduler address (needs the 'cluster' extra)."),
        click.option("--force", is_flag=True, help="Redo outputs that already exist."),
    ]
    return apply_options(function, options)


def run_batch(name: str, done: str, job: Callable[[Path, Path, dict[str, Any]], Any],
              paths: tuple[Path, ...], out: Path, options: dict[str, Any], workers: int,
              scheduler: str | None, force: bool,
              warning: Callable[[Path, Any], str | None] | None = None) -> int:
    """Run ``job`` over every log of ``paths`` into ``out``; print the failures (and each
    result's ``warning``) and a count line; return the exit code (1 if any failed)."""
    from teleoplog.batch import check_workers, is_complete_log, plan_jobs, run_jobs
    from teleoplog.data.files import find_logs

    check_workers(workers)
    jobs = plan_jobs(find_logs(paths), list(paths), out, options)
    out.mkdir(parents=True, exist_ok=True)  # an output folder it cannot make fails first
    with StageProgress(announce=False) as progress:
        progress.stage(f"batch {name}: {len(jobs)} logs", len(jobs))
        results = run_jobs(job, jobs, workers=workers, scheduler=scheduler, force=force,
                           on_result=lambda _result: progress.step(), complete=is_complete_log)
    for result in results:
        message = warning(result.job.source, result.value) if warning and result.value else None
        if message:
            click.echo(f"teleoplog: warning: {message}", err=True)
    failures = [r for r in results if r.status == "failed"]
    for result in failures:  # the message names the file already when it comes from a log
        where = "" if str(result.job.source) in result.message else f"{result.job.source}: "
        click.echo(f"failed: {where}{result.message}", err=True)
    counts = {s: sum(r.status == s for r in results) for s in ("done", "skipped")}
    click.echo(f"{counts['done']} {done}, {counts['skipped']} already complete, "
               f"{len(failures)} failed")
    return 1 if failures else 0


COMMANDS = [batch]
