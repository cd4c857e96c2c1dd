"""Shared fixtures: one reset simulator per test, one reaching-motion run per session."""

from __future__ import annotations

import pytest

from teleoplog.sim import CONTROLLED_JOINTS, RobotSimulator, SimConfig, simulate_joint_stream
from teleoplog.sim.motions import reaching_motion


@pytest.fixture
def simulator():
    sim = RobotSimulator(SimConfig())
    sim.reset()
    yield sim
    sim.close()


@pytest.fixture(scope="session")
def reaching_run():
    """The commands of a whole-body reaching motion and what the robot did."""
    stamps, positions = reaching_motion(duration_s=1.5, hold_s=0.3)
    result = simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, SimConfig())
    return stamps, positions, result
