"""How much one repetition of a task differs from the next: a human operator's spread.

The generator's own variation (goal and excursion spreads of 12-15 %, timing, sensor noise;
:mod:`teleoplog.data.synth`) makes demonstrations far tidier than people: Table S1's "no
observation" error, the spread of the test motions around their task's mean, came out
3-15x below the paper's on every channel (issue 20). ``human`` variability adds, per
repetition and per channel, a deviation of the goal and one of the mid-motion excursion,
each normal with the channel's ``HUMAN_SPREAD`` (clipped at 2 std), calibrated so that
the no-observation RMS of every channel of the paper's Table S1 lies within 0.67-1.5x of
the paper's, in both scenarios (:mod:`teleoplog.analysis.calibration` fits the table;
``python -m teleoplog.analysis.calibration`` prints it; docs/results.md shows it).

The paper gives no figure for the left arm or the neck's pitch: in box handling (both
hands carry the box) the left hand and arm get the right's spread, mirrored; in bottle
reaching the left arm holds still and gets none; the neck's pitch gets its yaw's.
``tidy`` is the generator without it (the sample logs before issue 20).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.tasks import BOTTLE_REACHING, BOX_HANDLING, scenario_of
from teleoplog.data.variability_names import HUMAN, TIDY, VARIABILITIES
from teleoplog.errors import ConfigError

__all__ = ["HUMAN", "HUMAN_SPREAD", "MIRRORED", "TIDY", "VARIABILITIES",
           "spread_vector"]


HUMAN_SPREAD: dict[str, dict[str, float]] = {
    BOTTLE_REACHING: {
        "neck_yaw": 0.103, "torso_pitch": 0.133, "torso_roll": 0.101, "torso_yaw": 0.16,
        "r_shoulder_yaw": 0.236, "r_elbow": 0.4, "r_wrist_prosup": 0.175,
        "r_hand_x": 0.0601, "r_hand_y": 0.0605, "r_hand_z": 0.0172, "com_x": 0.00905,
        "com_y": 0.00576, "waist_z": 0.0128},
    BOX_HANDLING: {
        "neck_yaw": 0.201, "torso_pitch": 0.245, "torso_roll": 0.182, "torso_yaw": 0.276,
        "r_shoulder_yaw": 0.229, "r_elbow": 0.313, "r_wrist_prosup": 0.174,
        "r_hand_x": 0.0518, "r_hand_y": 0.0524, "r_hand_z": 0.0309, "com_x": 0.0122,
        "com_y": 0.0204, "waist_z": 0.0482},
}
"""Std of a repetition's own goal and excursion deviation, per scenario and channel of the
paper's Table S1 (m, rad), as fitted by :func:`teleoplog.analysis.calibration.calibrate`
at seed 0."""

MIRRORED = {"l_hand_x": "r_hand_x", "l_hand_y": "r_hand_y", "l_hand_z": "r_hand_z",
            "l_shoulder_yaw": "r_shoulder_yaw", "l_elbow": "r_elbow",
            "l_wrist_prosup": "r_wrist_prosup"}
"""The left arm's channels and the right-arm channel whose spread they take (box handling)."""


def spread_vector(task: str, variability: str = HUMAN,
                  table: Mapping[str, Mapping[str, float]] | None = None) -> np.ndarray:
    """float64 [20]: the human spread of each REFERENCE_CHANNELS channel for ``task``.

    Zero everywhere for ``tidy`` and for a task of neither scenario; ``table`` replaces
    :data:`HUMAN_SPREAD` (the calibration's trial values).
    """
    if variability not in VARIABILITIES:
        raise ConfigError(f"unknown variability {variability!r} "
                          f"(choose from {', '.join(VARIABILITIES)})")
    scenario = scenario_of(task)
    table = HUMAN_SPREAD if table is None else table
    if variability == TIDY or scenario not in table:
        return np.zeros(len(REFERENCE_CHANNELS))
    row = dict(table[scenario])
    row.setdefault("neck_pitch", row.get("neck_yaw", 0.0))
    if scenario == BOX_HANDLING:
        for left, right in MIRRORED.items():
            row.setdefault(left, row.get(right, 0.0))
    return np.array([row.get(c, 0.0) for c in REFERENCE_CHANNELS])
