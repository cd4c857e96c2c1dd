"""The iCub's nominal standing posture expressed on the reference channels.

World frame: origin on the ground midway between the soles, x forward, y to the
robot's left, z up (the sole frames' orientation). These values are the forward
kinematics of :data:`teleoplog.control.robot.HOME_JOINTS` on the default model;
``tests/control`` checks that they agree.
"""

from __future__ import annotations

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS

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
