"""retarget: S2 postures, 0.4-scaled hands and waist, the CoM offset, the frames (App. I-C)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from mvn_streams import DATA_DIR, DATA_MISSING, STANDING, human
from scipy.spatial.transform import Rotation

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control import WholeBodyIK, achieved_reference
from teleoplog.errors import ConfigError
from teleoplog.retarget import RetargetConfig, read_xsens_segment_csv, retarget
from teleoplog.retarget.com import feet_offsets, human_center_of_mass, normalised_displacement

HOME_SEGMENTS = {k: np.array(v) for k, v in STANDING.items()}


def values(reference, channel):
    return reference.channel(channel)


def test_still_operator_gives_the_robot_home(robot):
    reference = retarget(human(n=10, heading=0.7), robot)
    home = achieved_reference(robot, robot.home_configuration())
    assert reference.channels == REFERENCE_CHANNELS
    assert reference.values.shape == (10, 20)
    assert np.allclose(reference.values, home[None, :], atol=1e-12)


def test_hands_move_by_0_4_of_the_operator_in_the_operators_heading(robot):
    forward = np.array([0.1, 0.05, -0.2])
    motion = human(
        n=5, positions=lambda s: {"RightHand": HOME_SEGMENTS["RightHand"] + s * forward},
        heading=np.radians(30.0),
    )
    reference = retarget(motion, robot)
    home = dict(zip(REFERENCE_CHANNELS, achieved_reference(robot, robot.home_configuration()),
                    strict=True))
    for k, axis in enumerate("xyz"):
        assert values(reference, f"r_hand_{axis}")[-1] == pytest.approx(
            home[f"r_hand_{axis}"] + 0.4 * forward[k], abs=1e-9)
        assert np.allclose(values(reference, f"l_hand_{axis}"), home[f"l_hand_{axis}"])


def test_waist_height_follows_the_pelvis(robot):
    drop = {"Pelvis": HOME_SEGMENTS["Pelvis"] - [0.0, 0.0, 0.2]}
    reference = retarget(human(n=2, positions=lambda s: drop if s > 0 else {}), robot)
    waist = values(reference, "waist_z")
    assert waist[1] - waist[0] == pytest.approx(-0.08)


def test_feet_offsets_follow_the_paper_formula():
    left, right = np.array([0.0, 0.1, 0.0]), np.array([0.0, -0.1, 0.0])
    points = np.array([[0.0, 0.1, 0.9], [0.0, -0.1, 0.9], [0.05, 0.0, 0.9], [-0.03, 0.05, 0.9]])
    offset, across = feet_offsets(points, left, right, np.array([1.0, 0.0, 0.0]))
    assert np.allclose(offset, [0.0, 1.0, 0.5, 0.25])
    assert np.allclose(across, [0.0, 0.0, 0.05, -0.03])
    assert np.allclose(normalised_displacement(across, 0.1, 0.06), [0.0, 0.0, 0.5, -0.5])
    assert normalised_displacement(np.array([1.0]), 0.1, 0.06)[0] == 1.0


def test_com_moves_toward_the_foot_the_operator_leans_on(robot):
    def lean(s):
        shift = np.array([0.02, 0.06, 0.0]) * s
        return {k: v + shift for k, v in HOME_SEGMENTS.items()
                if "Foot" not in k and "Toe" not in k}

    motion = human(n=4, positions=lean)
    com = human_center_of_mass(motion)
    assert com[-1, 1] > com[0, 1]
    reference = retarget(motion, robot)
    assert values(reference, "com_y")[-1] > values(reference, "com_y")[0] + 0.01  # left is +y
    assert values(reference, "com_x")[-1] > values(reference, "com_x")[0]
    absolute = retarget(motion, robot, RetargetConfig(com_anchor="absolute"))
    assert values(absolute, "com_y")[-1] - values(absolute, "com_y")[0] == pytest.approx(
        values(reference, "com_y")[-1] - values(reference, "com_y")[0])


def test_com_reference_stays_in_the_support_polygon(robot):
    def lean(s):
        return {k: v + [0.0, 0.3 * s, 0.0] for k, v in HOME_SEGMENTS.items()
                if "Foot" not in k and "Toe" not in k}

    reference = retarget(human(n=4, positions=lean), robot)
    polygon = robot.support_polygon(robot.home_configuration()).shrunk(0.02)
    com = reference.values[:, :2]
    assert all(polygon.contains(p, tolerance=1e-9) for p in com)


def _robot_after(robot, reference, channels):
    """The robot's home configuration with the given posture channels of the last sample."""
    joints = {j: reference.channel(j)[-1] if j in channels else v
              for j, v in robot.joint_position_map(robot.home_configuration()).items()}
    return robot.configuration(joints, on_ground=False)


def test_posture_signs_move_the_robot_like_the_operator(robot):
    home_q = robot.configuration(robot.joint_position_map(robot.home_configuration()),
                                 on_ground=False)

    # Torso flexes forward: the robot's head goes forward.
    torso = human(n=2, orientations=lambda s: {"T8": Rotation.from_euler("y", 0.3 * s),
                                               "Head": Rotation.from_euler("y", 0.3 * s)})
    q = _robot_after(robot, retarget(torso, robot), ["torso_pitch", "torso_roll", "torso_yaw"])
    head_before = robot.frame_placement(home_q, "root_link").actInv(
        robot.frame_placement(home_q, "head")).translation
    head_after = robot.frame_placement(q, "root_link").actInv(
        robot.frame_placement(q, "head")).translation
    assert head_after[0] - head_before[0] < -0.02  # in root_link, whose x points backward

    # Head turns to the left (about +z): the robot's head turns to its left too.
    look = human(n=2, orientations=lambda s: {"Head": Rotation.from_euler("z", 0.4 * s)})
    q = _robot_after(robot, retarget(look, robot), ["neck_pitch", "neck_yaw"])
    yaw_turn = robot.frame_placement(home_q, "head").rotation.T @ robot.frame_placement(
        q, "head").rotation
    world_turn = robot.frame_placement(home_q, "head").rotation @ pin.log3(yaw_turn)
    base_up = robot.frame_placement(home_q, "root_link").rotation[:, 2]
    assert world_turn @ base_up == pytest.approx(0.4, abs=0.05)


@pytest.mark.parametrize("side", ["r", "l"])
def test_arm_twists_turn_the_robot_arm_the_same_way(robot, side):
    name = {"r": "Right", "l": "Left"}[side]
    down = np.array([0.0, 0.0, -1.0])

    def turn(s):
        upper = Rotation.from_rotvec(0.3 * s * down)
        return {f"{name}UpperArm": upper, f"{name}ForeArm": upper, f"{name}Hand": upper}

    reference = retarget(human(n=2, orientations=turn), robot)
    q0 = robot.configuration(robot.joint_position_map(robot.home_configuration()), False)
    q1 = _robot_after(robot, reference, [f"{side}_shoulder_yaw"])

    def arm(q):
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        shoulder = data.oMi[robot.model.getJointId(f"{side}_shoulder_yaw")].translation
        elbow = data.oMi[robot.model.getJointId(f"{side}_elbow")].translation
        wrist = data.oMf[robot.frame_id(f"{side}_hand")].translation
        return (elbow - shoulder) / np.linalg.norm(elbow - shoulder), wrist - elbow

    distal, fore0 = arm(q0)
    _, fore1 = arm(q1)
    assert np.cross(fore0, fore1) @ distal > 0.0  # a positive turn about the distal axis


def test_postures_are_clipped_to_the_joint_limits(robot):
    def bend(s):  # the elbow flexes by 1.2 rad: 0.9 + 1.2 is beyond iCub's range
        angle = 1.2 * s
        elbow = HOME_SEGMENTS["RightForeArm"]
        return {"RightHand": elbow + 0.25 * np.array([np.sin(angle), 0.0, -np.cos(angle)])}

    reference = retarget(human(n=3, positions=bend), robot)
    upper = robot.upper_position_limits[robot.joint_names.index("r_elbow")]
    elbow = values(reference, "r_elbow")
    assert elbow[0] == pytest.approx(0.9)
    assert elbow[1] == pytest.approx(0.9 + 0.6)
    assert elbow[-1] == pytest.approx(upper - 0.02)


@pytest.mark.parametrize(
    "field, value", [("hand_scale", 0.0), ("com_anchor", "x"), ("support_margin", -1.0)]
)
def test_impossible_config_is_a_config_error(field, value):
    with pytest.raises(ConfigError, match=field):
        RetargetConfig(**{field: value})


@pytest.mark.skipif(not DATA_DIR.exists(), reason=DATA_MISSING)
@pytest.mark.parametrize("take", range(1, 7))
def test_recorded_motion_is_tracked_within_bounds(robot, take):
    reference = retarget(read_xsens_segment_csv(DATA_DIR / f"p{take}.csv"), robot)
    assert np.all(np.diff(reference.stamps_ns) == 10_000_000)
    ik = WholeBodyIK(robot)
    hands, drifts = [], []
    for row in reference.values:
        result = ik.step(row)
        assert result.solve_status == "solved"
        assert abs(result.task_errors["com_x"]) <= 1e-4
        ratio = np.abs(result.qdot[robot.v_indices]) / robot.velocity_limits
        assert ratio.max() <= 1.0 + 1e-12
        hands += [result.task_errors["r_hand"], result.task_errors["l_hand"]]
        drifts.append(max(result.task_errors["l_sole"], result.task_errors["r_sole"]))
    assert max(drifts) <= 1e-3
    assert np.sqrt(np.mean(np.square(hands))) <= 0.01
    # The motion is a real one: the hands go down by tens of centimetres.
    assert np.ptp(reference.channel("r_hand_z")) > 0.2
