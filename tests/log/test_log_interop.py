"""Other tools read teleoplog logs: Rerun's MCAP reader and rosbags' AnyReader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.demo_logs import write_demonstration
from teleoplog.data.synth import dataset_specs, synthesize
from teleoplog.log import LogReader, LogWriter
from teleoplog.log.topics import OPERATOR_REFERENCE, ROBOT_JOINT_STATES
from teleoplog.timebase import TICK_NS

JOINTS = ["torso_pitch", "torso_roll", "torso_yaw"]


@pytest.fixture(scope="module")
def generated_log(tmp_path_factory) -> Path:
    """A generated demonstration, plus a JointState topic (which Rerun decodes natively)."""
    path = tmp_path_factory.mktemp("interop") / "demo.mcap"
    spec = next(iter(dataset_specs("goals")))
    write_demonstration(path, synthesize(spec, seed=0), seed=0)
    reference = LogReader(path).columns(OPERATOR_REFERENCE)
    with_joints = path.with_name("demo_joints.mcap")
    with LogWriter(with_joints) as writer:
        for stamp, row in zip(reference.stamps_ns.tolist(), reference.values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, reference.names, row)
            writer.write_joint_state(ROBOT_JOINT_STATES, stamp, JOINTS,
                                     row[[reference.names.index(j) for j in JOINTS]])
    return with_joints


def test_rerun_decodes_joint_states_as_scalars(generated_log: Path, tmp_path: Path) -> None:
    rerun_chunk = pytest.importorskip("rerun.chunk")
    rrd = tmp_path / "demo.rrd"
    rerun_chunk.McapReader(generated_log).stream().write_rrd(
        rrd, application_id="teleoplog-test", recording_id="demo")
    rows: dict[int, list[float]] = {}
    for chunk in rerun_chunk.RrdReader(rrd).stream().to_chunks():
        if chunk.entity_path != f"{ROBOT_JOINT_STATES}/position":
            continue
        batch = chunk.to_record_batch()
        scalars = batch.column("Scalars:scalars").to_pylist()
        times = batch.column("ros2_timestamp").cast("int64").to_pylist()
        rows.update(zip(times, scalars, strict=True))
    assert rows, "Rerun found no /robot/joint_states/position scalars"
    ours = LogReader(generated_log)
    expected = ours.columns(ROBOT_JOINT_STATES)
    assert ours.epoch_ns > 0  # Rerun sees the file's absolute clock, not 1970
    assert sorted(rows) == (expected.stamps_ns + ours.epoch_ns).tolist()
    np.testing.assert_array_equal(np.array([rows[s] for s in sorted(rows)]), expected.values)


def test_rosbags_any_reader_reads_a_bare_log(generated_log: Path) -> None:
    ours = LogReader(generated_log)
    with AnyReader([generated_log]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types == {t: info.type for t, info in ours.topics().items()}
        stamps, values, names = {}, {}, {}
        for connection, log_time, raw in reader.messages():
            msg = reader.deserialize(raw, connection.msgtype)
            stamps.setdefault(connection.topic, []).append(
                msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
            values.setdefault(connection.topic, []).append(np.array(msg.position))
            names[connection.topic] = list(msg.name)  # named vectors are JointStates
            assert (log_time - ours.epoch_ns) % TICK_NS == 0
    assert names[OPERATOR_REFERENCE] == list(REFERENCE_CHANNELS)
    assert names[ROBOT_JOINT_STATES] == JOINTS
    for topic in (OPERATOR_REFERENCE, ROBOT_JOINT_STATES):
        columns = ours.columns(topic)
        np.testing.assert_array_equal(np.array(stamps[topic]),
                                      columns.stamps_ns + ours.epoch_ns)
        np.testing.assert_array_equal(np.stack(values[topic]), columns.values)
