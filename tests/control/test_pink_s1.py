"""pink (pin-pink, the bench extra) solving S1's exact rows gives our IK's velocities.

At every tick of a motion, pink is put at our IK's configuration and solves the same S1
(teleoplog.control.pink_s1: the same tasks, weights, equalities, support polygon and
bounds) with proxqp and with daqp; its velocity must be ours within 1e-6 rad/s. The
motions press on the support polygon and on the joint bounds, so that the inequalities
take part.
"""

from __future__ import annotations

import numpy as np
import pytest
from ik_motions import smooth_motion

from teleoplog.control import WholeBodyIK

pytest.importorskip("pink", reason="pink (pin-pink) is not installed: pip install -e '.[bench]'")
from teleoplog.control.pink_s1 import PinkS1, quiet_pink  # noqa: E402

DT = 0.01
MOTIONS = {
    # A hip on its bound, the torso and hands far out, com_x moving (the benchmark's).
    "everything": {"com_x": 0.02, "torso_pitch": 0.3, "waist_z": -0.05, "r_hand_x": 0.15,
                   "l_hand_y": 0.1, "neck_yaw": 0.5, "torso_yaw": 0.3, "r_elbow": 0.3},
    # com_y beyond the feet (a cost): the support polygon holds the CoM on its edge.
    "lean_aside_beyond_the_feet": {"com_y": 0.15, "r_hand_y": -0.1},
}
SOLVERS = {"proxqp": {"eps_abs": 1e-9}, "daqp": {}}


@pytest.mark.parametrize("solver", sorted(SOLVERS))
@pytest.mark.parametrize("motion", sorted(MOTIONS))
def test_pink_on_s1s_rows_gives_our_velocities(robot, motion, solver):
    if solver == "daqp":
        pytest.importorskip("daqp", reason="daqp is not installed: pip install -e '.[bench]'")
    quiet_pink()
    reference = smooth_motion(MOTIONS[motion])[:160]
    velocity = np.gradient(reference, DT, axis=0)
    ik = WholeBodyIK(robot)
    peer = PinkS1(robot, solver=solver, **SOLVERS[solver])
    differences, active_polygon = [], 0
    for row, rate in zip(reference, velocity, strict=True):
        peer.set_configuration(ik.q)
        theirs = peer.solve(row, rate, DT)
        result = ik.step(row, reference_velocity=rate)
        assert result.solve_status == "solved"
        differences.append(np.abs(theirs - result.qdot).max())
        polygon = ik.shrunk_support_polygon
        active_polygon += polygon.signed_distance(result.achieved_on(["com_x", "com_y"])) > -1e-4
    assert max(differences) <= 1e-6
    assert np.median(differences) <= 1e-7  # the same problem, not merely a close one
    if motion == "lean_aside_beyond_the_feet":
        assert active_polygon >= 20  # the CoM held on the polygon's edge
