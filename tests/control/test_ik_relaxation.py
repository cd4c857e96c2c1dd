"""Infeasible targets: relaxed through the priority levels, reported, never NaN (S1)."""

from __future__ import annotations

import numpy as np
import pytest
from ik_motions import smooth_motion

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control import IKConfig, WholeBodyIK
from teleoplog.home import home_vector

COM_X = REFERENCE_CHANNELS.index("com_x")


@pytest.mark.parametrize("method", ["com", "zmp"])
def test_com_target_outside_support_polygon_is_relaxed_and_reported(robot, method):
    ik = WholeBodyIK(robot, IKConfig(support_method=method))
    reference = smooth_motion({"com_x": 0.15})  # peaks 5 cm beyond the front of the feet
    polygon = ik.shrunk_support_polygon
    statuses = []
    for row in reference:
        result = ik.step(row)
        statuses.append(result.solve_status)
        assert np.all(np.isfinite(result.q)) and np.all(np.isfinite(result.achieved))
        assert result.solve_status != "failed"
        if result.solve_status == "relaxed":
            assert "com_x" in result.relaxed
        assert polygon.signed_distance(result.achieved[:2]) <= 1e-4  # CoM kept inside
        assert max(result.task_errors["l_sole"], result.task_errors["r_sole"]) <= 1e-3
    assert "relaxed" in statuses and statuses[0] == "solved"
    peak = statuses[len(reference) // 2]
    assert peak == "relaxed"


def test_com_goes_back_to_tracking_after_relaxation(robot):
    ik = WholeBodyIK(robot)
    reference = smooth_motion({"com_x": 0.15})
    results = [ik.step(row) for row in reference]
    tail = results[-30:]
    assert all(r.solve_status == "solved" for r in tail)
    assert all(abs(r.task_errors["com_x"]) <= 1e-4 for r in tail)


def test_jump_far_outside_gives_finite_outputs(robot):
    ik = WholeBodyIK(robot)
    reference = home_vector()
    reference[COM_X] = 0.5
    for _ in range(5):
        result = ik.step(reference)
        assert result.solve_status == "relaxed" and result.relaxed[0] == "com_x"
        assert np.all(np.isfinite(result.q)) and np.all(np.isfinite(result.qdot))
        ratio = np.abs(result.qdot[robot.v_indices]) / robot.velocity_limits
        assert ratio.max() <= 1.0 + 1e-12
    x_max = ik.shrunk_support_polygon.vertices[:, 0].max()
    assert result.achieved[COM_X] <= x_max + 1e-4
    assert result.achieved[COM_X] > x_max - 0.01  # as close to the target as allowed


def test_relaxation_is_deterministic(robot):
    reference = smooth_motion({"com_x": 0.15}, duration=2.0)
    runs = []
    for _ in range(2):
        ik = WholeBodyIK(robot)
        runs.append([(r.q, r.relaxed) for r in map(ik.step, reference)])
    for (qa, ra), (qb, rb) in zip(*runs, strict=True):
        assert np.array_equal(qa, qb) and ra == rb
