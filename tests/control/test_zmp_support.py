"""The ZMP support option (S1's balance inequality as a cart-table ZMP): no trapped CoM."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control import IKConfig, WholeBodyIK
from teleoplog.control.support_limit import ZMP_COM_DEPTH, capture_lead
from teleoplog.errors import ConfigError
from teleoplog.home import home_vector

COM_X = REFERENCE_CHANNELS.index("com_x")
DT = 0.01
GRAVITY = 9.81


def out_and_back(ik: WholeBodyIK) -> np.ndarray:
    """com_x from home to 5 cm beyond the front of the support polygon in 1 s, held 0.5 s,
    back home in 1 s, held 2 s (T x 20 at 100 Hz; the other channels at home)."""
    t = np.arange(450) * DT
    up = np.sin(0.5 * np.pi * np.clip(t, 0.0, 1.0)) ** 2
    down = np.sin(0.5 * np.pi * np.clip(t - 1.5, 0.0, 1.0)) ** 2
    reference = np.tile(home_vector(), (len(t), 1))
    beyond = ik.shrunk_support_polygon.vertices[:, 0].max() + 0.05 - reference[0, COM_X]
    reference[:, COM_X] += beyond * (up - down)
    return reference


@pytest.mark.parametrize("method", ["com", "zmp"])
def test_com_comes_back_from_the_front_edge(robot, method):
    """Pushed to the front of the support polygon by a target beyond it, the CoM follows
    the target back inside: close to it 1 s after its return, on it (solved) 1.5 s after."""
    ik = WholeBodyIK(robot, IKConfig(support_method=method))
    results = [ik.step(row) for row in out_and_back(ik)]
    front = ik.shrunk_support_polygon.vertices[:, 0].max()
    peak = results[140]  # the target held 5 cm beyond the front edge
    assert "com_x" in peak.relaxed
    assert peak.achieved[COM_X] > front - 0.02  # the CoM was pushed to the front
    assert abs(results[350].task_errors["com_x"]) <= 1e-3  # 1 s after the target's return
    settled = results[-50:]
    assert all(r.solve_status == "solved" for r in settled)
    assert max(abs(r.task_errors["com_x"]) for r in settled) <= 1e-4


def test_zmp_is_never_relaxed_out_to_the_edge_and_back(robot):
    """The capture-point rows stop the CoM before the front edge and the ZMP rows keep room
    to bring it back: the ZMP (from the achieved CoM's finite differences) stays in the
    shrunk polygon throughout, without ever relaxing the ZMP rows."""
    ik = WholeBodyIK(robot, IKConfig(support_method="zmp"))
    results = [ik.step(row) for row in out_and_back(ik)]
    assert not any("zmp" in r.relaxed for r in results)
    com = np.array([robot.center_of_mass(r.q) for r in results])
    acceleration = np.diff(com, 2, axis=0) / DT**2
    zmp = com[1:-1, :2] - (com[1:-1, 2:3] / GRAVITY) * acceleration[:, :2]
    polygon = ik.shrunk_support_polygon
    assert max(polygon.signed_distance(p) for p in zmp) <= 1e-3
    # The CoM itself stayed in its own polygon, ZMP_COM_DEPTH inside the ZMP's.
    assert max(ik.com_support_polygon.signed_distance(c) for c in com) <= 1e-4


@pytest.mark.parametrize("depth", [ZMP_COM_DEPTH, 0.025])
def test_com_polygon_is_inside_the_zmp_polygon_by_the_depth(robot, depth):
    zmp_ik = WholeBodyIK(robot, IKConfig(support_method="zmp", zmp_com_depth=depth))
    zmp_polygon, com_polygon = zmp_ik.shrunk_support_polygon, zmp_ik.com_support_polygon
    depths = [zmp_polygon.signed_distance(v) for v in com_polygon.vertices]
    assert np.allclose(depths, -depth, atol=1e-12)
    static_ik = WholeBodyIK(robot)
    assert static_ik.com_support_polygon is static_ik.shrunk_support_polygon


def test_bad_com_depths_are_refused(robot):
    with pytest.raises(ConfigError, match="zmp_com_depth"):
        IKConfig(zmp_com_depth=-0.01)
    with pytest.raises(ConfigError, match="inside the ZMP's polygon"):
        WholeBodyIK(robot, IKConfig(support_method="zmp", zmp_com_depth=0.5))


@settings(max_examples=30, deadline=None)
@given(
    com_height=st.floats(0.2, 1.2), dt=st.floats(0.001, 0.05),
    start=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.5, 0.5)),
    zmps=st.lists(st.floats(-0.1, 0.1), min_size=1, max_size=20),
)
def test_capture_point_diverges_from_the_zmp(com_height, dt, start, zmps):
    """With the ZMP rows' discrete cart-table (cdot_k = cdot_(k-1) + g/c_z dt (c_k - zmp_k),
    c_(k+1) = c_k + cdot_k dt), xi = c + alpha cdot_(k-1) obeys xi' - zmp = lambda (xi - zmp)."""
    alpha = capture_lead(com_height, GRAVITY, dt)
    omega_squared = GRAVITY / com_height
    growth = 1.0 / (1.0 - alpha * omega_squared * dt)
    assert growth > 1.0 and math.isclose(alpha, 1 / math.sqrt(omega_squared) - dt / 2,
                                         rel_tol=0.05)
    c, velocity = start
    for zmp in zmps:
        xi = c + alpha * velocity
        velocity = velocity + omega_squared * dt * (c - zmp)
        c = c + velocity * dt
        assert math.isclose(c + alpha * velocity - zmp, growth * (xi - zmp),
                            rel_tol=1e-9, abs_tol=1e-12)
