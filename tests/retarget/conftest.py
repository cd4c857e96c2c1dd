"""Fixtures of the retargeting tests."""

from __future__ import annotations

import pytest

from teleoplog.control import RobotModel


@pytest.fixture(scope="session")
def robot() -> RobotModel:
    """The default iCub model (loaded once)."""
    return RobotModel()
