"""Synthetic MVN streams for the retargeting tests (no recorded data needed)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplog.data.shared import XSENS_RECORDINGS, missing_reason, shared_path
from teleoplog.retarget import MVN_SEGMENTS, HumanMotion

DATA_DIR = shared_path(XSENS_RECORDINGS)
DATA_MISSING = missing_reason(DATA_DIR)

STANDING: dict[str, tuple[float, float, float]] = {
    "Pelvis": (0.0, 0.0, 1.0), "L5": (0.0, 0.0, 1.1), "L3": (0.0, 0.0, 1.2),
    "T12": (0.0, 0.0, 1.3), "T8": (0.0, 0.0, 1.4), "Neck": (0.0, 0.0, 1.55),
    "Head": (0.0, 0.0, 1.65),
}
for _side, _y in (("Right", -1.0), ("Left", 1.0)):
    STANDING |= {
        f"{_side}Shoulder": (0.0, 0.05 * _y, 1.5), f"{_side}UpperArm": (0.0, 0.18 * _y, 1.5),
        f"{_side}ForeArm": (0.0, 0.18 * _y, 1.2), f"{_side}Hand": (0.0, 0.18 * _y, 0.95),
        f"{_side}UpperLeg": (0.0, 0.09 * _y, 0.95), f"{_side}LowerLeg": (0.0, 0.09 * _y, 0.5),
        f"{_side}Foot": (0.0, 0.09 * _y, 0.1), f"{_side}Toe": (0.15, 0.09 * _y, 0.02),
    }
"""A standing operator facing +x (segment origins, m); all segment frames aligned with world."""


def human(
    n: int = 50,
    positions: Callable[[float], dict[str, np.ndarray]] | None = None,
    orientations: Callable[[float], dict[str, Rotation]] | None = None,
    heading: float = 0.0,
) -> HumanMotion:
    """A stream of n samples: STANDING modified by functions of the phase s in [0, 1].

    ``heading`` turns the whole operator (and the world displacements) about z.
    """
    turn = Rotation.from_euler("z", heading)
    pos = np.zeros((n, len(MVN_SEGMENTS), 3))
    quat = np.zeros((n, len(MVN_SEGMENTS), 4))
    for t in range(n):
        s = t / max(n - 1, 1)
        p = {k: np.array(v) for k, v in STANDING.items()}
        if positions is not None:
            p |= positions(s)
        r = {k: Rotation.identity() for k in MVN_SEGMENTS}
        if orientations is not None:
            r |= orientations(s)
        for i, name in enumerate(MVN_SEGMENTS):
            pos[t, i] = turn.apply(p[name])
            quat[t, i] = (turn * r[name]).as_quat(scalar_first=True)
    stamps = np.arange(n, dtype=np.int64) * 10_000_000
    return HumanMotion(stamps, MVN_SEGMENTS, pos, quat)


def write_segment_csv(path: Path, motion: HumanMotion, degree_scaled: bool = True) -> None:
    """Write a stream in the pN.csv layout (161 columns, quaternions * 180/pi)."""
    scale = 180.0 / np.pi if degree_scaled else 1.0
    rows = np.concatenate([motion.positions, motion.orientations_wxyz * scale], axis=2)
    np.savetxt(path, rows.reshape(len(motion), -1), delimiter=",")
