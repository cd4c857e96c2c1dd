"""The IK's commands for the sample motions, executed with physics: the robot stays up."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog.sim.config import CameraConfig, SimConfig
from teleoplog.sim.stream import simulate_joint_stream

SAMPLES = Path(__file__).resolve().parents[2] / "sample_logs" / "multiple-tasks"
EVERY_MOTION = sorted(SAMPLES.rglob("*.mcap"))


@pytest.mark.parametrize("log", EVERY_MOTION, ids=lambda p: "/".join(p.parts[-3:]))
def test_every_task_keeps_the_robot_standing_and_tracked(log):
    result, _ = replay_log(log, None, None, ReplayConfig(predictor="delayed"))
    ticks = result.ticks
    simulated = simulate_joint_stream(ticks.tick_ns, ticks.joint_names, ticks.joint_positions,
                                      SimConfig(cameras=CameraConfig(enabled=False)))
    assert not simulated.fell
    assert np.max(simulated.tracking_rms()) < 0.05
