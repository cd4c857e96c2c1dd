"""Joint velocity bounds and position limits as velocity bounds over one step (S1)."""

from __future__ import annotations

import numpy as np

from teleoplog.control.limits import (
    CONTROL_POSITION_LIMITS,
    LEG_VELOCITY_CAP,
    JointVelocityBoxes,
    position_limits,
    velocity_limits,
)


def box(q, lower=-1.0, upper=1.0, vmax=2.0, dt=0.01, gain=0.5):
    lo, hi = np.zeros(1), np.zeros(1)
    JointVelocityBoxes(np.array([lower]), np.array([upper]), np.array([vmax])).fill(
        np.array([q]), dt, gain, lo, hi
    )
    return float(lo[0]), float(hi[0])


def test_far_from_limits_the_velocity_bound_applies():
    assert box(0.0) == (-2.0, 2.0)


def test_near_a_limit_the_step_may_cover_gain_of_the_distance():
    lo, hi = box(0.995)
    assert lo == -2.0
    assert np.isclose(hi, 0.5 * 0.005 / 0.01)
    lo, hi = box(-0.999)
    assert np.isclose(lo, -0.5 * 0.001 / 0.01) and hi == 2.0


def test_outside_the_limits_the_box_points_back_and_is_not_empty():
    lo, hi = box(1.5)
    assert lo <= hi <= 0.0 and lo == -2.0
    lo, hi = box(-3.0)
    assert 0.0 < lo <= hi == 2.0


def test_never_steps_past_a_limit():
    q = 0.9
    for _ in range(50):
        q += box(q)[1] * 0.01
        assert q <= 1.0


def test_velocity_limits_replace_placeholders_and_cap_legs():
    limits = velocity_limits(
        ["r_elbow", "l_knee", "l_hip_pitch", "mystery"],
        {"r_elbow": 50000.0, "l_knee": 7.64, "l_hip_pitch": 5.1, "mystery": 50000.0},
    )
    assert limits.tolist() == [3.0, LEG_VELOCITY_CAP, 5.0, LEG_VELOCITY_CAP]


def test_control_position_limits_only_tighten():
    names = list(CONTROL_POSITION_LIMITS) + ["r_elbow"]
    lower, upper = position_limits(names, np.full(len(names), -2.0), np.full(len(names), 0.07))
    assert np.all(lower >= -2.0) and np.all(upper <= 0.07)
    assert upper[names.index("l_knee")] == -0.1
    assert upper[-1] == 0.07


def test_preallocated_boxes_follow_the_formula_inside_near_and_outside_the_limits():
    rng = np.random.default_rng(3)
    lower, upper = -rng.uniform(0.1, 2.0, 40), rng.uniform(0.1, 2.0, 40)
    vmax = rng.uniform(0.5, 5.0, 40)
    boxes = JointVelocityBoxes(lower, upper, vmax)
    for _ in range(20):
        q = rng.uniform(-3.0, 3.0, 40)  # inside, near and outside the limits
        expected_lo = np.clip(0.5 * (lower - q) / 0.01, -vmax, vmax)
        expected_hi = np.maximum(np.minimum(0.5 * (upper - q) / 0.01, vmax), expected_lo)
        lo, hi = np.full(40, np.nan), np.full(40, np.nan)
        boxes.fill(q, 0.01, 0.5, lo, hi)
        np.testing.assert_allclose(lo, expected_lo, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(hi, expected_hi, rtol=1e-12, atol=1e-12)
        assert np.all(lo <= hi)
