"""Progress bars on stderr, only for a person at a terminal: a pipeline's stderr holds
nothing but errors and warnings, one line each."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

import click


class NoBar:
    """Stands in for a progress bar when stderr is not a terminal (logs, pipes, tests)."""

    length = 0
    pos = 0

    def update(self, steps: int) -> None:
        self.pos += steps

    def render_finish(self) -> None:
        pass


def new_bar(length: int, label: str | None = None):
    """A started progress bar of ``length`` steps (a NoBar off a terminal); the caller
    ends it with ``render_finish()``."""
    if sys.stderr.isatty():
        return click.progressbar(length=length, label=label, file=sys.stderr)
    return NoBar()


@contextlib.contextmanager
def progress_bar(label: str, length: int) -> Iterator:
    """A progress bar of ``length`` steps for the duration of a ``with`` block."""
    if sys.stderr.isatty():
        with click.progressbar(length=length, label=label, file=sys.stderr) as bar:
            yield bar
    else:
        yield NoBar()
