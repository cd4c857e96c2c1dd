"""Which channels are Cartesian (metres) and which are postures (radians)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from teleoplog.channels import CARTESIAN_CHANNELS, POSTURE_CHANNELS


def cartesian_mask(channels: Sequence[str]) -> np.ndarray:
    """True for channels in metres: the named Cartesian channels, and any other channel
    whose name ends in ``_x``, ``_y`` or ``_z``; False for postures (radians)."""
    return np.array([c in CARTESIAN_CHANNELS
                     or (c not in POSTURE_CHANNELS and c[-2:] in ("_x", "_y", "_z"))
                     for c in channels], dtype=bool)
