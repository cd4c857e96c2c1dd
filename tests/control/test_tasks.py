"""S1's task objects: each one's Jacobian is the derivative of its rows, and the IK finds
their rows by channel name (a task set in another order solves the same QP)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from ik_motions import smooth_motion

from teleoplog.control import IKConfig, WholeBodyIK
from teleoplog.control.kinematics import Kinematics
from teleoplog.control.robot import REPORTED_FRAMES
from teleoplog.control.tasks import ComTask, ContactTask, FramePositionTask, s1_tasks

STEP = 1e-6


def kinematics_at(robot, q):
    kinematics = Kinematics(robot, REPORTED_FRAMES)
    kinematics.update(q)
    return kinematics


def bent(robot):
    """A configuration away from home (so that no Jacobian is trivially sparse)."""
    q = robot.configuration({"torso_pitch": 0.3, "r_elbow": 0.6, "l_shoulder_pitch": -0.4,
                             "r_knee": -0.5, "l_hip_pitch": 0.3})
    q[:3] += [0.01, -0.02, 0.0]
    return q


@pytest.mark.parametrize("index", range(5))
def test_each_channel_task_jacobian_is_the_derivative_of_its_rows(robot, index):
    tasks = s1_tasks(robot, IKConfig())
    task = (*tasks.equalities, *tasks.costs)[index]
    q = bent(robot)
    kinematics = kinematics_at(robot, q)
    task.bind(kinematics)
    jacobian = np.zeros((len(task.channels), robot.nv))
    value = task.update(kinematics, jacobian).copy()
    np.testing.assert_array_equal(value, task.achieved(kinematics))
    rng = np.random.default_rng(index)
    for _ in range(3):
        direction = rng.normal(size=robot.nv)
        ahead = kinematics_at(robot, pin.integrate(robot.model, q, STEP * direction))
        behind = kinematics_at(robot, pin.integrate(robot.model, q, -STEP * direction))
        task.bind(ahead)
        derivative = (task.achieved(ahead) - task.achieved(behind)) / (2 * STEP)
        np.testing.assert_allclose(jacobian @ direction, derivative, rtol=1e-5, atol=1e-7)


def test_contact_error_is_zero_where_held_and_shrinks_along_its_jacobian(robot):
    q = bent(robot)
    kinematics = kinematics_at(robot, q)
    contact = ContactTask("l_sole")
    contact.bind(kinematics)
    contact.hold(kinematics)
    rows, error = np.zeros((6, robot.nv)), np.full(6, np.nan)
    contact.update(kinematics, rows, error)
    assert np.abs(error).max() <= 1e-15
    direction = np.random.default_rng(1).normal(size=robot.nv)
    moved = kinematics_at(robot, pin.integrate(robot.model, q, STEP * direction))
    contact.update(moved, np.zeros((6, robot.nv)), error)
    # log6(T^-1 T*) after a small motion J dq of the frame: -J dq to first order.
    np.testing.assert_allclose(error, -STEP * rows @ direction, rtol=1e-4, atol=1e-11)


def test_task_axes_must_be_contiguous():
    with pytest.raises(ValueError, match="contiguous"):
        ComTask("xz", 1.0)
    with pytest.raises(ValueError, match="contiguous"):
        FramePositionTask("r_hand", "xz", 1.0)


def test_tasks_in_another_order_solve_the_same_qp(robot):
    """The rows are found by channel name: reversing the cost tasks and the posture
    channels reorders the QP's rows, not its solution."""
    config = IKConfig()
    tasks = s1_tasks(robot, config)
    posture = tasks.posture
    reversed_posture = type(posture)(
        robot, dict(reversed(list(posture.weights.items()))), config.home_posture_weight,
        dict(zip(robot.model_order, posture.joint_home, strict=True)),
    )
    shuffled = dataclasses.replace(tasks, costs=tasks.costs[::-1], posture=reversed_posture)
    assert shuffled.channels != tasks.channels
    reference = smooth_motion({"com_x": 0.02, "torso_pitch": 0.3, "r_hand_x": 0.15,
                               "l_hand_y": 0.1, "neck_yaw": 0.4})[:150]
    ours, theirs = WholeBodyIK(robot, config), WholeBodyIK(robot, config, tasks=shuffled)
    for row in reference:
        a, b = ours.step(row), theirs.step(row)
        assert a.channels == b.channels
        assert np.abs(a.qdot - b.qdot).max() <= 1e-9
        assert np.abs(a.achieved - b.achieved).max() <= 1e-9
    assert np.abs(ours.q - theirs.q).max() <= 1e-9


def test_a_task_set_missing_a_channel_is_refused(robot):
    tasks = s1_tasks(robot, IKConfig())
    with pytest.raises(ValueError, match="REFERENCE_CHANNELS"):
        WholeBodyIK(robot, tasks=dataclasses.replace(tasks, costs=tasks.costs[1:]))
