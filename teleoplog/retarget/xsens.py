"""Reader of Xsens MVN segment exports: ``pN.csv``, 23 segments x (x, y, z, qw, qx, qy, qz).

The layout is that of the "put aside box" recordings (see the data README): comma
separated, no header, one row per sample, 161 columns; per segment the position in metres
(Xsens world frame, z up) then the orientation quaternion (w, x, y, z), which those files
store multiplied by 180/pi; each is normalised on reading, so unit quaternions are read
as well. The files carry no time, so samples are stamped at ``rate_hz``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from teleoplog.errors import ConfigError, ImportFormatError
from teleoplog.retarget.human import MVN_SEGMENTS, HumanMotion
from teleoplog.timebase import NS_PER_S

VALUES_PER_SEGMENT = 7
SEGMENT_COLUMNS = len(MVN_SEGMENTS) * VALUES_PER_SEGMENT


def read_xsens_segment_csv(path: str | Path, rate_hz: float = 100.0) -> HumanMotion:
    """Read an Xsens MVN segment CSV into a :class:`HumanMotion` stamped at ``rate_hz``.

    Raises ImportFormatError (one line, naming the file and row) for an empty file, a row
    without 161 values, a value that is not a finite number, or a zero quaternion.
    """
    if not (math.isfinite(rate_hz) and rate_hz > 0.0):
        raise ConfigError(f"Xsens sample rate must be > 0 Hz, got {rate_hz}")
    path = Path(path)
    name = path.name
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ImportFormatError(f"{name}: not a text CSV file") from None
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != SEGMENT_COLUMNS:
            raise ImportFormatError(
                f"{name}: row {number} has {len(fields)} columns, expected {SEGMENT_COLUMNS} "
                f"(23 MVN segments x 7: position, quaternion)"
            )
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            bad = next(f for f in fields if not _is_number(f))
            raise ImportFormatError(
                f"{name}: row {number} has a non-numeric value {bad.strip()!r}"
            ) from None
    if not rows:
        raise ImportFormatError(f"{name}: empty file, no samples")
    values = np.array(rows, dtype=np.float64)
    if not np.all(np.isfinite(values)):
        row = int(np.argwhere(~np.isfinite(values))[0, 0])
        raise ImportFormatError(f"{name}: row {row + 1} has a non-finite value")
    samples = values.reshape(len(values), len(MVN_SEGMENTS), VALUES_PER_SEGMENT)
    positions = samples[:, :, :3].copy()
    quaternions = samples[:, :, 3:].copy()
    norms = np.linalg.norm(quaternions, axis=2)
    if np.any(norms < 1e-9):
        row = int(np.argwhere(norms < 1e-9)[0, 0])
        raise ImportFormatError(f"{name}: row {row + 1} has a zero quaternion")
    quaternions /= norms[:, :, None]
    stamps = np.rint(np.arange(len(values)) * (NS_PER_S / rate_hz)).astype(np.int64)
    return HumanMotion(stamps, MVN_SEGMENTS, positions, quaternions)


def _is_number(field: str) -> bool:
    try:
        float(field)
    except ValueError:
        return False
    return True
