"""The 32 joints the whole-body controller commands, and the home posture they start in.

The simulator addresses joints by name only: its canonical order (below) differs from
pinocchio's, and a command stream may list them in any order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from teleoplog.errors import ConfigError

CONTROLLED_JOINTS: tuple[str, ...] = (
    "torso_pitch", "torso_roll", "torso_yaw",
    "neck_pitch", "neck_roll", "neck_yaw",
    "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
    "l_wrist_prosup", "l_wrist_pitch", "l_wrist_yaw",
    "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
    "r_wrist_prosup", "r_wrist_pitch", "r_wrist_yaw",
    "l_hip_pitch", "l_hip_roll", "l_hip_yaw", "l_knee", "l_ankle_pitch", "l_ankle_roll",
    "r_hip_pitch", "r_hip_roll", "r_hip_yaw", "r_knee", "r_ankle_pitch", "r_ankle_roll",
)
"""The 32 controlled joints (torso, neck, arms, legs), in the simulator's order."""

_HOME_BOTH_SIDES: dict[str, float] = {
    "shoulder_pitch": -0.35, "shoulder_roll": 0.45, "elbow": 0.9,
    "hip_pitch": 0.2, "knee": -0.4, "ankle_pitch": -0.2,
}
HOME_JOINT_POSITIONS: dict[str, float] = {
    name: _HOME_BOTH_SIDES.get(name[2:], 0.0) if name[:2] in ("l_", "r_") else 0.0
    for name in CONTROLLED_JOINTS
}
"""The nominal standing posture (rad) shared with the whole-body controller; in it the
root_link is about 0.611 m above the soles (teleoplog.home.HOME_REFERENCE waist_z)."""


def home_vector() -> np.ndarray:
    """The home posture as a vector in the order of :data:`CONTROLLED_JOINTS`."""
    return np.array([HOME_JOINT_POSITIONS[name] for name in CONTROLLED_JOINTS])


def joint_indices(joint_names: Sequence[str]) -> np.ndarray:
    """Positions of ``joint_names`` in :data:`CONTROLLED_JOINTS`; ConfigError on unknown names."""
    position = {name: i for i, name in enumerate(CONTROLLED_JOINTS)}
    unknown = [name for name in joint_names if name not in position]
    if unknown:
        raise ConfigError(f"unknown joint names (not controlled ones): {', '.join(unknown)}")
    if len(set(joint_names)) != len(joint_names):
        raise ConfigError("joint names are repeated in a command")
    return np.array([position[name] for name in joint_names], dtype=np.intp)


def positions_vector(positions: Mapping[str, float] | None) -> np.ndarray:
    """A full 32-vector: home posture overridden by the named ``positions``."""
    vector = home_vector()
    if positions:
        names = list(positions)
        vector[joint_indices(names)] = [float(positions[name]) for name in names]
    return vector
