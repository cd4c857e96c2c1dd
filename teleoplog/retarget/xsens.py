"""Xsens MVN segment exports (``pN.csv``) as a :class:`HumanMotion`.

The CSV layout and its checks live with the importer
(:func:`teleoplog.data.importers.xsens.read_xsens_segments`); this only changes the
container, so a file reads the same way whether it is imported or retargeted directly.
"""

from __future__ import annotations

from pathlib import Path

from teleoplog.data.importers.xsens import read_xsens_segments
from teleoplog.retarget.human import HumanMotion


def read_xsens_segment_csv(path: str | Path, rate_hz: float = 100.0) -> HumanMotion:
    """Read an Xsens MVN segment CSV into a :class:`HumanMotion` stamped at ``rate_hz``."""
    take = read_xsens_segments(path, rate_hz)
    return HumanMotion(take.stamps_ns, take.segments, take.positions, take.quaternions_wxyz)
