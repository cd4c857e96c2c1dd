"""The iCub's controlled joints and its nominal standing posture, shared by the
controller (pinocchio) and the simulator (MuJoCo), which address joints by name.

World frame: origin on the ground midway between the soles, x forward, y to the
robot's left, z up (the sole frames' orientation). :data:`HOME_REFERENCE` is the
forward kinematics of :data:`HOME_JOINTS` on the default model; ``tests/control``
checks that they agree.
"""

from __future__ import annotations

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS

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
"""The 32 joints of the paper (no fingers, no eyes), in iCub's part order."""

HOME_JOINTS: dict[str, float] = {
    name: 0.0 for name in CONTROLLED_JOINTS
} | {
    f"{side}_{joint}": value
    for side in ("l", "r")
    for joint, value in (
        ("shoulder_pitch", -0.35), ("shoulder_roll", 0.45), ("elbow", 0.9),
        ("hip_pitch", 0.2), ("knee", -0.4), ("ankle_pitch", -0.2),
    )
}
"""The nominal standing posture (rad): elbows bent, knees slightly flexed."""

HOME_REFERENCE: dict[str, float] = {
    "com_x": 0.0098, "com_y": 0.0, "waist_z": 0.611,
    "r_hand_x": 0.226, "r_hand_y": -0.179, "r_hand_z": 0.612,
    "l_hand_x": 0.226, "l_hand_y": 0.179, "l_hand_z": 0.612,
    "neck_pitch": 0.0, "neck_yaw": 0.0,
    "torso_pitch": 0.0, "torso_roll": 0.0, "torso_yaw": 0.0,
    "r_shoulder_yaw": 0.0, "r_elbow": 0.9, "r_wrist_prosup": 0.0,
    "l_shoulder_yaw": 0.0, "l_elbow": 0.9, "l_wrist_prosup": 0.0,
}


def home_vector() -> np.ndarray:
    """The home reference as a vector in the order of REFERENCE_CHANNELS."""
    return np.array([HOME_REFERENCE[c] for c in REFERENCE_CHANNELS])
