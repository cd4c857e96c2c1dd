"""The simulated iCub standing, moving, falling, and addressed by joint names."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.home import HOME_REFERENCE
from teleoplog.sim import (
    CONTROLLED_JOINTS,
    HOME_JOINTS,
    RobotSimulator,
    SimConfig,
)
from teleoplog.sim._mujoco import mujoco
from teleoplog.sim.joints import home_vector
from teleoplog.sim.motions import minimum_jerk_waypoints

GRAVITY = 9.81


def _weight(sim: RobotSimulator) -> float:
    return mujoco.mj_getTotalmass(sim.model) * GRAVITY


def _support_x_range(sim: RobotSimulator) -> tuple[float, float]:
    """Fore-aft extent of the sole boxes (world x) at the current state."""
    xs = []
    for geom in sim.robot.foot_geom.values():
        half_length = sim.model.geom_size[geom][0]
        axis = sim.data.geom_xmat[geom].reshape(3, 3)[:, 0]
        centre = sim.data.geom_xpos[geom]
        xs += [centre[0] - half_length * abs(axis[0]), centre[0] + half_length * abs(axis[0])]
    return min(xs), max(xs)


def test_reset_stands_the_robot_in_the_home_posture_on_the_world_frame(simulator):
    state = simulator.last_state
    assert not state.fallen
    np.testing.assert_allclose(state.q, home_vector(), atol=0.01)
    # The controller's world frame: root_link about waist_z above the soles, x backward
    # (rotated by pi about z), the soles' midpoint at the origin.
    assert state.base_position[2] == pytest.approx(HOME_REFERENCE["waist_z"], abs=0.005)
    assert abs(state.base_quaternion_xyzw[2]) == pytest.approx(1.0, abs=1e-3)
    assert state.com[0] == pytest.approx(HOME_REFERENCE["com_x"], abs=0.005)
    assert abs(state.com[1]) < 0.002
    frames = dict(zip(state.frame_names, state.frame_poses, strict=True))
    for side in ("l", "r"):
        sole = frames[f"{side}_sole"]
        assert abs(sole[2]) < 0.001 and abs(sole[0]) < 0.005
        assert sole[1] == pytest.approx(0.07 if side == "l" else -0.07, abs=0.005)
        np.testing.assert_allclose(sole[3:], [0, 0, 0, 1], atol=0.002)  # level, x forward
        hand = frames[f"{side}_hand"][:3]
        expected = [HOME_REFERENCE[f"{side}_hand_{axis}"] for axis in "xyz"]
        np.testing.assert_allclose(hand, expected, atol=0.01)  # the controller's FK
    np.testing.assert_allclose(frames["root_link"][:3], state.base_position)


def test_standing_still_for_five_seconds_the_robot_does_not_fall(simulator):
    start = simulator.last_state
    names, home = list(CONTROLLED_JOINTS), home_vector()
    for _ in range(500):
        state = simulator.step(home, names)
        assert not state.fallen
    assert state.time_ns == start.time_ns + 5_000_000_000
    assert np.linalg.norm(state.base_position - start.base_position) < 0.005
    left, right = state.foot_normal_forces
    assert left + right == pytest.approx(_weight(simulator), rel=0.02)
    assert min(left, right) > 0.3 * _weight(simulator)
    low, high = _support_x_range(simulator)
    assert low < state.com[0] < high
    assert np.max(np.abs(state.tracking_error)) < 0.01
    assert np.max(np.abs(state.qdot)) < 0.01


def test_reaching_motion_keeps_standing_and_tracks_the_joints(reaching_run):
    _, positions, result = reaching_run
    assert not result.fell
    rms = result.tracking_rms()
    assert rms.shape == (32,)
    assert np.all(rms < 0.05), dict(zip(CONTROLLED_JOINTS, rms.round(3), strict=True))
    torso = CONTROLLED_JOINTS.index("torso_pitch")
    assert result.q[:, torso].max() > 0.28  # it really leaned
    knee = CONTROLLED_JOINTS.index("l_knee")
    assert result.q[:, knee].min() < -0.55
    assert np.all(result.left_foot_force[:, 2] > 20.0)
    assert np.all(result.right_foot_force[:, 2] > 20.0)
    # CoM stays between the heels and the toes (about -5 cm .. +10 cm).
    assert np.all(result.com[:, 0] > -0.04) and np.all(result.com[:, 0] < 0.09)
    assert result.com[:, 0].max() - result.com[:, 0].min() > 0.01


def test_same_commands_give_the_same_states():
    stamps, positions = minimum_jerk_waypoints(
        [HOME_JOINTS, {"torso_yaw": 0.3, "l_shoulder_pitch": -0.8}], [0.5], hold_s=0.1)
    runs = []
    for _ in range(2):
        sim = RobotSimulator(SimConfig())
        sim.reset()
        runs.append(np.array([np.concatenate([s.q, s.qdot, s.base_position, s.left_foot_force])
                              for s in (sim.step(p, CONTROLLED_JOINTS) for p in positions)]))
        sim.reset()  # a reset simulator replays identically too
        again = np.array([np.concatenate([s.q, s.qdot, s.base_position, s.left_foot_force])
                          for s in (sim.step(p, CONTROLLED_JOINTS) for p in positions)])
        np.testing.assert_array_equal(again, runs[-1])
    np.testing.assert_array_equal(runs[0], runs[1])


def test_joints_are_matched_by_name_whatever_the_order():
    rng = np.random.default_rng(7)
    order = list(rng.permutation(CONTROLLED_JOINTS))
    stamps, positions = minimum_jerk_waypoints(
        [HOME_JOINTS, {"r_elbow": 1.4, "neck_yaw": 0.4, "l_hip_roll": 0.1}], [0.3])
    canonical, shuffled = RobotSimulator(), RobotSimulator()
    canonical.reset()
    shuffled.reset()
    permutation = [CONTROLLED_JOINTS.index(name) for name in order]
    for command in positions:
        a = canonical.step(command, CONTROLLED_JOINTS)
        b = shuffled.step(command[permutation], order)
    np.testing.assert_array_equal(a.q, b.q)
    assert b.q[CONTROLLED_JOINTS.index("r_elbow")] == pytest.approx(1.4, abs=0.05)


def test_joints_not_commanded_keep_their_previous_command(simulator):
    for _ in range(50):
        state = simulator.step(np.array([0.5]), ["neck_yaw"])
    neck = CONTROLLED_JOINTS.index("neck_yaw")
    assert state.q[neck] == pytest.approx(0.5, abs=0.02)
    others = np.arange(32) != neck
    np.testing.assert_allclose(state.command[others], home_vector()[others])


def test_commands_beyond_the_joint_limits_are_clamped(simulator):
    elbow = CONTROLLED_JOINTS.index("l_elbow")
    upper = simulator.robot.joint_ranges[elbow, 1]
    for _ in range(60):
        state = simulator.step(np.array([upper + 1.0]), ["l_elbow"])
    assert state.command[elbow] == pytest.approx(upper)
    assert state.q[elbow] <= upper + 0.01


def test_a_violent_motion_makes_the_robot_fall_and_it_stays_fallen(simulator):
    lean = {"torso_pitch": 1.2, "l_shoulder_pitch": -1.5, "r_shoulder_pitch": -1.5,
            "l_ankle_pitch": 0.4, "r_ankle_pitch": 0.4}
    _, positions = minimum_jerk_waypoints([HOME_JOINTS, HOME_JOINTS | lean],
                                          [0.5], hold_s=1.5)
    fallen = [simulator.step(p, CONTROLLED_JOINTS).fallen for p in positions]
    assert not fallen[0] and fallen[-1]
    first = fallen.index(True)
    assert all(fallen[first:])
    assert simulator.last_state.base_position[2] < 0.4


CROUCH = {f"{side}_{joint}": value for side in "lr"
          for joint, value in (("hip_pitch", 1.6), ("knee", -2.1), ("ankle_pitch", -0.6))}
CROUCH["torso_pitch"] = 0.6
"""A deep crouch, leaning forward so that the CoM stays over the feet (base ~0.25 m lower)."""


def test_a_deep_crouch_on_flat_feet_is_not_a_fall(simulator):
    start = simulator.last_state.base_position[2]
    _, positions = minimum_jerk_waypoints([HOME_JOINTS, HOME_JOINTS | CROUCH], [1.5],
                                          hold_s=1.0)
    for p in positions:
        state = simulator.step(p, CONTROLLED_JOINTS)
    # Lower than the fall threshold below the standing height, by bending the joints...
    assert start - state.base_position[2] > simulator.config.fall_height_drop_m
    # ...while really standing: both soles flat on the floor carrying the weight, no other
    # contact, the CoM over the feet.
    left, right = state.foot_normal_forces
    assert left + right == pytest.approx(_weight(simulator), rel=0.02)
    assert min(left, right) > 0.3 * _weight(simulator)
    frames = dict(zip(state.frame_names, state.frame_poses, strict=True))
    for side in ("l", "r"):
        sole = frames[f"{side}_sole"]
        assert abs(sole[2]) < 0.001
        np.testing.assert_allclose(sole[3:], [0, 0, 0, 1], atol=0.01)
    assert not simulator._foot_forces()[1]
    low, high = _support_x_range(simulator)
    assert low + 0.02 < state.com[0] < high
    assert not state.fallen
    assert simulator.height_below_standing() < 0.005


def _tip_over_left_sole_edge(sim: RobotSimulator, angle: float) -> None:
    """Rotate the whole robot rigidly by ``angle`` outward (toward +y) about the left
    sole's outer edge on the floor, as a robot toppling over its left foot does."""
    model, data, robot = sim.model, sim.data, sim.robot
    half_width = model.geom_size[robot.foot_geom["left"]][1]
    pivot = data.site_xpos[robot.sole_site["left"]] + np.array([0.0, half_width, 0.0])
    rotation = np.zeros(4)
    mujoco.mju_axisAngle2Quat(rotation, np.array([-1.0, 0.0, 0.0]), angle)
    base = robot.base_qpos
    offset = np.zeros(3)
    mujoco.mju_rotVecQuat(offset, data.qpos[base:base + 3] - pivot, rotation)
    data.qpos[base:base + 3] = pivot + offset
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, rotation, data.qpos[base + 3:base + 7].copy())
    data.qpos[base + 3:base + 7] = quat
    mujoco.mj_kinematics(model, data)


@pytest.mark.parametrize("crouched", [False, True])
def test_height_below_standing_grows_as_the_robot_tips_over_whatever_its_posture(crouched):
    sim = RobotSimulator()
    sim.reset(CROUCH if crouched else None)
    assert abs(sim.height_below_standing()) < 0.002
    shortfalls = []
    for degrees in (20, 45, 70, 90):
        sim.reset(CROUCH if crouched else None)
        _tip_over_left_sole_edge(sim, np.radians(degrees))
        shortfalls.append(sim.height_below_standing())
    assert np.all(np.diff(shortfalls) > 0)
    assert shortfalls[-1] > sim.config.fall_height_drop_m  # lying on its side


def test_reset_from_a_given_posture():
    sim = RobotSimulator()
    state = sim.reset({"torso_yaw": 0.4, "r_shoulder_roll": 1.0}, time_ns=123)
    assert state.time_ns == 123
    assert state.q[CONTROLLED_JOINTS.index("torso_yaw")] == pytest.approx(0.4, abs=0.01)
    assert state.q[CONTROLLED_JOINTS.index("r_shoulder_roll")] == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("positions", [{"l_knee": 1.0}, {"no_such_joint": 0.0}])
def test_impossible_initial_postures_are_config_errors(positions):
    with pytest.raises(ConfigError):
        RobotSimulator().reset(positions)


def test_bad_commands_are_config_errors(simulator):
    with pytest.raises(ConfigError, match="unknown"):
        simulator.step(np.zeros(1), ["elbow"])
    with pytest.raises(ConfigError, match="NaN"):
        simulator.step(np.array([np.nan]), ["l_elbow"])
    with pytest.raises(ConfigError):
        simulator.step(np.zeros(2), ["l_elbow"])
    with pytest.raises(ConfigError, match="repeated"):
        simulator.step(np.zeros(2), ["l_elbow", "l_elbow"])
    with pytest.raises(ConfigError, match="whole number"):
        simulator.step(np.zeros(1), ["l_elbow"], dt=0.0105)


def test_stepping_before_reset_is_a_config_error():
    with pytest.raises(ConfigError, match="reset"):
        RobotSimulator().step(home_vector(), CONTROLLED_JOINTS)


@pytest.mark.parametrize("fields", [{"settle_time_s": -1.0}, {"fall_height_drop_m": 0.0},
                                    {"contact_loss_s": float("nan")}])
def test_impossible_sim_configurations_are_config_errors(fields):
    with pytest.raises(ConfigError):
        SimConfig(**fields)
