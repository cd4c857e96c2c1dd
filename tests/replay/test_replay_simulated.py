"""Replay with the MuJoCo robot side: physics, status and the delayed video."""

from __future__ import annotations

import numpy as np

from teleoplog.log import LogReader
from teleoplog.log import topics as tp
from teleoplog.replay.api import fall_warning, replay_log, summarize_result
from teleoplog.replay.config import ReplayConfig
from teleoplog.sim.cameras import rendering_unavailable_reason


def test_simulated_robot_stands_and_its_video_reaches_the_operator_late(tmp_path, test_log):
    out = tmp_path / "sim.mcap"
    result, summary = replay_log(test_log, out, None,
                                 ReplayConfig(predictor="delayed", robot_side="simulated"))
    assert not result.ticks.fallen.any()
    assert summary["fallen_ticks"] == 0 and summary["fell_at_s"] is None
    assert fall_warning(test_log, summary) is None
    weight = result.ticks.contact_forces.sum(axis=1)
    assert np.mean(np.abs(weight - np.median(weight)) < 0.2 * np.median(weight)) > 0.99, \
        "the feet carry the robot's weight"
    assert summary["feedback_rms"]["r_hand_x"] < 0.1
    reader = LogReader(out)
    if rendering_unavailable_reason() is not None:
        return
    robot_view = reader.columns(tp.ROBOT_ACHIEVED)
    assert robot_view.values.shape[0] == len(result.ticks.tick_ns)
    sent = [s for _, s, _ in reader.messages([f"{tp.CAMERA_PREFIX}/head/compressed"])]
    shown = [s for _, s, _ in reader.messages([f"{tp.OPERATOR_CAMERA_PREFIX}/head/compressed"])]
    assert len(sent) >= 80 and len(shown) == len(sent)
    assert all(b - a == 750_000_000 for a, b in zip(sent, shown, strict=True))


def test_a_fall_is_in_the_summary_and_warned_about(test_log):
    """The summary says when the robot first fell and for how long (the replay's own
    record of the simulated robot's status, here set as a fall from tick 120 on)."""
    result, _ = replay_log(test_log, None, None, ReplayConfig(predictor="delayed", ik=False))
    result.ticks.fallen[120:] = True
    summary = summarize_result(result)
    assert summary["fell_at_s"] == 1.2
    assert summary["fallen_ticks"] == len(result.ticks.tick_ns) - 120
    warning = fall_warning(test_log, summary)
    assert warning.startswith(f"{test_log}: the simulated robot fell 1.20 s into the replay")
