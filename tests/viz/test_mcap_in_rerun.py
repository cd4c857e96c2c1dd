"""A replay output opens in Rerun as MCAP as it is: joint states as scalars, /tf as the link
tree."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import rerun as rr

from teleoplog.log import topics as tp


def _rows(reader: rr.chunk.McapReader, entity: str, component: str):
    times, values = [], []
    for chunk in reader.stream().to_chunks():
        batch = chunk.to_record_batch()
        if chunk.entity_path != entity or component not in batch.schema.names:
            continue
        times += batch.column("message_log_time").cast(pa.int64()).to_pylist()
        values += batch.column(component).to_pylist()
    order = np.argsort(times, kind="stable")
    return np.asarray(times)[order], [values[i] for i in order]


def test_joint_states_are_decoded_as_named_scalars(replay_ik, reader_ik):
    joints = reader_ik.columns(tp.ROBOT_JOINT_STATES)
    reader = rr.chunk.McapReader(replay_ik, include_topic_regex=[tp.ROBOT_JOINT_STATES])
    times, positions = _rows(reader, f"{tp.ROBOT_JOINT_STATES}/position", "Scalars:scalars")
    assert reader_ik.epoch_ns > 0  # Rerun sees the file's absolute clock, not 1970
    np.testing.assert_array_equal(times, joints.log_times_ns + reader_ik.epoch_ns)
    np.testing.assert_array_equal(np.array(positions), joints.values)
    _, names = _rows(reader, f"{tp.ROBOT_JOINT_STATES}/position", "SeriesLines:names")
    assert tuple(names[0]) == joints.names


def test_tf_is_decoded_as_the_link_tree(replay_ik, reader_ik):
    frames = reader_ik.columns(tp.TF)
    children = [name.removesuffix(".x") for name in frames.names if name.endswith(".x")]
    reader = rr.chunk.McapReader(replay_ik, include_topic_regex=["^/tf$"])
    _, parents = _rows(reader, tp.TF, "Transform3D:parent_frame")
    _, child = _rows(reader, tp.TF, "Transform3D:child_frame")
    _, xyz = _rows(reader, tp.TF, "Transform3D:translation")
    by_child = dict(zip((c[0] for c in child), (p[0] for p in parents), strict=True))
    assert by_child["root_link"] == "world" and by_child["r_hip_1"] == "root_link"
    assert len(child) == len(frames.stamps_ns) * len(children)
    first = {c[0]: np.array(t[0]) for c, t in zip(child[:len(children)], xyz, strict=False)}
    for name in children:
        np.testing.assert_allclose(first[name], frames.select(
            [f"{name}.x", f"{name}.y", f"{name}.z"])[0], atol=1e-6)
