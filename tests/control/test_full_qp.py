"""The IK's tick is the optimum of S1's QP, built here independently.

These tests build the 38-variable S1 QP of one tick directly from pinocchio (base and
joints as variables, both soles and com_x as 13 equality rows), solve it with proxsuite
alone (DenseQP without its active-set step) to a tight tolerance, and check that the IK's
velocity (the active-set step, or proxsuite) meets all 13 equalities and has the same
cost and the same velocity.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from ik_motions import smooth_motion

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.control import HOME_JOINTS, IKConfig, WholeBodyIK, achieved_reference
from teleoplog.control.limits import JointVelocityBoxes
from teleoplog.control.qp import DenseQP
from teleoplog.control.tasks import POSTURE_WEIGHT_OF

DT = 0.01
EPS = 1e-9  # both solvers to this tolerance, so that their solutions can be compared closely
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL


def full_qp(ik: WholeBodyIK, sole_references, reference, velocity, relax_com_x: bool):
    """S1 over the 38 velocities at the IK's state, before its next tick (support "com")."""
    robot, config = ik.robot, ik.config
    model, data = robot.model, robot.model.createData()
    q = ik.q
    Jcom = pin.jacobianCenterOfMass(model, data, q)
    com = data.com[0].copy()
    pin.updateFramePlacements(model, data)

    def jacobian(frame: str, kind: pin.ReferenceFrame) -> np.ndarray:
        return pin.getFrameJacobian(model, data, robot.frame_id(frame), kind)

    start = reference - velocity * DT
    desired = velocity + config.task_gain * (start - achieved_reference(robot, q)) / DT
    at = {c: i for i, c in enumerate(REFERENCE_CHANNELS)}
    # Cost: Cartesian rows (com_y, waist z, hands) and postural terms, damping (S1).
    cost_channels = ["com_y", "waist_z", *(f"{s}_hand_{a}" for s in "rl" for a in "xyz")]
    weights = [config.com_y_weight, config.waist_height_weight] + [config.hand_weight] * 6
    scale = np.sqrt(weights) / config.cartesian_scale
    rows = np.vstack([Jcom[1], jacobian("root_link", LWA)[2], jacobian("r_hand", LWA)[:3],
                      jacobian("l_hand", LWA)[:3]]) * scale[:, None]
    joints = robot.model_order  # q[7:], v[6:]
    joint_weight = np.array([
        getattr(config, POSTURE_WEIGHT_OF[j]) if j in POSTURE_CHANNELS
        else config.home_posture_weight for j in joints
    ])
    H = rows.T @ rows + np.diag(np.concatenate([np.zeros(6), joint_weight]) + config.damping)
    g = -rows.T @ (scale * desired[[at[c] for c in cost_channels]])
    posture = config.task_gain * (np.array([HOME_JOINTS[j] for j in joints]) - q[7:]) / DT
    for channel in POSTURE_CHANNELS:
        posture[joints.index(channel)] = desired[at[channel]]
    g[6:] -= joint_weight * posture
    # Equalities: both soles held where they were at reset (6D each), com_x.
    gain = config.constraint_gain / DT
    soles = [
        pin.log6(data.oMf[robot.frame_id(f)].actInv(reference_placement)).vector * gain
        for f, reference_placement in zip(("l_sole", "r_sole"), sole_references, strict=True)
    ]
    com_x_velocity = velocity[at["com_x"]] + gain * (start[at["com_x"]] - com[0])
    A = np.vstack([jacobian("l_sole", LOCAL), jacobian("r_sole", LOCAL), Jcom[0]])
    b = np.concatenate([soles[0], soles[1], [com_x_velocity]])
    # Support polygon (static projection of the linearised CoM).
    polygon = ik.shrunk_support_polygon
    C = DT * polygon.normals @ Jcom[:2]
    upper = polygon.offsets - polygon.normals @ com[:2]
    if relax_com_x:  # relaxation level 1: com_x becomes a cost term toward the polygon
        x_lo, x_hi = polygon.vertices[:, 0].min(), polygon.vertices[:, 0].max()
        reachable = min(max(com[0] + DT * com_x_velocity, x_lo), x_hi)
        weight = np.sqrt(config.relaxed_com_x_weight) / config.cartesian_scale
        row = Jcom[0] * weight
        H = H + np.outer(row, row)
        g = g - row * (reachable - com[0]) / DT * weight
        A, b = A[:12], b[:12]  # the soles' rows remain
    # Box: the joints' velocity and position limits; the base is free.
    lower_box, upper_box = np.full(model.nv, -np.inf), np.full(model.nv, np.inf)
    order = [robot.joint_names.index(j) for j in robot.model_order]
    JointVelocityBoxes(
        robot.lower_position_limits[order], robot.upper_position_limits[order],
        robot.velocity_limits[order],
    ).fill(q[7:], DT, config.limit_gain, lower_box[6:], upper_box[6:])
    return H, g, A, b, C, np.full(len(upper), -np.inf), upper, lower_box, upper_box


def tracked_until(robot, displacements, ticks, active_set_step=True):
    """An IK (tight solver tolerance) run for ``ticks`` ticks of a motion, the soles'
    placements at its reset, and the motion's next row (reference and velocity)."""
    ik = WholeBodyIK(robot, IKConfig(solver_eps_abs=EPS, active_set_step=active_set_step))
    reference = smooth_motion(displacements)
    velocity = np.gradient(reference, DT, axis=0)
    for row, rate in zip(reference[:ticks], velocity[:ticks], strict=True):
        result = ik.step(row, reference_velocity=rate)
    return ik, result.sole_references, reference[ticks], velocity[ticks]


@pytest.mark.parametrize(
    "displacements, ticks, status",
    [
        # Mid-motion, a hip joint on its bound, the CoM moving forward.
        ({"com_x": 0.02, "torso_pitch": 0.3, "waist_z": -0.05, "r_hand_x": 0.15,
          "l_hand_y": 0.1, "neck_yaw": 0.5, "torso_yaw": 0.3, "r_elbow": 0.3}, 120, "solved"),
        # The com_x target beyond the front of the feet: com_x relaxed into the cost.
        ({"com_x": 0.15}, 100, "relaxed"),
    ],
)
def test_the_ik_solves_the_full_qp(robot, displacements, ticks, status):
    ik, soles, reference, velocity = tracked_until(robot, displacements, ticks)
    H, g, A, b, C, lower, upper, lower_box, upper_box = full_qp(
        ik, soles, reference, velocity, relax_com_x=status == "relaxed")
    full = DenseQP(robot.nv, len(b), len(upper), EPS, 1000, active_set_step=False).solve(
        H, g, A, b, C, lower, upper, lower_box, upper_box)
    assert full.ok
    result = ik.step(reference, reference_velocity=velocity)
    assert result.solve_status == status
    assert result.iterations == 0  # the active-set step gave it: that is what is checked
    qdot = result.qdot
    # The equalities of the full problem (13, or the soles' 12 when com_x is relaxed).
    assert np.abs(A @ qdot - b).max() <= 10 * EPS
    assert np.all(qdot[6:] >= lower_box[6:]) and np.all(qdot[6:] <= upper_box[6:])
    assert np.all(C @ qdot <= upper + 10 * EPS)
    # The same optimum: cost and velocity.
    def cost(x):
        return 0.5 * x @ H @ x + g @ x

    assert cost(qdot) == pytest.approx(cost(full.x), rel=1e-8, abs=1e-8)
    assert np.abs(qdot - full.x).max() <= 1e-6
    # The tick is a real test: the base moves, an inequality is active.
    assert np.abs(qdot[:6]).max() > 1e-3
    on_box = np.isclose(full.x[6:], lower_box[6:], atol=1e-7, rtol=0.0) | np.isclose(
        full.x[6:], upper_box[6:], atol=1e-7, rtol=0.0)
    on_polygon = C @ full.x >= upper - 1e-7
    assert on_box.any() or on_polygon.any()


def test_without_the_active_set_step_proxsuite_solves_every_tick_to_the_same_motion(robot):
    reference = smooth_motion({"com_x": 0.02, "torso_pitch": 0.3, "r_hand_x": 0.15,
                               "l_hand_y": 0.1})[:150]
    runs = {}
    for step in (True, False):
        ik = WholeBodyIK(robot, IKConfig(solver_eps_abs=EPS, active_set_step=step))
        iterations = [ik.step(row).iterations for row in reference]
        runs[step] = ik.q, np.array(iterations)
    assert np.all(runs[False][1] > 0)           # proxsuite on every tick
    assert np.mean(runs[True][1] == 0) > 0.9    # the step on nearly every tick
    assert np.abs(runs[True][0] - runs[False][0]).max() <= 1e-6
