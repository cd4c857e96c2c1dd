"""The reader: filters, metadata, attachments, bad files, and unfinished files."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from teleoplog.errors import LogFormatError, TopicNotFoundError
from teleoplog.log import DamagedLogWarning, LogReader, LogWriter, TruncatedLogWarning
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.writer import partial_paths
from teleoplog.timebase import SYNTHETIC_EPOCH_NS, TICK_NS

NAMES = ["com_x", "com_y"]


def _two_topics(path: Path, count: int = 20, **options) -> Path:
    with LogWriter(path, **options) as writer:
        for i in range(count):
            writer.write_reference("/a", i * TICK_NS, NAMES, np.array([i, -i], dtype=float))
            if i % 2 == 0:
                writer.write_joint_state("/b", i * TICK_NS, ["j"], np.array([float(i)]))
    return path


def test_topics_counts_and_time_range(tmp_path: Path) -> None:
    reader = LogReader(_two_topics(tmp_path / "log.mcap"))
    topics = reader.topics()
    assert list(topics) == ["/a", "/b"]
    assert (topics["/a"].count, topics["/b"].count) == (20, 10)
    assert topics["/b"].type == "sensor_msgs/msg/JointState"
    assert reader.time_range_ns() == (0, 19 * TICK_NS)
    assert reader.has_topic("/a") and not reader.has_topic("/c")
    assert not reader.recovered


def test_messages_filtered_by_topic_and_inclusive_time_range(tmp_path: Path) -> None:
    reader = LogReader(_two_topics(tmp_path / "log.mcap"))
    start, end = 4 * TICK_NS, 9 * TICK_NS
    rows = list(reader.messages(["/b", "/a"], start_ns=start, end_ns=end))
    times = [time for _, time, _ in rows]
    assert times == sorted(times)
    assert min(times) == start and max(times) == end
    a_values = [msg.position[0] for topic, _, msg in rows if topic == "/a"]
    assert a_values == [4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    b_values = [msg.position[0] for topic, _, msg in rows if topic == "/b"]
    assert b_values == [4.0, 6.0, 8.0]
    # at equal times, topics come in the order they were asked for
    assert [topic for topic, time, _ in rows if time == start] == ["/b", "/a"]
    only_b = list(reader.messages(["/b"]))
    assert len(only_b) == 10 and {topic for topic, _, _ in only_b} == {"/b"}
    assert list(reader.messages(["/a"], start_ns=end + 1, end_ns=end + 2)) == []


def test_unknown_topic_names_the_known_ones(tmp_path: Path) -> None:
    reader = LogReader(_two_topics(tmp_path / "log.mcap"))
    with pytest.raises(TopicNotFoundError, match=r"no topic '/c' \(topics: /a, /b\)"):
        reader.columns("/c")


def test_metadata_and_attachments_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "meta.mcap"
    with LogWriter(path, metadata={"provenance": {"seed": 3, "tool": "teleoplog",
                                                  "config": {"b": [1, 2], "a": None}}}) as w:
        w.write_reference("/a", 0, NAMES, np.zeros(2))
        w.add_metadata("extra", {"text": "plain", "number": 2.5})
        w.add_attachment("model.json", "application/json", b'{"k": 1}', time_ns=5)
        w.add_attachment("blob.bin", "application/octet-stream", bytes(range(256)))
    reader = LogReader(path)
    meta = reader.metadata()
    assert set(meta) == {"provenance", "extra", "time_base"}
    assert meta["provenance"]["tool"] == "teleoplog"
    assert json.loads(meta["provenance"]["config"]) == {"a": None, "b": [1, 2]}
    assert reader.metadata_value("provenance", "seed") == 3
    assert reader.metadata_value("extra", "text") == "plain"
    assert reader.metadata_value("extra", "number") == 2.5
    assert reader.metadata_value("extra", "missing", "default") == "default"
    attachments = reader.attachments()
    assert [a.name for a in attachments] == ["model.json", "blob.bin"]
    assert attachments[0].data == b'{"k": 1}' and attachments[0].log_time == 5
    assert attachments[1].data == bytes(range(256))
    assert attachments[1].media_type == "application/octet-stream"


@pytest.mark.parametrize("content", [b"", b"hello, not a log", b"\x89MCA"],
                         ids=["empty", "text", "cut-magic"])
def test_not_mcap_files_are_refused(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "bad.mcap"
    path.write_bytes(content)
    with pytest.raises(LogFormatError, match="not an MCAP file"):
        LogReader(path)


def test_missing_file_and_folder_are_refused(tmp_path: Path) -> None:
    with pytest.raises(LogFormatError, match="no such file"):
        LogReader(tmp_path / "missing.mcap")
    with pytest.raises(LogFormatError, match="is a folder"):
        LogReader(tmp_path)


def test_partial_file_removed_on_an_exception(tmp_path: Path) -> None:
    path = tmp_path / "crash.mcap"
    with pytest.raises(RuntimeError, match="boom"), LogWriter(path) as writer:
        writer.write_reference("/a", 0, NAMES, np.zeros(2))
        assert partial_paths(path) == [writer.partial] and not path.exists()
        raise RuntimeError("boom")
    assert not path.exists()
    assert not partial_paths(path)
    assert list(tmp_path.iterdir()) == []


def test_partial_file_kept_and_readable_when_asked(tmp_path: Path) -> None:
    path = tmp_path / "live.mcap"
    with pytest.raises(KeyboardInterrupt), LogWriter(path, keep_partial=True) as writer:
        for i in range(10):
            writer.write_reference("/a", i * TICK_NS, NAMES, np.full(2, float(i)))
        raise KeyboardInterrupt
    assert not path.exists()
    (partial,) = partial_paths(path)
    with pytest.warns(TruncatedLogWarning, match="recovered 10 messages"):
        reader = LogReader(partial)
    np.testing.assert_array_equal(reader.columns("/a").values[:, 0], np.arange(10))


def test_complete_file_reads_without_warning(tmp_path: Path) -> None:
    path = _two_topics(tmp_path / "log.mcap", chunk_size=512)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert LogReader(path).topics()["/a"].count == 20


# -- unfinished files ------------------------------------------------------------------
COUNT = 400


@pytest.fixture(scope="module")
def chunked_log(tmp_path_factory) -> tuple[Path, list]:
    """A log of many small chunks, and mcap's own index of them."""
    path = tmp_path_factory.mktemp("chunks") / "chunked.mcap"
    with LogWriter(path, chunk_size=2048) as writer:
        for i in range(COUNT):
            writer.write_reference("/a", i * TICK_NS, NAMES, np.array([i, i * 0.5]))
    with open(path, "rb") as stream:
        indexes = sorted(make_reader(stream).get_summary().chunk_indexes,
                         key=lambda c: c.chunk_start_offset)
    assert len(indexes) > 10
    return path, indexes


def _whole_chunk_messages(indexes: list, size: int) -> int:
    """Messages in the chunks that end at or before ``size`` bytes (one per 10 ms tick)."""
    ends = [c.message_end_time - SYNTHETIC_EPOCH_NS  # the file's clock is on the epoch
            for c in indexes if c.chunk_start_offset + c.chunk_length <= size]
    return max(ends) // TICK_NS + 1 if ends else 0


def _cut_points(indexes: list, data_size: int) -> list[int]:
    first, middle, last = indexes[0], indexes[len(indexes) // 2], indexes[-1]
    return [
        first.chunk_start_offset + 5,  # inside the first chunk: nothing whole yet
        middle.chunk_start_offset + middle.chunk_length,  # exactly at a chunk's end
        middle.chunk_start_offset + middle.chunk_length // 2,  # inside a chunk
        middle.chunk_start_offset + middle.chunk_length + 3,  # inside the next record header
        last.chunk_start_offset + last.chunk_length + 40,  # in the message indexes/summary
        data_size - 4,  # only the closing magic is missing
    ]


def test_unfinished_file_recovers_every_whole_chunk(tmp_path: Path, chunked_log) -> None:
    path, indexes = chunked_log
    data = path.read_bytes()
    for cut in _cut_points(indexes, len(data)):
        cut_path = tmp_path / f"cut_{cut}.mcap"
        cut_path.write_bytes(data[:cut])
        expected = _whole_chunk_messages(indexes, cut)
        with pytest.warns(TruncatedLogWarning, match=f"recovered {expected} messages"):
            reader = LogReader(cut_path)
        assert reader.recovered
        if expected == 0:
            assert not reader.has_topic("/a")
            continue
        columns = reader.columns("/a")
        np.testing.assert_array_equal(columns.values[:, 0], np.arange(expected))
        np.testing.assert_array_equal(columns.stamps_ns, np.arange(expected) * TICK_NS)
    assert _whole_chunk_messages(indexes, len(data)) == COUNT


def test_file_cut_inside_its_header_is_refused(tmp_path: Path, chunked_log) -> None:
    path, _ = chunked_log
    cut_path = tmp_path / "header.mcap"
    cut_path.write_bytes(path.read_bytes()[:20])
    with pytest.raises(LogFormatError, match="before the end of its MCAP header"):
        LogReader(cut_path)


# -- streaming: only the chunks asked for are read -------------------------------------------
def _topic_after_topic(path: Path, count: int = 200) -> Path:
    """/a in full, then /b in full, in small chunks, as logs written before the time order
    were (LogWriter now refuses it): most chunks hold one topic, and the chunks of /a and /b
    overlap in time."""
    with open(path, "wb") as stream:
        writer = Writer(stream, chunk_size=1024, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema(t.JOINT_STATE, "ros2msg",
                                        t.message_definition(t.JOINT_STATE))
        for topic, names, values in (("/a", NAMES, lambda i: [i, -i]),
                                     ("/b", ["j"], lambda i: [i])):
            channel = writer.register_channel(topic, "cdr", schema)
            for i in range(count):
                message = m.joint_state(i * TICK_NS, names, np.array(values(i), dtype=float))
                writer.add_message(channel, log_time=i * TICK_NS, publish_time=i * TICK_NS,
                                   data=t.serialize(message, t.JOINT_STATE))
        writer.finish()
    return path


def _damage_chunk(path: Path, pick) -> Path:
    """Flip one byte inside the compressed records of the first chunk ``pick`` accepts."""
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    channels = {c.topic: c.id for c in summary.channels.values()}
    chunk = next(c for c in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
                 if pick(c, channels))
    data = bytearray(path.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length - 10] ^= 0x5A
    damaged = path.with_name("damaged_" + path.name)
    damaged.write_bytes(bytes(data))
    return damaged


def test_a_topic_read_reads_only_the_chunks_that_hold_it(tmp_path: Path) -> None:
    path = _damage_chunk(_topic_after_topic(tmp_path / "log.mcap"),
                         lambda c, ch: set(c.message_index_offsets) == {ch["/b"]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        reader = LogReader(path, check=False)  # opened from the summary: no chunk read
        assert reader.topics()["/b"].count == 200
        np.testing.assert_array_equal(reader.columns("/a").values[:, 0], np.arange(200))
        assert reader.time_range_ns("/b") == (0, 199 * TICK_NS)  # from the message indexes
    with pytest.warns(DamagedLogWarning, match="1 damaged chunk"):
        values = reader.columns("/b").values[:, 0]
    assert 0 < len(values) < 200 and reader.damaged
    assert reader.topics()["/b"].count == len(values)
    with pytest.warns(DamagedLogWarning, match="1 damaged chunk"):
        LogReader(path)  # a small file is checked whole when opened, as before


def test_a_time_range_reads_only_its_chunks(tmp_path: Path) -> None:
    whole = _topic_after_topic(tmp_path / "log.mcap")
    with open(whole, "rb") as stream:
        chunk = next(c for c in sorted(make_reader(stream).get_summary().chunk_indexes,
                                       key=lambda c: c.chunk_start_offset)
                     if c.message_start_time >= 150 * TICK_NS)  # one of /a's (written first)
    lost = (chunk.message_end_time - chunk.message_start_time) // TICK_NS + 1
    path = _damage_chunk(whole, lambda c, ch: c.message_start_time >= 150 * TICK_NS)
    reader = LogReader(path, check=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rows = list(reader.messages(["/b", "/a"], start_ns=10 * TICK_NS, end_ns=20 * TICK_NS))
        assert [time for _, time, _ in rows] == sorted(time for _, time, _ in rows)
        assert [topic for topic, _, _ in rows[:2]] == ["/b", "/a"]  # as asked at equal times
        assert len(rows) == 22
        assert [b for b in reader.batches("/a", end_ns=5 * TICK_NS)][0][0].tolist() == [
            i * TICK_NS for i in range(6)]
    with pytest.warns(DamagedLogWarning, match=f"recovered {400 - lost} messages"):
        assert not reader.check()
    assert reader.damaged_chunks == 1


def test_messages_of_overlapping_chunks_come_in_log_time_order(tmp_path: Path) -> None:
    reader = LogReader(_topic_after_topic(tmp_path / "log.mcap", count=120))
    rows = list(reader.messages(["/a", "/b"]))
    assert [time for _, time, _ in rows] == sorted(time for _, time, _ in rows)
    assert [topic for topic, _, _ in rows[:4]] == ["/a", "/b", "/a", "/b"]
    assert len(rows) == 240


def test_info_check_reads_every_chunk(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from teleoplog_cli.main import cli

    good = _topic_after_topic(tmp_path / "log.mcap", count=50)
    result = CliRunner().invoke(cli, ["info", "--check", str(good)])
    assert result.exit_code == 0 and "every chunk checked" in result.stdout
    damaged = _damage_chunk(good, lambda c, ch: True)
    with pytest.warns(DamagedLogWarning):
        result = CliRunner().invoke(cli, ["info", "--check", "--json", str(damaged)])
    summary = json.loads(result.stdout)[0]
    assert summary["damaged"] and summary["checked"] is False
