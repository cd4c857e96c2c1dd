"""SIGTERM handled like Ctrl-C: an exception that unwinds, so every output is whole or gone.

A scheduler's cancel, ``kill PID`` or a container stop sends SIGTERM; by default Python
dies at once and leaves its temporary files behind. :func:`sigterm_raises_terminated`
makes it raise :class:`Terminated` (a :class:`KeyboardInterrupt`, so every clean-up that
Ctrl-C runs runs too) in the main thread; the CLI prints ``teleoplog: terminated`` and
exits with 143 (128 + SIGTERM), as a shell reports a process ended by that signal.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

TERMINATED_EXIT_CODE = 128 + signal.SIGTERM
"""The exit code of a command ended by SIGTERM (143)."""


class Terminated(KeyboardInterrupt):
    """Raised in the main thread by SIGTERM (while :func:`sigterm_raises_terminated`)."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(f"terminated by signal {signum}")


def install_sigterm_handler() -> bool:
    """From now on, SIGTERM raises :class:`Terminated` in the main thread (only there can a
    handler be set: elsewhere nothing changes and False is returned)."""
    if threading.current_thread() is not threading.main_thread():
        return False
    signal.signal(signal.SIGTERM, _raise_terminated)
    return True


@contextlib.contextmanager
def sigterm_raises_terminated(enabled: bool = True) -> Iterator[None]:
    """For the ``with`` block, SIGTERM raises :class:`Terminated` (main thread only);
    the previous handler is put back after."""
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
