"""The operator's joint angles from the MVN segments (torso, neck, elbows, twists)."""

from __future__ import annotations

import numpy as np
import pytest
from mvn_streams import STANDING, human
from scipy.spatial.transform import Rotation

from teleoplog.retarget.human_posture import human_joint_angles


def test_torso_and_neck_angles_are_the_relative_rotations():
    torso = Rotation.from_euler("YXZ", [0.4, -0.1, 0.2])
    neck = Rotation.from_euler("YXZ", [-0.2, 0.05, 0.5])
    motion = human(n=3, orientations=lambda s: {"T8": torso, "Head": torso * neck})
    angles = human_joint_angles(motion)
    for channel, value in zip(("torso_pitch", "torso_roll", "torso_yaw"), (0.4, -0.1, 0.2),
                              strict=True):
        assert np.allclose(angles[channel], value)
    for channel, value in zip(("neck_pitch", "neck_roll", "neck_yaw"), (-0.2, 0.05, 0.5),
                              strict=True):
        assert np.allclose(angles[channel], value)


@pytest.mark.parametrize("side, y", [("Right", -0.18), ("Left", 0.18)])
def test_elbow_flexion_from_positions(side, y):
    def bend(s):
        angle = 1.2 * s
        elbow = np.array(STANDING[f"{side}ForeArm"])
        return {f"{side}Hand": elbow + 0.25 * np.array([np.sin(angle), 0.0, -np.cos(angle)])}

    angles = human_joint_angles(human(n=7, positions=bend))
    key = f"{side[0].lower()}_elbow"
    assert np.allclose(angles[key], 1.2 * np.linspace(0, 1, 7), atol=1e-9)


def test_twists_about_the_limbs():
    down = np.array([0.0, 0.0, -1.0])  # both arm segments hang: distal is down

    def turn(s):
        upper = Rotation.from_rotvec(0.6 * s * down)
        fore = upper * Rotation.from_rotvec(-0.4 * s * down)
        return {"RightUpperArm": upper, "RightForeArm": fore, "RightHand": fore}

    angles = human_joint_angles(human(n=5, orientations=turn))
    assert np.allclose(angles["r_shoulder_yaw"], 0.6 * np.linspace(0, 1, 5), atol=1e-9)
    assert np.allclose(angles["r_wrist_prosup"], -0.4 * np.linspace(0, 1, 5), atol=1e-9)
    assert np.allclose(angles["l_shoulder_yaw"], 0.0) and np.allclose(angles["r_elbow"], 0.0)


def test_heading_does_not_change_the_angles():
    torso = Rotation.from_euler("YXZ", [0.3, 0.0, 0.0])
    straight = human_joint_angles(human(n=2, orientations=lambda s: {"T8": torso}))
    turned = human_joint_angles(human(n=2, orientations=lambda s: {"T8": torso}, heading=1.0))
    for channel in straight:
        assert np.allclose(straight[channel], turned[channel], atol=1e-12), channel
