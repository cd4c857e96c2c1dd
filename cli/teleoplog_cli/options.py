"""Option callbacks and the bounded number types shared by the commands.

Every numeric option of every command is one of the types below, with the documented
range of its kind (docs/hardening.md#limits): a number outside it (or not finite) is
refused by click before the command runs, as one line and exit code 2, instead of
reaching an allocation, a 32-bit field or a division it would break.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import click

from teleoplog.errors import ConfigError


def output_file(ctx: click.Context, _param: click.Parameter, value: str | None) -> Path | None:
    """An ``--out`` (or ``--rrd``) that names a file: refused if it ends in a separator, is
    a folder or a symbolic link, would be inside a file (``file.mcap/x.mcap``), or is in a
    folder that does not exist (a typo in the folder's name would otherwise make folders;
    the TeleoplogError becomes the usual one-line error).

    Its lock is taken at once, for as long as the command runs: a second command writing
    the same file is refused when it starts (naming this one's PID), not after its work;
    the writer inside the command joins this lock."""
    if value is None:
        return None
    from teleoplog.files.atomic import check_output_file
    from teleoplog.files.lock import OutputLock

    path = check_output_file(value)
    _check_parents_are_folders(path, "output")
    folder = path.parent
    if not folder.is_dir():
        raise ConfigError(f"the folder {folder} of the output {path.name} does not exist; "
                          f"create it first")
    lock = OutputLock(path, shared=True)
    ctx.call_on_close(lock.release)
    return path


def _check_parents_are_folders(path: Path, what: str) -> None:
    """The nearest existing one of ``path``'s parents is a folder (ConfigError if a file)."""
    parent = next((p for p in path.parents if os.path.lexists(p)), None)
    if parent is not None and not parent.is_dir():
        raise ConfigError(f"the {what} {path} would be inside {parent}, which is a file, "
                          "not a folder")


def output_folder(_ctx: click.Context, _param: click.Parameter, value) -> Path | None:
    """An ``--out`` that names a folder (made if missing): refused if it, or the nearest of
    its parents that exists, is not a folder (``--out FILE``, ``file.mcap/x``)."""
    if value is None:
        return None
    path = Path(value)
    if os.path.lexists(path) and not path.is_dir():
        raise ConfigError(f"the output folder {path} is a file, not a folder")
    _check_parents_are_folders(path, "output folder")
    return path


def apply_options(function, options: list):
    """``function`` decorated by ``options`` in order (as if listed above it, first on
    top): how a group of options shared by several commands is written once."""
    for option in reversed(options):
        function = option(function)
    return function


class BoundedFloat(click.ParamType):
    """A finite float in ``[low, high]`` (``low`` excluded when ``low_open``), with a unit."""

    name = "float"

    def __init__(self, low: float, high: float, unit: str = "", *,
                 low_open: bool = False) -> None:
        self.low, self.high, self.unit, self.low_open = low, high, unit, low_open

    @property
    def range_text(self) -> str:
        """The range as the error message and the docs say it, e.g. ``0 < x <= 60 s``."""
        low = "<" if self.low_open else "<="
        unit = f" {self.unit}" if self.unit else ""
        return f"{self.low:g} {low} x <= {self.high:g}{unit}"

    def convert(self, value, param, ctx) -> float:  # noqa: D102
        if isinstance(value, float) and self._inside(value):
            return value
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if not self._inside(number):
            self.fail(f"{value} is outside the range {self.range_text}", param, ctx)
        return number

    def _inside(self, number: float) -> bool:
        if not math.isfinite(number) or number > self.high:
            return False
        return number > self.low if self.low_open else number >= self.low

    def get_metavar(self, param, ctx=None) -> str:  # noqa: D102 - click 8.1 and 8.2
        return f"[{self.range_text}]".replace(" x ", " ").replace(" ", "")


class BoundedInt(click.IntRange):
    """A whole number in ``[low, high]`` (click's IntRange, named like BoundedFloat)."""

    def __init__(self, low: int, high: int) -> None:
        super().__init__(min=low, max=high)


SECONDS_LIMIT = 3600.0
"""The longest delay, buffer, interval or time constant an option takes: 1 h."""

DELAY_S = BoundedFloat(0.0, 60.0, "s")
"""A delay, a jitter buffer or a time constant: 0 to 60 s (a round trip far beyond any
teleoperation; the tick loops' own limit is 24 h, :data:`teleoplog.timebase.MAX_SPAN_S`)."""
TIME_OFFSET_S = BoundedFloat(-7 * 24 * 3600.0, 7 * 24 * 3600.0, "s")
"""A time within a log, from its start (``--start``, ``--end``): a week either way."""
INTERVAL_S = BoundedFloat(0.01, SECONDS_LIMIT, "s")
"""A period between two periodic actions (a HELLO, a flush): 10 ms to 1 h."""
DURATION_S = BoundedFloat(0.001, 7 * 24 * 3600.0, "s")
"""A recording's duration: 1 ms to a week."""
STREAM_RATE_HZ = BoundedFloat(1.0, 1000.0, "Hz")
"""The rate of a live stream's packets: 1 to 1000 Hz (the paper's is 100 Hz)."""
SAMPLE_RATE_HZ = BoundedFloat(0.01, 100_000.0, "Hz")
"""The sample rate of imported files: 0.01 Hz to 100 kHz."""
CAMERA_RATE_HZ = BoundedFloat(0.01, 1000.0, "Hz")
"""A camera's frame rate: 0.01 to 1000 Hz."""
SPEED = BoundedFloat(0.001, 10_000.0)
"""How many times faster than real time: 0.001 to 10,000."""
TIMESTEP_S = BoundedFloat(1e-5, 0.01, "s")
"""A physics step: 10 us to one 10 ms tick."""
SCALE = BoundedFloat(0.001, 100.0)
"""A scale factor: 0.001 to 100."""
PHASE_WIDTH = BoundedFloat(1e-4, 10.0, "phase units")
"""A basis width in phase units (the phase runs 0 to 1): 1e-4 to 10."""
RIDGE = BoundedFloat(0.0, 1e6)
"""A ridge (regularisation) factor: 0 to 1e6."""
SPEED_M_S = BoundedFloat(1e-4, 100.0, "m/s")
"""A Cartesian speed: 0.1 mm/s to 100 m/s."""
TOLERANCE = BoundedFloat(0.0, 1e12)
"""A relative tolerance: 0 to 1e12."""

WORKERS = BoundedInt(1, 256)
"""Worker processes: 1 to 256 (and never more than the jobs)."""
SEED = BoundedInt(0, 2**63 - 1)
"""A random seed: a whole number from 0 to 2**63 - 1."""
COUNT = BoundedInt(1, 1_000_000)
"""A number of motions, epochs, seeds...: 1 to 1,000,000."""
NON_NEGATIVE_COUNT = BoundedInt(0, 1_000_000)
"""A number of ticks or demonstrations that may be 0: 0 to 1,000,000."""
BASIS_FUNCTIONS = BoundedInt(2, 1000)
"""Radial basis functions per ProMP: 2 to 1000."""

BOUNDED_TYPES = {name: value for name, value in dict(globals()).items()
                 if isinstance(value, BoundedFloat | BoundedInt)}
"""Every shared range by name (docs/hardening.md lists them; a test checks it does)."""
