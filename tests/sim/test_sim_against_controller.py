"""The simulator and the controller's pinocchio model describe the same robot.

Same joint names, same home posture, and, at the simulator's measured configuration,
the same frames and centre of mass (MuJoCo and pinocchio on the same URDF).
"""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.sim import CONTROLLED_JOINTS, HOME_JOINTS, RobotSimulator

control = pytest.importorskip("teleoplog.control.robot", reason="teleoplog.control not merged")


@pytest.fixture(scope="module")
def controller_model():
    return control.RobotModel()


def test_same_joints_and_home_posture():
    assert set(control.CONTROLLED_JOINTS) == set(CONTROLLED_JOINTS)
    assert control.HOME_JOINTS == HOME_JOINTS


@pytest.mark.parametrize("posture", [
    {},
    {"torso_pitch": 0.25, "torso_yaw": -0.3, "l_shoulder_pitch": -1.0, "r_elbow": 1.4,
     "neck_yaw": 0.4, "l_hip_roll": 0.05, "l_wrist_prosup": 0.5},
])
def test_frames_and_com_agree_with_the_controllers_kinematics(controller_model, posture):
    sim = RobotSimulator()
    state = sim.reset(posture)
    joints = dict(zip(state.joint_names, state.q.tolist(), strict=True))
    q = controller_model.configuration(joints, on_ground=False)
    q[:3] = state.base_position
    q[3:7] = state.base_quaternion_xyzw  # pinocchio's free-flyer quaternion is xyzw too
    for name, pose in zip(state.frame_names, state.frame_poses, strict=True):
        xyz, quat = controller_model.frame_pose(q, name)
        np.testing.assert_allclose(pose[:3], xyz, atol=1e-6, err_msg=name)
        assert abs(np.dot(pose[3:], quat)) == pytest.approx(1.0, abs=1e-6), name
    np.testing.assert_allclose(state.com, controller_model.center_of_mass(q), atol=1e-4)
