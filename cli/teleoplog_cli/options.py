"""Option callbacks shared by the commands."""

from __future__ import annotations

from pathlib import Path

import click


def output_file(_ctx: click.Context, _param: click.Parameter, value: str | None) -> Path | None:
    """An ``--out`` (or ``--rrd``) that names a file: refused if it ends in a separator or
    is a folder (the TeleoplogError becomes the usual one-line error)."""
    if value is None:
        return None
    from teleoplog.atomic import check_output_file

    return check_output_file(value)


def apply_options(function, options: list):
    """``function`` decorated by ``options`` in order (as if listed above it, first on
    top): how a group of options shared by several commands is written once."""
    for option in reversed(options):
        function = option(function)
    return function
