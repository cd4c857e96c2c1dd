"""Logs are written in time order, on an absolute clock (issue #17, deliverable 3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from teleoplog.log import LogReader, LogWriter
from teleoplog.log import time_base as tb
from teleoplog.log.topics import OPERATOR_FEEDBACK, OPERATOR_REFERENCE, RECEIVED_PACKETS
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog.timebase import SYNTHETIC_EPOCH_NS, TICK_NS

OLD = Path(__file__).resolve().parents[1] / "data" / "old_format"
SAMPLE = (Path(__file__).resolve().parents[2] / "sample_logs" / "multiple-tasks" / "test"
          / "pick_low" / "1.mcap")


@pytest.fixture(scope="module")
def replay_output(tmp_path_factory) -> Path:
    """A small replay output (no IK: a second)."""
    out = tmp_path_factory.mktemp("order") / "out.mcap"
    replay_log(SAMPLE, out, None, ReplayConfig(predictor="delayed", ik=False, seed=1,
                                               jitter_buffer_s=0.1))
    return out


def _summary(path: Path):
    with path.open("rb") as stream:
        return make_reader(stream).get_summary()


def test_chunks_follow_each_other_in_time(replay_output: Path) -> None:
    summary = _summary(replay_output)
    assert summary is not None and summary.statistics is not None
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 1
    for before, after in zip(chunks, chunks[1:], strict=False):
        assert after.message_start_time >= before.message_end_time
    assert summary.statistics.message_count == sum(
        summary.statistics.channel_message_counts.values())
    assert _file_order_times(replay_output) == sorted(_file_order_times(replay_output))


def _file_order_times(path: Path) -> list[int]:
    with path.open("rb") as stream:
        return [message.log_time for _, _, message in make_reader(stream).iter_messages(
            log_time_order=False)]


def test_old_outputs_were_not_in_time_order() -> None:
    """What main wrote (topic after topic): a streaming reader met the times out of order."""
    times = _file_order_times(OLD / "replay_noik.mcap")
    assert times != sorted(times)


def test_messages_stream_in_log_time_order(tmp_path: Path) -> None:
    """Written topic by topic, small chunks: the file still streams in order."""
    out = tmp_path / "log.mcap"
    with LogWriter(out, chunk_size=4096) as writer:
        for i in range(200):
            writer.write_reference("/a", i * TICK_NS, ["x"], np.array([float(i)]))
            writer.write_reference("/b", i * TICK_NS + 1, ["x"], np.array([-float(i)]))
    times = _file_order_times(out)
    assert times == sorted(times) and len(times) == 400
    summary = _summary(out)
    assert len(summary.chunk_indexes) > 2


def test_a_message_older_than_a_written_chunk_is_refused(tmp_path: Path) -> None:
    with LogWriter(tmp_path / "log.mcap", chunk_size=256) as writer:
        for i in range(50):
            writer.write_reference("/a", (100 + i) * TICK_NS, ["x"], np.array([1.0]))
        with pytest.raises(ValueError, match="merged by time"):
            writer.write_reference("/b", 0, ["x"], np.array([1.0]))


def test_stamps_are_absolute_in_the_file_and_relative_to_teleoplog(replay_output: Path
                                                                    ) -> None:
    reader = LogReader(replay_output)
    assert reader.time_base == tb.TimeBase(SYNTHETIC_EPOCH_NS, tb.SYNTHETIC)
    summary = _summary(replay_output)
    assert summary.statistics.message_start_time >= SYNTHETIC_EPOCH_NS
    # what teleoplog sees is the input's clock, unchanged
    source = LogReader(SAMPLE).columns(OPERATOR_REFERENCE)
    copied = reader.columns(OPERATOR_REFERENCE)
    np.testing.assert_array_equal(copied.stamps_ns, source.stamps_ns)
    np.testing.assert_array_equal(copied.log_times_ns, source.stamps_ns)
    packet = reader.decode(RECEIVED_PACKETS, reader.raw(RECEIVED_PACKETS)[1][0])
    assert packet.send_time_ns < SYNTHETIC_EPOCH_NS // 2
    with replay_output.open("rb") as stream:
        for _, _, message in make_reader(stream).iter_messages():
            assert message.log_time >= SYNTHETIC_EPOCH_NS


def test_a_replay_of_a_replay_output_keeps_its_time_base(replay_output: Path,
                                                        tmp_path: Path) -> None:
    again = tmp_path / "again.mcap"
    replay_log(replay_output, again, None, ReplayConfig(predictor="delayed", ik=False, seed=1))
    assert LogReader(again).time_base == LogReader(replay_output).time_base
    np.testing.assert_array_equal(LogReader(again).columns(OPERATOR_REFERENCE).stamps_ns,
                                  LogReader(SAMPLE).columns(OPERATOR_REFERENCE).stamps_ns)


def test_an_old_format_log_reads_with_its_own_clock() -> None:
    reader = LogReader(OLD / "replay_noik.mcap")
    assert reader.time_base is None and reader.epoch_ns == 0
    feedback = reader.columns(OPERATOR_FEEDBACK)
    assert feedback.values.shape[0] > 100 and feedback.stamps_ns[0] < 10**10


def test_recorded_stamps_stay_as_they_are(tmp_path: Path) -> None:
    out = tmp_path / "rec.mcap"
    stamp = 1_766_000_000 * 10**9
    with LogWriter(out, time_base=tb.RECORDED_TIME_BASE) as writer:
        writer.write_reference("/a", stamp, ["x"], np.array([1.0]))
    reader = LogReader(out)
    assert reader.columns("/a").stamps_ns.tolist() == [stamp]
    assert tb.for_output_of(reader.time_base, stamp) == tb.RECORDED_TIME_BASE
    assert tb.for_output_of(None, stamp) == tb.RECORDED_TIME_BASE
    assert tb.for_output_of(None, 0) == tb.SYNTHETIC_TIME_BASE
