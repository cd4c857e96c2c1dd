"""Where imported logs go, and how their names are made.

Imported logs use the generator's layout, ``OUT/<split>/<task>/<n>.mcap`` (nested in
``OUT/<dataset>/`` when one import holds several datasets), with ``n`` numbering the
demonstrations of one task and split from 0, in the order of their source numbers.
"""

from __future__ import annotations

import math
import re
from collections import defaultdict
from collections.abc import Hashable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from teleoplog.errors import ConfigError
from teleoplog.timebase import NS_PER_S

if TYPE_CHECKING:  # numpy only where stamps are made: the CLI's defaults stay light
    import numpy as np

SPLITS = ("train", "test")
DEFAULT_RATE_HZ = 100.0
"""The rate of the paper's recordings and of the replay loop (Appendix III)."""


def task_label(name: str) -> str:
    """A folder or file name as a task label (``PickBoxLow`` -> ``pick_box_low``)."""
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", name)
    label = re.sub(r"[^A-Za-z0-9]+", "_", spaced).strip("_").lower()
    if not label:
        raise ConfigError(f"cannot make a task name out of {name!r}; give one")
    return label


def check_split(split: str) -> str:
    """``split`` if it is 'train' or 'test'."""
    if split not in SPLITS:
        raise ConfigError(f"unknown split {split!r} (choose train or test)")
    return split


def check_rate(rate_hz: float) -> float:
    """A sample rate, which must be a positive finite number of hertz."""
    if not math.isfinite(rate_hz) or rate_hz <= 0:
        raise ConfigError(f"the sample rate must be positive, got {rate_hz} Hz")
    return float(rate_hz)


def sample_stamps_ns(count: int, rate_hz: float) -> np.ndarray:
    """Stamps of ``count`` samples at ``rate_hz`` from 0: ``round(i * 1e9 / rate)`` ns."""
    import numpy as np

    return np.rint(np.arange(count) * (NS_PER_S / check_rate(rate_hz))).astype(np.int64)


def number_within_groups(keys: Sequence[Hashable]) -> list[int]:
    """0, 1, 2... within each group of equal keys, in the order given."""
    seen: dict[Hashable, int] = defaultdict(int)
    numbers = []
    for key in keys:
        numbers.append(seen[key])
        seen[key] += 1
    return numbers


def log_path(out_dir: Path, split: str, task: str, repetition: int,
             dataset: str | None = None) -> Path:
    """``out_dir[/dataset]/<split>/<task>/<repetition>.mcap``."""
    base = Path(out_dir) / dataset if dataset else Path(out_dir)
    return base / split / task / f"{repetition}.mcap"


def natural_key(path: Path) -> tuple:
    """Sort key putting ``p2.csv`` before ``p10.csv``."""
    parts = re.split(r"(\d+)", str(path))
    return tuple(int(p) if p.isdigit() else p for p in parts)
