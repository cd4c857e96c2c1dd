"""Columnar reads give what per-message decoding gives (rosbags and mcap-ros2-support)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_typestore

from teleoplog.errors import LogFormatError, SchemaError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.columnar import numeric_fields
from teleoplog.timebase import NS_PER_S, TICK_NS

NAMES = ["torso_pitch", "torso_roll", "torso_yaw", "neck_pitch"]


def _per_message_mcap_ros2(path: Path, topic: str, field: str):
    """Stamps, values, log times by mcap-ros2-support's own decoder (no rosbags)."""
    stamps, rows, log_times = [], [], []
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, _, message, msg in reader.iter_decoded_messages(topics=[topic],
                                                               log_time_order=True):
            stamps.append(msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec)
            rows.append(list(getattr(msg, field)))
            log_times.append(message.log_time)
    return np.array(stamps), np.array(rows, dtype=np.float64), np.array(log_times)


def _per_message_rosbags(path: Path, topic: str, field: str):
    """Stamps and values by rosbags' stock ROS 2 typestore plus the log's own schemas."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    reader = LogReader(path)
    typename = reader.topic_type(topic)
    if typename.startswith("teleoplog_msgs/"):
        from rosbags.typesys import get_types_from_msg

        with open(path, "rb") as stream:
            schema = next(s for s in make_reader(stream).get_summary().schemas.values()
                          if s.name == typename)
        store.register(_types_from_schema(schema.data.decode(), typename, get_types_from_msg))
    times, payloads = reader.raw(topic)
    times = times + reader.epoch_ns  # the file's own clock, as the other decoder's
    msgs = [store.deserialize_cdr(p, typename) for p in payloads]
    stamps = np.array([x.header.stamp.sec * NS_PER_S + x.header.stamp.nanosec for x in msgs])
    return stamps, np.array([list(getattr(x, field)) for x in msgs], dtype=np.float64), times


def _types_from_schema(text: str, typename: str, get_types_from_msg) -> dict:
    """The ros2msg schema text of the log (main type, then ``MSG:`` dependencies)."""
    parts = text.split("=" * 80 + "\n")
    types = get_types_from_msg(parts[0], typename)
    for part in parts[1:]:
        header, _, body = part.partition("\n")
        name = header.removeprefix("MSG: ").strip()
        if "/msg/" not in name:
            name = name.replace("/", "/msg/")
        types.update(get_types_from_msg(body, name))
    return {k: v for k, v in types.items() if k.startswith("teleoplog_msgs/")}


def _assert_same_as_decoders(path: Path, topic: str, field: str) -> None:
    """Columns are on teleoplog's clock: the file's less the time base's epoch."""
    reader = LogReader(path)
    columns = reader.columns(topic, field)
    for decode in (_per_message_mcap_ros2, _per_message_rosbags):
        stamps, values, log_times = decode(path, topic, field)
        np.testing.assert_array_equal(columns.stamps_ns + reader.epoch_ns, stamps)
        np.testing.assert_array_equal(columns.log_times_ns + reader.epoch_ns, log_times)
        assert columns.values.shape == values.shape
        np.testing.assert_array_equal(columns.values, values)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(7)


def test_joint_state_columns_equal_per_message_decoding(tmp_path: Path, rng) -> None:
    path = tmp_path / "js.mcap"
    with LogWriter(path, chunk_size=4096) as writer:
        for i in range(300):
            # log time after the stamp, with jitter: the two clocks stay apart
            writer.write_joint_state("/robot/joint_states", i * TICK_NS, NAMES, rng.normal(size=4),
                                     rng.normal(size=4), log_time_ns=i * TICK_NS + 3_000 + i)
    for field in ("position", "velocity"):
        _assert_same_as_decoders(path, "/robot/joint_states", field)
    columns = LogReader(path).columns("/robot/joint_states")
    assert columns.names == tuple(NAMES)
    assert np.all(columns.log_times_ns > columns.stamps_ns)


def test_reference_vector_columns_with_mixed_payload_lengths(tmp_path: Path, rng) -> None:
    """Frame ids of changing length make payload lengths differ; values still line up."""
    path = tmp_path / "ref.mcap"
    with LogWriter(path) as writer:
        for i in range(200):
            msg = m.reference_vector(i * TICK_NS, NAMES, rng.normal(size=4))
            msg.header.frame_id = "w" * (i % 23)
            writer.write("/operator/reference", t.REFERENCE_VECTOR, msg, i * TICK_NS)
    lengths = {len(p) for p in LogReader(path).raw("/operator/reference")[1]}
    assert len(lengths) >= 3
    _assert_same_as_decoders(path, "/operator/reference", "values")


def test_packet_columns_with_varying_seq_and_times(tmp_path: Path, rng) -> None:
    path = tmp_path / "pkt.mcap"
    receive = np.cumsum(rng.integers(1, 30_000_000, size=250))
    with LogWriter(path) as writer:
        for seq, rx in enumerate(receive.tolist()):
            writer.write_packet("/robot/received", seq * 7, rx - 750_000_000, rx, NAMES,
                                rng.normal(size=4))
    _assert_same_as_decoders(path, "/robot/received", "values")


def test_joint_state_with_and_without_velocities(tmp_path: Path, rng) -> None:
    """Messages of several layouts on one topic: positions read, mixed velocities refused."""
    path = tmp_path / "mixed.mcap"
    with LogWriter(path) as writer:
        for i in range(60):
            velocity = rng.normal(size=4) if i % 3 else None
            writer.write_joint_state("/j", i * TICK_NS, NAMES, rng.normal(size=4), velocity)
    _assert_same_as_decoders(path, "/j", "position")
    with pytest.raises(LogFormatError, match="velocity has 4 values at message 1"):
        LogReader(path).columns("/j", "velocity")


def test_log_time_order_is_what_columns_follow(tmp_path: Path, rng) -> None:
    path = tmp_path / "shuffled.mcap"
    order = rng.permutation(50)
    with LogWriter(path) as writer:
        for i in order.tolist():
            writer.write_reference("/r", i * TICK_NS, NAMES, np.full(4, float(i)))
    columns = LogReader(path).columns("/r")
    np.testing.assert_array_equal(columns.log_times_ns, np.arange(50) * TICK_NS)
    np.testing.assert_array_equal(columns.values[:, 0], np.arange(50))
    _assert_same_as_decoders(path, "/r", "position")


@pytest.mark.parametrize("second_names", [["a", "c"], ["a", "b", "c"], ["b", "a"]],
                         ids=["same-length", "longer", "reordered"])
def test_names_changing_mid_way_raise(tmp_path: Path, second_names: list[str]) -> None:
    path = tmp_path / "names.mcap"
    with LogWriter(path) as writer:
        for i in range(10):
            names = ["a", "b"] if i < 5 else second_names
            writer.write_reference("/r", i * TICK_NS, names, np.arange(len(names), dtype=float))
    with pytest.raises(LogFormatError, match="channel names change at message 5"):
        LogReader(path).columns("/r")


def test_scalar_and_tf_columns(tmp_path: Path) -> None:
    path = tmp_path / "scalars.mcap"
    with LogWriter(path) as writer:
        for i in range(5):
            writer.write("/p", t.POINT_STAMPED, m.point_stamped(i * TICK_NS, (i, 2 * i, -i)),
                         i * TICK_NS)
            tfs = [m.transform_stamped(i * TICK_NS, "world", f, (i, 0, k), (0, 0, 0, 1))
                   for k, f in enumerate(("l_hand", "r_hand"))]
            writer.write("/tf", t.TF_MESSAGE, m.tf_message(tfs), i * TICK_NS)
    reader = LogReader(path)
    point = reader.columns("/p")
    assert point.names == ("x", "y", "z")
    np.testing.assert_array_equal(point.column("y"), 2 * np.arange(5))
    tf = reader.columns("/tf")
    np.testing.assert_array_equal(tf.column("r_hand.z"), np.ones(5))
    np.testing.assert_array_equal(tf.column("l_hand.x"), np.arange(5))
    assert numeric_fields(t.POINT_STAMPED) == ("point",)
    with pytest.raises(SchemaError):
        reader.columns("/p", "velocity")
    with pytest.raises(KeyError, match="no channel 'w'"):
        point.column("w")


def test_tf_frames_that_come_and_go_read_as_nan_where_absent(tmp_path):
    """/markers/tf carries the predicted hands only while there is a prediction: the
    columns are every frame seen, NaN in the messages without it."""
    from teleoplog.log import LogReader, LogWriter
    from teleoplog.log import messages as msgs
    from teleoplog.log import types as typ

    path = tmp_path / "tf.mcap"
    with LogWriter(path) as writer:
        for i, children in enumerate([("a",), ("a", "b"), ("b",)]):
            writer.write("/markers/tf", typ.TF_MESSAGE, msgs.tf_message(
                [msgs.transform_stamped(i * 10_000_000, "world", child, (i, 0.0, 0.0),
                                        (0.0, 0.0, 0.0, 1.0)) for child in children]),
                i * 10_000_000)
    columns = LogReader(path).columns("/markers/tf")
    assert columns.names[:2] == ("a.x", "a.y") and columns.names[7] == "b.x"
    a_x, b_x = columns.values[:, 0], columns.values[:, 7]
    np.testing.assert_array_equal(a_x[:2], [0.0, 1.0])
    assert np.isnan(a_x[2]) and np.isnan(b_x[0])
    np.testing.assert_array_equal(b_x[1:], [1.0, 2.0])
