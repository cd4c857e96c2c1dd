"""Progress on stderr: a bar for a person at a terminal; off a terminal (a log file, CI,
a pipe) one line a minute while a long stage lasts, so that a long command is never
silent for minutes, and nothing at all for a command done within the minute.

:class:`StageProgress` follows a command made of stages (``stage(label, total)``, then
``step()`` as each of its ``total`` units is done):

- at a terminal: the stage's label (if ``announce``), then a click progress bar;
- elsewhere: the label (if ``announce``) when the stage starts, then every
  ``interval_s`` (60 s) a line such as ``replaying 41 test motions ...: 23/82 (28 %),
  1m00s in this stage, 3m12s in all``, from a background thread, so that a line comes
  even when a single step takes minutes.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

import click

HEARTBEAT_INTERVAL_S = 60.0
"""Seconds between two progress lines off a terminal."""


def _duration(seconds: float) -> str:
    minutes, seconds = divmod(int(seconds), 60)
    return f"{minutes}m{seconds:02d}s"


class StageProgress:
    """Stage lines, bars at a terminal and one line a minute elsewhere (see the module).

    ``announce``: print each stage's label as it starts (`demo` and `eval` do; `replay`
    and `batch`, whose stderr holds only errors and warnings in a pipeline, do not, and
    speak off a terminal only once a stage has lasted ``interval_s``).
    """

    def __init__(self, announce: bool = True, interval_s: float = HEARTBEAT_INTERVAL_S,
                 stream: TextIO | None = None, terminal: bool | None = None) -> None:
        self.announce = announce
        self.interval_s = interval_s
        self.stream = stream if stream is not None else sys.stderr
        self.terminal = self.stream.isatty() if terminal is None else terminal
        self.label = ""
        self.total = 0
        self.done = 0
        self._bar = None
        self._lock = threading.Lock()
        self._started = time.monotonic()
        self._stage_started = self._started
        self._stop = threading.Event()
        self._heartbeat: threading.Thread | None = None

    def __enter__(self) -> StageProgress:
        return self

    def __exit__(self, *_exc) -> None:
        self.finish()

    def stage(self, label: str, total: int = 0) -> None:
        """A new stage of ``total`` steps (0: no count); ends the previous one."""
        self._end_bar()
        with self._lock:
            self.label, self.total, self.done = label, total, 0
            self._stage_started = time.monotonic()
        if self.announce:
            click.echo(label, file=self.stream)
        if self.terminal:
            if total:
                self._bar = self._new_bar(total)
        elif self._heartbeat is None and self.interval_s > 0:
            self._heartbeat = threading.Thread(target=self._beat, name="teleoplog-progress",
                                               daemon=True)
            self._heartbeat.start()

    def step(self, steps: int = 1) -> None:
        """``steps`` more units of the current stage are done."""
        with self._lock:
            self.done += steps
        if self._bar is not None:
            self._bar.update(steps)

    def set_total(self, total: int) -> None:
        """The current stage's count, once known (a replay learns it from its log)."""
        with self._lock:
            self.total = total
        if self._bar is not None:
            self._bar.length = total
        elif self.terminal and total:
            self._bar = self._new_bar(total)

    def echo(self, text: str) -> None:
        """A line for a person at a terminal only (e.g. the files written)."""
        if self.terminal:
            click.echo(text, file=self.stream)

    def finish(self) -> None:
        """End the bar and the heartbeat (idempotent)."""
        self._end_bar()
        self._stop.set()
        if self._heartbeat is not None:
            self._heartbeat.join(timeout=1.0)
            self._heartbeat = None

    def status_line(self) -> str:
        """Where the command is: stage, count, time in the stage and in all."""
        now = time.monotonic()
        with self._lock:
            label, total, done = self.label, self.total, self.done
            in_stage = now - self._stage_started
        count = f": {done}/{total} ({100 * done // total} %)" if total else ""
        return (f"{label}{count}, {_duration(in_stage)} in this stage, "
                f"{_duration(now - self._started)} in all")

    def _beat(self) -> None:
        while not self._stop.wait(self.interval_s):
            if self.label:
                click.echo(self.status_line(), file=self.stream)

    def _new_bar(self, total: int):
        bar = click.progressbar(length=total, file=self.stream,
                                label=None if self.announce else self.label)
        bar.render_progress()
        return bar

    def _end_bar(self) -> None:
        if self._bar is not None:
            self._bar.render_finish()
            self._bar = None
