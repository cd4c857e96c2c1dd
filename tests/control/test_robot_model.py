"""RobotModel: the iCub from icub-models, joints by name, limits, home placement, FK of home."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from teleoplog.channels import CARTESIAN_CHANNELS, POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.control import CONTROLLED_JOINTS, HOME_JOINTS, RobotModel, achieved_reference
from teleoplog.control.limits import UPPER_BODY_VELOCITY_LIMITS
from teleoplog.control.robot import REPORTED_FRAMES, available_models
from teleoplog.errors import ConfigError
from teleoplog.home import HOME_REFERENCE


def test_default_model_dimensions_and_joints(robot):
    assert robot.name == "iCubGazeboV2_7"
    assert (robot.nq, robot.nv) == (39, 38)
    assert robot.joint_names == CONTROLLED_JOINTS
    assert len(set(robot.joint_names)) == 32
    for joint in robot.joint_names:
        joint_id = robot.model.getJointId(joint)
        assert robot.q_index[joint] == robot.model.idx_qs[joint_id]
        assert robot.v_index[joint] == robot.model.idx_vs[joint_id]
    assert sorted(robot.v_indices) == list(range(6, 38))
    assert sorted(robot.q_indices) == list(range(7, 39))


def test_forward_kinematics_of_home_joints_is_home_reference(robot):
    achieved = achieved_reference(robot, robot.home_configuration())
    for channel, value in zip(REFERENCE_CHANNELS, achieved, strict=True):
        tolerance = 2e-3 if channel in CARTESIAN_CHANNELS else 1e-12
        assert abs(value - HOME_REFERENCE[channel]) <= tolerance, channel


def test_home_joints_postures_match_home_reference():
    for channel in POSTURE_CHANNELS:
        assert HOME_JOINTS[channel] == HOME_REFERENCE[channel]
    assert set(HOME_JOINTS) == set(CONTROLLED_JOINTS)


def test_home_places_soles_as_the_world_frame(robot):
    q = robot.home_configuration()
    soles = [robot.frame_placement(q, f) for f in ("l_sole", "r_sole")]
    midpoint = 0.5 * (soles[0].translation + soles[1].translation)
    assert np.allclose(midpoint, 0.0, atol=1e-9)
    for sole in soles:
        assert abs(sole.translation[2]) < 1e-4
        assert np.allclose(sole.rotation, np.eye(3), atol=1e-3)
    assert soles[0].translation[1] > 0.05 > -0.05 > soles[1].translation[1]  # left is +y
    root = robot.frame_placement(q, "root_link")
    assert root.rotation[:, 0] @ np.array([1.0, 0.0, 0.0]) < -0.99  # root_link x points back
    assert abs(root.translation[2] - HOME_REFERENCE["waist_z"]) < 2e-3


def test_center_of_mass_and_frame_pose_are_consistent(robot):
    q = robot.home_configuration()
    com = robot.center_of_mass(q)
    assert abs(com[0] - HOME_REFERENCE["com_x"]) < 2e-3
    assert 0.4 < com[2] < 0.7
    for frame in REPORTED_FRAMES:
        xyz, quat = robot.frame_pose(q, frame)
        assert abs(np.linalg.norm(quat) - 1.0) < 1e-12
        rotation = pin.Quaternion(quat[3], *quat[:3]).matrix()
        assert np.allclose(rotation, robot.frame_placement(q, frame).rotation, atol=1e-12)
        assert np.allclose(xyz, robot.frame_position(q, frame))


def test_position_limits_come_from_the_urdf(robot):
    for i, joint in enumerate(robot.joint_names):
        qi = robot.q_index[joint]
        assert robot.urdf_lower_position_limits[i] == robot.model.lowerPositionLimit[qi]
        assert robot.urdf_upper_position_limits[i] == robot.model.upperPositionLimit[qi]
        assert robot.lower_position_limits[i] >= robot.urdf_lower_position_limits[i]
        assert robot.upper_position_limits[i] <= robot.urdf_upper_position_limits[i]
        assert robot.lower_position_limits[i] < HOME_JOINTS[joint] < robot.upper_position_limits[i]


def test_velocity_limits_are_realistic(robot):
    limits = dict(zip(robot.joint_names, robot.velocity_limits, strict=True))
    assert robot.model.velocityLimit.max() > 1000.0  # the URDF's placeholders exist...
    for joint, limit in limits.items():  # ...and are replaced
        assert 1.0 <= limit <= 5.0, joint
        if joint in UPPER_BODY_VELOCITY_LIMITS:
            assert limit == UPPER_BODY_VELOCITY_LIMITS[joint]


def test_model_selectable_by_name():
    other = RobotModel("iCubGazeboV2_5")
    assert other.name == "iCubGazeboV2_5"
    assert other.joint_names == CONTROLLED_JOINTS
    q = other.home_configuration()
    assert abs(other.frame_position(q, "l_sole")[2]) < 1e-3
    assert "iCubGazeboV2_5" in available_models()


def test_unknown_model_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown robot model 'iCubNope'"):
        RobotModel("iCubNope")


def test_configuration_by_name_and_unknown_joint(robot):
    q = robot.configuration({"r_elbow": 1.2})
    assert robot.joint_position_map(q)["r_elbow"] == 1.2
    assert robot.joint_positions(q)[robot.joint_names.index("r_elbow")] == 1.2
    with pytest.raises(ConfigError, match="r_finger"):
        robot.configuration({"r_finger": 0.1})
