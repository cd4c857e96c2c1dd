"""Minimum-jerk joint motions."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.sim import CONTROLLED_JOINTS, HOME_JOINTS
from teleoplog.sim.motions import minimum_jerk_profile, minimum_jerk_waypoints, reaching_motion


def test_profile_goes_from_zero_to_one_with_zero_end_velocities():
    u = np.linspace(0, 1, 1001)
    s = minimum_jerk_profile(u)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) >= 0)
    velocity = np.gradient(s, u)
    assert abs(velocity[0]) < 1e-2 and abs(velocity[-1]) < 1e-2
    assert velocity.max() == pytest.approx(1.875, abs=1e-3)  # 15/8 at mid-course


def test_waypoints_are_reached_and_held():
    goal = {"l_elbow": 1.2}
    stamps, positions = minimum_jerk_waypoints([HOME_JOINTS, goal], [0.5], hold_s=0.2)
    assert positions.shape == (1 + 50 + 20, 32) and len(stamps) == len(positions)
    assert np.all(np.diff(stamps) == 10_000_000)
    elbow = CONTROLLED_JOINTS.index("l_elbow")
    assert positions[0, elbow] == HOME_JOINTS["l_elbow"]
    assert np.all(positions[51:, elbow] == 1.2)
    with pytest.raises(ConfigError):
        minimum_jerk_waypoints([HOME_JOINTS, goal], [0.5, 0.5])
    with pytest.raises(ConfigError):
        minimum_jerk_waypoints([HOME_JOINTS, goal], [-1.0])


def test_reaching_motion_leans_and_returns_home_with_level_pelvis():
    _, positions = reaching_motion(1.0, 0.0)
    index = {name: i for i, name in enumerate(CONTROLLED_JOINTS)}
    assert positions[:, index["torso_pitch"]].max() == pytest.approx(0.3)
    home = np.array([HOME_JOINTS[n] for n in CONTROLLED_JOINTS])
    np.testing.assert_allclose(positions[-1], home)
    for side in "lr":
        hip, knee, ankle = (positions[:, index[f"{side}_{j}"]] for j in
                            ("hip_pitch", "knee", "ankle_pitch"))
        np.testing.assert_allclose(ankle, hip + knee, atol=1e-12)
