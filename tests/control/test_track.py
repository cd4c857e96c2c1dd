"""Tracking reference streams and logs (teleoplog track's library side)."""

from __future__ import annotations

import numpy as np
import pytest
from ik_motions import smooth_motion

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control.track import TRACKING_SUMMARY, track_log, track_reference
from teleoplog.errors import LogFormatError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import topics as tp

MOTION = {"r_hand_x": 0.1, "torso_pitch": 0.2, "waist_z": -0.03, "com_x": 0.01}


def stamps(n: int) -> np.ndarray:
    return np.arange(n, dtype=np.int64) * 10_000_000 + 5_000_000_000


def test_track_reference_summary_matches_results(robot):
    reference = smooth_motion(MOTION, duration=1.5)
    tracking = track_reference(stamps(len(reference)), reference, REFERENCE_CHANNELS, robot,
                               settle_ticks=0)
    assert len(tracking.results) == len(reference)
    hands = [[r.task_errors["r_hand"], r.task_errors["l_hand"]] for r in tracking.results]
    summary = tracking.summary
    assert summary["ticks"] == len(reference)
    assert summary["hand_rms_m"] == pytest.approx(np.sqrt(np.mean(np.square(hands))))
    assert summary["hand_rms_m"] <= 0.01 and summary["sole_max_drift_m"] <= 1e-3
    assert summary["relaxed_ticks"] == 0 and summary["failed_ticks"] == 0


def test_settling_starts_on_the_first_reference(robot):
    reference = smooth_motion(MOTION, duration=1.0)
    reference += np.array([0.0] * 9 + [0.0, 0.3] + [0.0] * 9)  # neck_yaw away from home
    settled = track_reference(stamps(len(reference)), reference, REFERENCE_CHANNELS, robot)
    first = settled.results[0]
    assert abs(first.task_errors["neck_yaw"]) < 0.01
    assert first.solve_status == "solved"


@pytest.mark.parametrize(
    "stamp_fix, channels, message",
    [
        (lambda s: s[::-1], REFERENCE_CHANNELS, "strictly increasing"),
        (lambda s: s, REFERENCE_CHANNELS[:-1] + ("something",), "lacks channels: l_wrist_prosup"),
    ],
)
def test_bad_streams(robot, stamp_fix, channels, message):
    reference = smooth_motion(MOTION, duration=0.1)
    with pytest.raises(LogFormatError, match=message):
        track_reference(stamp_fix(stamps(len(reference))), reference, channels, robot)


def _reference_log(path, reference, channels=REFERENCE_CHANNELS):
    with LogWriter(path, metadata={"demonstration": {"task": "wave", "dataset": "test"}}) as w:
        for stamp, row in zip(stamps(len(reference)).tolist(), reference, strict=True):
            w.write_reference(tp.OPERATOR_REFERENCE, stamp, channels, row)
    return path


def test_track_log_writes_what_the_robot_did(tmp_path, robot):
    reference = smooth_motion(MOTION, duration=1.0)
    source = _reference_log(tmp_path / "ref.mcap", reference)
    out, summary = track_log(source, tmp_path / "out.mcap", settle_ticks=10)
    reader = LogReader(out)
    for topic in (tp.OPERATOR_REFERENCE, tp.ROBOT_JOINT_STATES, tp.ROBOT_ACHIEVED,
                  tp.ROBOT_STATUS, tp.TF):
        assert reader.topics()[topic].count == len(reference), topic
    joints = reader.columns(tp.ROBOT_JOINT_STATES)
    assert joints.names == robot.joint_names
    assert np.array_equal(joints.stamps_ns, stamps(len(reference)))
    achieved = reader.columns(tp.ROBOT_ACHIEVED)
    assert achieved.names == REFERENCE_CHANNELS
    error = achieved.select(["r_hand_x", "r_hand_y", "r_hand_z"]) - reference[:, 3:6]
    assert np.sqrt(np.mean(np.sum(error**2, axis=1))) <= 0.01
    frames = reader.columns(tp.TF)
    assert "l_sole.z" in frames.names and np.abs(frames.column("l_sole.z")).max() < 1e-3
    meta = reader.metadata()
    assert float(meta[TRACKING_SUMMARY]["hand_rms_m"]) == pytest.approx(summary["hand_rms_m"])
    assert meta["demonstration"]["task"] == "wave"
    assert "track" in meta["provenance"]["command"]


def test_track_log_is_byte_reproducible(tmp_path):
    source = _reference_log(tmp_path / "ref.mcap", smooth_motion(MOTION, duration=0.5))
    first, _ = track_log(source, tmp_path / "a.mcap", settle_ticks=5)
    second, _ = track_log(source, tmp_path / "b.mcap", settle_ticks=5)
    assert first.read_bytes() == second.read_bytes()


def test_track_log_without_the_topic(tmp_path):
    source = _reference_log(tmp_path / "ref.mcap", smooth_motion(MOTION, duration=0.1))
    with pytest.raises(LogFormatError, match="no topic /controller/reference"):
        track_log(source, tmp_path / "out.mcap", topic=tp.CONTROLLER_REFERENCE)
    assert not (tmp_path / "out.mcap").exists()
