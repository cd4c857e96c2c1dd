"""Foreign logs: types no project knows, decoded by the file's own schemas.

The bag is written by rosbags' own rosbag2 writer (storage MCAP) with a custom
``my_msgs/msg/Foo``; ROS 1 and JSON messages by mcap's writer. They are read by the
reader, `info`, `cat`, the columnar path and `import rosbag`.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from mcap.writer import Writer as McapWriter
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as BagWriter
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from teleoplog.errors import LogFormatError, SchemaError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import types as t
from teleoplog.log.file_types import SchemaMismatchWarning
from teleoplog_cli.main import cli

FOO = """# a message of a package no project knows
std_msgs/Header header
float64 value       # [m]
int32[] counts
float32[3] gains
string label
my_msgs/Bar bar
"""
BAR = "uint8 level\nfloat64[2] samples\n"
COUNT = 50
T0 = 1_700_000_000_000_000_000
PERIOD = 100_000_000  # 10 Hz
JOINTS = ["a", "b", "c"]


def _store():
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register({**get_types_from_msg(FOO, "my_msgs/msg/Foo"),
                    **get_types_from_msg(BAR, "my_msgs/msg/Bar")})
    return store


def _foo(store, i: int):
    types = store.types
    stamp = types["builtin_interfaces/msg/Time"](sec=1_700_000_000 + i // 10,
                                                  nanosec=(i % 10) * PERIOD)
    return types["my_msgs/msg/Foo"](
        header=types["std_msgs/msg/Header"](stamp=stamp, frame_id="base"),
        value=0.5 * i, counts=np.arange(i % 4, dtype=np.int32),
        gains=np.array([i, -i, 2 * i], dtype=np.float32), label=f"m{i}",
        bar=types["my_msgs/msg/Bar"](level=i % 256, samples=np.array([i, i + 0.25])))


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    """A rosbag2 folder (storage MCAP) by rosbags: /foo (my_msgs/msg/Foo), /joints."""
    folder = tmp_path_factory.mktemp("foreign") / "bag"
    store = _store()
    with BagWriter(folder, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        foo = writer.add_connection("/foo", "my_msgs/msg/Foo", typestore=store)
        joints = writer.add_connection("/joints", t.JOINT_STATE, typestore=store)
        types = store.types
        for i in range(COUNT):
            writer.write(foo, T0 + i * PERIOD, store.serialize_cdr(_foo(store, i),
                                                                   "my_msgs/msg/Foo"))
            state = types[t.JOINT_STATE](
                header=types["std_msgs/msg/Header"](
                    stamp=types["builtin_interfaces/msg/Time"](sec=i, nanosec=0), frame_id=""),
                name=JOINTS, position=np.array([i, 2.0 * i, -i]), velocity=np.zeros(3),
                effort=np.array([], dtype=np.float64))
            writer.write(joints, T0 + i * PERIOD + 5, store.serialize_cdr(state, t.JOINT_STATE))
    return folder


@pytest.fixture(scope="module")
def foreign(bag: Path) -> Path:
    return next(bag.glob("*.mcap"))


def test_a_custom_type_is_decoded_by_the_files_own_schema(foreign: Path) -> None:
    reader = LogReader(foreign)
    topics = reader.topics()
    assert topics["/foo"].type == "my_msgs/msg/Foo" and topics["/foo"].count == COUNT
    assert not reader.uses_project_type("/foo") and reader.uses_project_type("/joints")
    rows = list(reader.messages(["/foo"]))
    assert [time for _, time, _ in rows] == [T0 + i * PERIOD for i in range(COUNT)]
    msg = rows[7][2]
    assert (msg.value, msg.label, msg.bar.level) == (3.5, "m7", 7)
    np.testing.assert_array_equal(msg.counts, [0, 1, 2])
    np.testing.assert_array_equal(msg.gains, [7, -7, 14])
    assert reader.time_range_ns("/foo") == (T0, T0 + (COUNT - 1) * PERIOD)


def test_info_describes_a_foreign_log(foreign: Path) -> None:
    result = CliRunner().invoke(cli, ["info", str(foreign), "--json"])
    assert result.exit_code == 0, result.output
    topics = json.loads(result.stdout)[0]["topics"]
    assert topics["/foo"] == {"type": "my_msgs/msg/Foo", "count": COUNT, "rate_hz": 10.0}
    assert topics["/joints"]["type"] == t.JOINT_STATE
    text = CliRunner().invoke(cli, ["info", str(foreign)])
    assert text.exit_code == 0 and "my_msgs/msg/Foo" in text.stdout


def _strict(text: str) -> dict:
    def refuse(constant: str):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def test_cat_prints_a_foreign_log_as_json_lines(foreign: Path) -> None:
    result = CliRunner().invoke(cli, ["cat", str(foreign), "--json", "--topics", "/foo"])
    assert result.exit_code == 0, result.output
    lines = [_strict(line) for line in result.stdout.splitlines()]
    assert len(lines) == COUNT
    first = lines[3]
    assert set(first) == {"topic", "log_time", "type", "fields"}
    assert (first["topic"], first["log_time"], first["type"]) == ("/foo", T0 + 3 * PERIOD,
                                                                  "my_msgs/msg/Foo")
    assert first["fields"] == {
        "header": {"stamp": {"sec": 1_700_000_000, "nanosec": 3 * PERIOD}, "frame_id": "base"},
        "value": 1.5, "counts": [0, 1, 2], "gains": [3.0, -3.0, 6.0], "label": "m3",
        "bar": {"level": 3, "samples": [3.0, 3.25]}}
    both = CliRunner().invoke(cli, ["cat", str(foreign), "--json", "--start", "1",
                                    "--end", "1.5"])
    rows = [_strict(line) for line in both.stdout.splitlines()]
    assert [r["topic"] for r in rows] == ["/foo", "/joints"] * 5 + ["/foo"]
    assert rows[0]["log_time"] == T0 + 10 * PERIOD and rows[-1]["log_time"] == T0 + 15 * PERIOD


def test_cat_prints_readable_text(foreign: Path) -> None:
    result = CliRunner().invoke(cli, ["cat", str(foreign), "--topics", "/foo,/joints",
                                      "--limit", "3"])
    assert result.exit_code == 0, result.output
    headings = [line for line in result.stdout.splitlines() if not line.startswith(" ")]
    assert len(headings) == 3 and headings[0].startswith("0.000000 s  /foo  my_msgs/msg/Foo")
    assert "  label: 'm0'" in result.stdout and "    level: 0" in result.stdout
    assert "  name: ['a', 'b', 'c']" in result.stdout


@pytest.mark.parametrize(("args", "word"), [
    (["--topics", "/nowhere"], "no topic '/nowhere'"),
    (["--start", "nan"], "outside the range"),
    (["--start", "2", "--end", "1"], "before --start"),
    (["--limit", "-1"], "-1"),
])
def test_cat_refuses_bad_input_in_one_line(foreign: Path, args: list[str], word: str) -> None:
    result = CliRunner().invoke(cli, ["cat", str(foreign), *args])
    assert result.exit_code == 2, result.output
    assert word in result.output


def test_cat_of_a_file_that_is_not_mcap_exits_2(tmp_path: Path) -> None:
    path = tmp_path / "text.mcap"
    path.write_text("hello")
    result = CliRunner().invoke(cli, ["cat", str(path)])
    assert result.exit_code == 2 and "not an MCAP file" in result.output


def test_columns_of_a_custom_type(foreign: Path) -> None:
    reader = LogReader(foreign)
    scalars = reader.columns("/foo")
    assert scalars.names == ("value", "bar.level")
    np.testing.assert_array_equal(scalars.values[:, 0], 0.5 * np.arange(COUNT))
    np.testing.assert_array_equal(scalars.values[:, 1], np.arange(COUNT))
    np.testing.assert_array_equal(scalars.log_times_ns, T0 + np.arange(COUNT) * PERIOD)
    np.testing.assert_array_equal(scalars.stamps_ns, T0 + np.arange(COUNT) * PERIOD)
    gains = reader.columns("/foo", "gains")
    assert gains.names == ("gains[0]", "gains[1]", "gains[2]")
    np.testing.assert_array_equal(gains.values[:, 1], -np.arange(COUNT))
    samples = reader.columns("/foo", "bar.samples")
    np.testing.assert_array_equal(samples.values[:, 1], np.arange(COUNT) + 0.25)
    with pytest.raises(LogFormatError, match="numbers at message 1"):
        reader.columns("/foo", "counts")  # its length changes
    with pytest.raises(SchemaError, match="no field 'nope'.*fields: header, value"):
        reader.columns("/foo", "nope")
    joints = reader.columns("/joints")  # a standard type in a foreign log: the fast path
    assert joints.names == tuple(JOINTS)
    np.testing.assert_array_equal(joints.values[:, 1], 2.0 * np.arange(COUNT))


@pytest.mark.parametrize("as_file", [False, True], ids=["bag folder", "bare mcap"])
def test_import_rosbag_takes_the_joint_states_of_a_foreign_bag(tmp_path: Path, bag: Path,
                                                               foreign: Path,
                                                               as_file: bool) -> None:
    result = CliRunner().invoke(cli, ["import", "rosbag", str(foreign if as_file else bag),
                                      "--out", str(tmp_path / "out"), "--task", "foreign"])
    assert result.exit_code == 0, result.output
    (log,) = (tmp_path / "out").rglob("*.mcap")
    columns = LogReader(log).columns("/robot/joint_states")
    np.testing.assert_array_equal(columns.values[:, 0], np.arange(COUNT))


# -- a teleoplog type of another version, ROS 1 and JSON messages ---------------------------
def _mcap(path: Path, channels: list[tuple[str, str, str, bytes, str, list[bytes]]]) -> Path:
    """An MCAP by mcap's writer: (topic, schema name, schema encoding, schema text,
    message encoding, payloads) per channel, 10 Hz."""
    with open(path, "wb") as stream:
        writer = McapWriter(stream)
        writer.start(profile="", library="test")
        for topic, name, encoding, text, message_encoding, payloads in channels:
            schema = writer.register_schema(name=name, encoding=encoding, data=text)
            channel = writer.register_channel(topic=topic, message_encoding=message_encoding,
                                              schema_id=schema)
            for i, payload in enumerate(payloads):
                writer.add_message(channel_id=channel, log_time=T0 + i * PERIOD, data=payload,
                                   publish_time=T0 + i * PERIOD, sequence=i)
        writer.finish()
    return path


def test_a_teleoplog_type_of_another_definition_is_read_by_the_files_with_a_warning(
        tmp_path: Path) -> None:
    own_fields, _, dependencies = t.message_definition(t.REFERENCE_VECTOR).decode().partition(
        "\n=====")  # the fields (after the .msg comments), then the types they use
    text = ("std_msgs/Header header\nstring[] names\nfloat64[] values\nfloat64 gain\n"
            "=====" + dependencies)
    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(text, t.REFERENCE_VECTOR))
    kind = store.types
    payloads = [store.serialize_cdr(kind[t.REFERENCE_VECTOR](
        header=kind["std_msgs/msg/Header"](stamp=kind["builtin_interfaces/msg/Time"](
            sec=i, nanosec=0), frame_id="world"),
        names=["x", "y"], values=np.array([i, -i], dtype=float), gain=2.0), t.REFERENCE_VECTOR)
        for i in range(5)]
    path = _mcap(tmp_path / "other.mcap", [("/operator/reference", t.REFERENCE_VECTOR,
                                            "ros2msg", text.encode(), "cdr", payloads)])
    reader = LogReader(path)
    with pytest.warns(SchemaMismatchWarning, match=r"ReferenceVector differs .*gain"):
        columns = reader.columns("/operator/reference")
    assert not reader.uses_project_type("/operator/reference")
    assert columns.names == ("x", "y")
    np.testing.assert_array_equal(columns.values[:, 1], -np.arange(5))
    np.testing.assert_array_equal(columns.stamps_ns, np.arange(5) * 1_000_000_000)
    (_, _, msg), *_ = reader.messages()
    assert msg.gain == 2.0


def test_ros1_and_json_messages_are_read(tmp_path: Path) -> None:
    ros1 = get_typestore(Stores.ROS1_NOETIC)
    string = ros1.types["std_msgs/msg/String"]
    path = _mcap(tmp_path / "mixed.mcap", [
        ("/chatter", "std_msgs/String", "ros1msg", b"string data\n", "ros1",
         [ros1.serialize_ros1(string(data=f"hello {i}"), "std_msgs/msg/String")
          for i in range(3)]),
        ("/status", "Status", "jsonschema", b'{"type": "object"}', "json",
         [json.dumps({"ok": i % 2 == 0, "level": i}).encode() for i in range(3)]),
    ])
    reader = LogReader(path)
    assert reader.topic_type("/chatter") == "std_msgs/msg/String"
    assert [m.data for _, _, m in reader.messages(["/chatter"])] == [
        "hello 0", "hello 1", "hello 2"]
    result = CliRunner().invoke(cli, ["cat", str(path), "--json"])
    assert result.exit_code == 0, result.output
    rows = [_strict(line) for line in result.stdout.splitlines()]
    assert rows[0] == {"topic": "/chatter", "log_time": T0, "type": "std_msgs/msg/String",
                       "fields": {"data": "hello 0"}}
    assert rows[1]["fields"] == {"ok": True, "level": 0}
    levels = reader.columns("/status")
    np.testing.assert_array_equal(levels.values, [[1, 0], [0, 1], [1, 2]])


def test_an_encoding_no_decoder_knows_is_one_clear_error(tmp_path: Path) -> None:
    path = _mcap(tmp_path / "proto.mcap", [("/p", "pkg.Msg", "protobuf", b"\x0a\x00",
                                            "protobuf", [b"\x08\x01"])])
    assert LogReader(path).topics()["/p"].count == 1
    result = CliRunner().invoke(cli, ["cat", str(path)])
    assert result.exit_code == 2
    assert "'protobuf' messages" in result.output


# -- the columnar fast path against the generic decoder -------------------------------------
def test_the_fast_path_gives_what_the_files_own_schema_decodes(tmp_path: Path) -> None:
    """JointState, ReferenceVector and Packet columns (numpy views on the bytes) against
    a typestore built only from the schema text stored in the file."""
    path = tmp_path / "own.mcap"
    rng = np.random.default_rng(3)
    names = [f"j{i}" for i in range(7)]
    with LogWriter(path, chunk_size=4096) as writer:
        for i in range(300):
            stamp = 1_000_000_000 * i + 7
            writer.write_joint_state("/js", stamp, names, rng.normal(size=7), rng.normal(size=7))
            writer.write_reference("/ref", stamp, names[:3], rng.normal(size=3))
            writer.write_packet("/pk", i, stamp, stamp + 5, names[:2], rng.normal(size=2))
    reader = LogReader(path)
    schemas = reader._index.schemas  # what the file holds, nothing of the project's
    for topic, field in (("/js", "position"), ("/js", "velocity"), ("/ref", "position"),
                         ("/pk", "values")):
        assert reader.uses_project_type(topic)
        fast = reader.columns(topic, field)
        schema = next(s for s in schemas.values() if s.name == reader.topic_type(topic))
        store = get_typestore(Stores.EMPTY)
        store.register(get_types_from_msg(schema.data.decode(), schema.name))
        times, payloads = reader.raw(topic)
        msgs = [store.deserialize_cdr(p, schema.name) for p in payloads]
        np.testing.assert_array_equal(fast.values, [getattr(x, field) for x in msgs])
        np.testing.assert_array_equal(fast.stamps_ns, [x.header.stamp.sec * 1_000_000_000
                                                       + x.header.stamp.nanosec
                                                       - reader.epoch_ns for x in msgs])
        np.testing.assert_array_equal(fast.log_times_ns, times)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            generic = [m for _, _, m in reader.messages([topic])]
        np.testing.assert_array_equal(fast.values, [getattr(x, field) for x in generic])


def test_cat_shows_the_files_own_clock_where_teleoplog_reads_relative_times(
        tmp_path: Path) -> None:
    """A teleoplog log stores absolute stamps (its time base's epoch added): `cat`, like
    other MCAP tools, prints them as stored; the reader's API gives them relative."""
    from teleoplog.timebase import SYNTHETIC_EPOCH_NS

    path = tmp_path / "synthetic.mcap"
    with LogWriter(path) as writer:
        for i in range(3):
            writer.write_reference("/ref", i * 10_000_000, ["a"], np.array([float(i)]))
    result = CliRunner().invoke(cli, ["cat", str(path), "--json"])
    assert result.exit_code == 0, result.output
    rows = [json.loads(line) for line in result.output.splitlines()]
    assert [r["log_time"] for r in rows] == [SYNTHETIC_EPOCH_NS + i * 10_000_000
                                             for i in range(3)]
    stamp = rows[1]["fields"]["header"]["stamp"]
    assert stamp["sec"] * 1_000_000_000 + stamp["nanosec"] == SYNTHETIC_EPOCH_NS + 10_000_000
    assert [time for _, time, _ in LogReader(path).messages()] == [0, 10_000_000, 20_000_000]
    late = CliRunner().invoke(cli, ["cat", str(path), "--json", "--start", "0.015"])
    assert [json.loads(line)["log_time"] for line in late.output.splitlines()] == [
        SYNTHETIC_EPOCH_NS + 20_000_000]
