"""WholeBodyIK (S1) tracking smooth reference motions: the done-when bounds."""

from __future__ import annotations

import numpy as np
import pytest
from ik_motions import smooth_motion, track

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control import IKConfig, WholeBodyIK, achieved_reference
from teleoplog.errors import ConfigError
from teleoplog.home import home_vector

MOTIONS = {
    "right_hand_forward": {"r_hand_x": 0.15, "r_hand_z": 0.05},
    "reach_forward_with_torso": {"r_hand_x": 0.15, "torso_pitch": 0.3, "r_hand_z": -0.05},
    "both_hands_forward": {
        "r_hand_x": 0.12, "l_hand_x": 0.12, "torso_pitch": 0.3, "r_hand_z": -0.08,
        "l_hand_z": -0.08,
    },
    "hands_sideways": {"r_hand_y": -0.15, "l_hand_y": 0.15},
    "hands_up": {"r_hand_z": 0.15, "l_hand_z": 0.15},
    "crouch_and_pick": {
        "waist_z": -0.05, "torso_pitch": 0.3, "r_hand_x": 0.1, "l_hand_x": 0.1,
        "r_hand_z": -0.15, "l_hand_z": -0.15,
    },
    "lean_forward": {"com_x": 0.03, "r_hand_x": 0.08, "l_hand_x": 0.08},
    "lean_back_and_aside": {"com_x": -0.02, "com_y": 0.03},
    "look_around": {"neck_yaw": 0.6, "neck_pitch": -0.3, "torso_yaw": 0.3, "torso_roll": 0.1},
    "everything": {
        "com_x": 0.02, "torso_pitch": 0.3, "waist_z": -0.05, "r_hand_x": 0.15, "l_hand_y": 0.1,
        "neck_yaw": 0.5, "torso_yaw": 0.3, "r_elbow": 0.3,
    },
}


@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_tracks_smooth_motions_within_bounds(robot, name):
    tracking = track(WholeBodyIK(robot), smooth_motion(MOTIONS[name]))
    assert tracking.relaxed_ticks == 0
    assert tracking.sole_max_drift <= 1e-3
    assert tracking.com_x_max_error <= 1e-4
    assert tracking.velocity_ratio_max <= 1.0 + 1e-12
    assert tracking.hand_rms <= 0.01


def test_motion_is_actually_performed(robot):
    reference = smooth_motion(MOTIONS["everything"])
    tracking = track(WholeBodyIK(robot), reference)
    peak = tracking.results[len(reference) // 2]
    index = {c: i for i, c in enumerate(REFERENCE_CHANNELS)}
    moved = peak.achieved - home_vector()
    assert moved[index["r_hand_x"]] > 0.14
    assert moved[index["waist_z"]] < -0.045
    assert abs(peak.achieved[index["torso_pitch"]] - 0.3) < 0.05
    assert abs(peak.achieved[index["neck_yaw"]] - 0.5) < 0.05


def test_posture_tracked_where_compatible(robot):
    tracking = track(WholeBodyIK(robot), smooth_motion(MOTIONS["look_around"]))
    for result in tracking.results:
        for channel in ("neck_yaw", "neck_pitch", "torso_yaw", "torso_roll"):
            assert abs(result.task_errors[channel]) < 0.03


def test_position_limits_respected(robot):
    ik = WholeBodyIK(robot)
    reference = smooth_motion({"r_elbow": 2.0, "neck_yaw": -1.5, "torso_pitch": 1.5})
    lower, upper = robot.lower_position_limits, robot.upper_position_limits
    for row in reference:
        result = ik.step(row)
        assert np.all(result.joint_positions >= lower - 1e-9)
        assert np.all(result.joint_positions <= upper + 1e-9)
    assert result.solve_status == "solved"


def test_result_fields(robot):
    ik = WholeBodyIK(robot)
    result = ik.step(home_vector())
    assert result.q.shape == (robot.nq,) and result.qdot.shape == (robot.nv,)
    assert result.joint_names == robot.joint_names
    assert np.array_equal(result.joint_positions, robot.joint_positions(result.q))
    assert result.joint_position_map["r_elbow"] == pytest.approx(0.9, abs=1e-3)
    assert result.channels == REFERENCE_CHANNELS
    assert np.allclose(result.achieved, achieved_reference(robot, result.q), atol=1e-12)
    assert set(result.frames) == {"root_link", "r_hand", "l_hand", "head", "l_sole", "r_sole"}
    xyz, quat = result.frames["r_hand"]
    assert np.allclose(xyz, robot.frame_position(result.q, "r_hand"))
    assert abs(np.linalg.norm(quat) - 1.0) < 1e-12
    assert set(result.task_errors) >= {"r_hand", "l_hand", "com_x", "waist_z", "l_sole"}
    assert result.relaxed == () and result.solve_status == "solved"
    assert result.achieved_on(["waist_z", "com_x"]).tolist() == [
        result.achieved[2], result.achieved[0]
    ]


def test_channel_order_does_not_matter(robot):
    reference = smooth_motion(MOTIONS["everything"], duration=1.0)
    permutation = np.random.default_rng(3).permutation(len(REFERENCE_CHANNELS))
    channels = [REFERENCE_CHANNELS[i] for i in permutation]
    first, second = WholeBodyIK(robot), WholeBodyIK(robot)
    for row in reference:
        a = first.step(row)
        b = second.step(row[permutation], channels=channels)
    assert np.allclose(a.q, b.q, atol=1e-12)


def test_feedforward_given_or_finite_difference(robot):
    reference = smooth_motion(MOTIONS["reach_forward_with_torso"], duration=2.0)
    velocity = np.gradient(reference, 0.01, axis=0)
    ik = WholeBodyIK(robot)
    errors = []
    for row, rate in zip(reference, velocity, strict=True):
        errors.append(ik.step(row, reference_velocity=rate).task_errors["r_hand"])
    assert np.sqrt(np.mean(np.square(errors))) <= 0.01


def test_determinism(robot):
    reference = smooth_motion(MOTIONS["everything"], duration=1.5)
    runs = []
    for _ in range(2):
        ik = WholeBodyIK(robot)
        runs.append(np.array([ik.step(row).q for row in reference]))
    assert np.array_equal(runs[0], runs[1])
    ik.reset()
    again = np.array([ik.step(row).q for row in reference])
    assert np.array_equal(again, runs[0])


def test_reset_to_given_configuration(robot):
    q = robot.configuration({"r_elbow": 1.2, "l_shoulder_roll": 0.6, "l_knee": -0.5,
                             "r_knee": -0.5, "l_hip_pitch": 0.25, "r_hip_pitch": 0.25,
                             "l_ankle_pitch": -0.25, "r_ankle_pitch": -0.25})
    ik = WholeBodyIK(robot)
    ik.reset(q)
    assert np.allclose(ik.q, q)
    result = ik.step(achieved_reference(robot, q))
    assert result.solve_status == "solved"
    assert max(result.task_errors["l_sole"], result.task_errors["r_sole"]) < 1e-5
    assert np.linalg.norm(result.q[7:] - q[7:]) < 0.05


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros(5), "shape"),
        (np.full(20, np.nan), "not finite"),
    ],
)
def test_bad_reference_is_a_config_error(robot, bad, message):
    with pytest.raises(ConfigError, match=message):
        WholeBodyIK(robot).step(bad)


def test_bad_inputs_are_config_errors(robot):
    ik = WholeBodyIK(robot)
    with pytest.raises(ConfigError, match="lacks channels: com_x"):
        ik.step(np.zeros(19), channels=REFERENCE_CHANNELS[1:])
    with pytest.raises(ConfigError, match="time step"):
        ik.step(home_vector(), dt=0.0)
    with pytest.raises(ConfigError, match="configuration of size"):
        ik.reset(np.zeros(3))
    reference = home_vector()
    reference[REFERENCE_CHANNELS.index("l_hand_z")] = np.inf
    with pytest.raises(ConfigError, match="l_hand_z"):
        ik.step(reference)


@pytest.mark.parametrize(
    "field, value",
    [("hand_weight", -1.0), ("task_gain", 0.0), ("task_gain", 1.5), ("support_method", "x"),
     ("cartesian_scale", 0.0), ("solver_max_iter", 0)],
)
def test_impossible_config_is_a_config_error(field, value):
    with pytest.raises(ConfigError, match=field):
        IKConfig(**{field: value})


def test_zmp_support_method_tracks_smooth_motion(robot):
    ik = WholeBodyIK(robot, IKConfig(support_method="zmp"))
    tracking = track(ik, smooth_motion(MOTIONS["lean_forward"]))
    assert tracking.relaxed_ticks == 0
    assert tracking.com_x_max_error <= 1e-4
    assert tracking.hand_rms <= 0.01
    # The ZMP from the finite-difference CoM acceleration stays in the shrunk polygon.
    com = np.array([robot.center_of_mass(r.q) for r in tracking.results])
    acceleration = np.diff(com, 2, axis=0) / 0.01**2
    zmp = com[1:-1, :2] - (com[1:-1, 2:3] / 9.81) * acceleration[:, :2]
    polygon = ik.shrunk_support_polygon
    assert max(polygon.signed_distance(p) for p in zmp) <= 1e-3


def test_solver_build_is_reproducible():
    from teleoplog.control.proxsuite_backend import REPRODUCIBLE

    assert REPRODUCIBLE, "proxsuite was imported (vectorised build) before teleoplog.control"
