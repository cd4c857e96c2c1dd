"""Option callbacks shared by the commands."""

from __future__ import annotations

from pathlib import Path

import click


def output_file(ctx: click.Context, _param: click.Parameter, value: str | None) -> Path | None:
    """An ``--out`` (or ``--rrd``) that names a file: refused if it ends in a separator, is
    a folder or a symbolic link, or is in a folder that does not exist (a typo in the
    folder's name would otherwise make folders; the TeleoplogError becomes the usual
    one-line error).

    Its lock is taken at once, for as long as the command runs: a second command writing
    the same file is refused when it starts (naming this one's PID), not after its work;
    the writer inside the command joins this lock."""
    if value is None:
        return None
    from teleoplog.atomic import check_output_file
    from teleoplog.errors import ConfigError
    from teleoplog.output_lock import OutputLock

    path = check_output_file(value)
    folder = path.parent
    if not folder.is_dir():
        state = "is not a folder" if folder.exists() else "does not exist"
        raise ConfigError(f"the folder {folder} of the output {path.name} {state}; "
                          f"create it first")
    lock = OutputLock(path, shared=True)
    ctx.call_on_close(lock.release)
    return path


def apply_options(function, options: list):
    """``function`` decorated by ``options`` in order (as if listed above it, first on
    top): how a group of options shared by several commands is written once."""
    for option in reversed(options):
        function = option(function)
    return function
