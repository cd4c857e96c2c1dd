"""Issue 20, point 4: the simulated iCub stays up on real motion with the default options.

Every shared Xsens recording, retargeted, replayed at the paper's delays (tau_f ~ N(750 ms,
100 ms), tau_b 750 ms) with compensation and delayed, by a model trained on the other
recordings, on the MuJoCo robot side. Without the default reference low-pass (the
paper's setting, ``reference_lowpass_s=0``) the robot falls on most of them.
"""

from __future__ import annotations

import pytest

from teleoplog.analysis.real_motion import falls
from teleoplog.replay.config import DEFAULT_REFERENCE_LOWPASS_S, ReplayConfig

pytestmark = pytest.mark.slow


def test_the_default_reference_lowpass_is_on_with_the_ik_only():
    assert ReplayConfig().reference_lowpass_s == DEFAULT_REFERENCE_LOWPASS_S > 0
    assert ReplayConfig(robot_side="simulated").reference_lowpass_s == DEFAULT_REFERENCE_LOWPASS_S
    assert ReplayConfig(ik=False).reference_lowpass_s == 0.0
    assert ReplayConfig(reference_lowpass_s=0.0).reference_lowpass_s == 0.0  # the paper's


def test_no_fall_on_the_xsens_recordings_with_the_default_options(leave_one_out):
    assert falls(leave_one_out) == []


def test_without_the_lowpass_the_simulated_robot_falls(leave_one_out):
    """The paper's setting (no low-pass) is reachable, and the property above is not
    vacuous: the same replays fall without it."""
    assert len(falls(leave_one_out, reference_lowpass_s=0.0)) >= 3
