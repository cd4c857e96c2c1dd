"""Reading what another program made (issue 16, point 4): FIFOs, devices, folders and
decompression bombs are refused at once, in one line, with bounded memory.

The bomb is a valid MCAP of about 100 KB whose one zstd chunk expands to 1 GiB (every
length, CRC and index right); each CLI run is a real subprocess whose own peak memory
is read by ``os.wait4``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings
import zlib
from pathlib import Path

import pytest
import zstandard
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Schema,
    Statistics,
)

from teleoplog.errors import LogFormatError
from teleoplog.log import DamagedLogWarning, LogReader
from teleoplog.log import types as t
from teleoplog.log.mcap_file import MAX_CHUNK_BYTES, MCAP_MAGIC
from teleoplog.log.topics import OPERATOR_REFERENCE
from tests.hardening.inputs import assert_one_error_line, cli_env, run_cli

GIB = 1 << 30
MIB = 1 << 20
PEAK_LIMIT_MB = 600
"""A CLI run imports numpy, rosbags, pinocchio...: a few hundred MB; a bomb read would add
1 GiB or more (2.5 GB for `info`, 3.5 GB for `replay` before this limit)."""


def _bomb_chunk(expanded: int = GIB) -> tuple[bytes, int, int]:
    """A zstd chunk of messages of zeros expanding to ``expanded`` bytes: its compressed
    records, CRC-32 and message count (the frame declares its content size)."""
    record_size = MIB
    prefix_size = 9 + 2 + 4 + 8 + 8
    zeros = bytes(record_size - prefix_size)
    compressor = zstandard.ZstdCompressor(level=1).compressobj(size=expanded)
    parts, crc = [], 0
    count = expanded // record_size
    for i in range(count):
        prefix = (bytes([Opcode.MESSAGE]) + (record_size - 9).to_bytes(8, "little")
                  + (1).to_bytes(2, "little") + i.to_bytes(4, "little")
                  + (i * 10_000_000).to_bytes(8, "little") * 2)
        crc = zlib.crc32(zeros, zlib.crc32(prefix, crc))
        parts += [compressor.compress(prefix), compressor.compress(zeros)]
    parts.append(compressor.flush())
    return b"".join(parts), crc, count


def write_bomb(path: Path, chunks: int = 1, summary: bool = True) -> Path:
    """An MCAP of ``chunks`` identical 1 GiB chunks on /operator/reference, with or
    without its summary (then a scan meets the chunks)."""
    compressed, crc, count = _bomb_chunk()
    builder = RecordBuilder()
    Header(profile="ros2", library="bomb").write(builder)
    schema = Schema(id=1, name=t.REFERENCE_VECTOR, encoding="ros2msg",
                    data=t.message_definition(t.REFERENCE_VECTOR))
    channel = Channel(id=1, topic=OPERATOR_REFERENCE, message_encoding="cdr", schema_id=1,
                      metadata={})
    schema.write(builder)
    channel.write(builder)
    indexes = []
    for _ in range(chunks):
        start = len(MCAP_MAGIC) + builder.count
        Chunk(compression="zstd", data=compressed, message_start_time=0,
              message_end_time=(count - 1) * 10_000_000, uncompressed_crc=crc,
              uncompressed_size=GIB).write(builder)
        indexes.append(ChunkIndex(
            message_start_time=0, message_end_time=(count - 1) * 10_000_000,
            chunk_start_offset=start, chunk_length=len(MCAP_MAGIC) + builder.count - start,
            message_index_offsets={}, message_index_length=0, compression="zstd",
            compressed_size=len(compressed), uncompressed_size=GIB))
    DataEnd(data_section_crc=0).write(builder)
    summary_start = len(MCAP_MAGIC) + builder.count
    if summary:
        schema.write(builder)
        channel.write(builder)
        Statistics(message_count=count * chunks, schema_count=1, channel_count=1,
                   attachment_count=0, metadata_count=0, chunk_count=chunks,
                   message_start_time=0, message_end_time=(count - 1) * 10_000_000,
                   channel_message_counts={1: count * chunks}).write(builder)
        for index in indexes:
            index.write(builder)
    Footer(summary_start=summary_start if summary else 0, summary_offset_start=0,
           summary_crc=0).write(builder)
    path.write_bytes(MCAP_MAGIC + builder.end() + MCAP_MAGIC)
    return path


@pytest.fixture(scope="module")
def bombs(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("bombs")
    return {"one": write_bomb(folder / "bomb.mcap"),
            "eight": write_bomb(folder / "bomb8.mcap", chunks=8),
            "no_summary": write_bomb(folder / "bomb_scan.mcap", summary=False)}


_MEASURE = """
import os, subprocess, sys
child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL)
_, status, usage = os.wait4(child.pid, 0)
print(os.waitstatus_to_exitcode(status), usage.ru_maxrss)
"""
"""A small launcher that runs the command and prints its exit code and peak RSS (KiB):
measured from a process this small, not from the test process, whose fork copies its
pages into the child before the exec (a full test run's 700 MB would count as the
command's)."""


def run_measured(*args: object, timeout: float = 300) -> tuple[int, str, float]:
    """The CLI in a subprocess: exit code, stderr, and the child's own peak RSS in MB."""
    process = subprocess.Popen([sys.executable, "-c", _MEASURE, sys.executable, "-m",
                                "teleoplog_cli", *map(str, args)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, env=cli_env(), start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise AssertionError(f"teleoplog {args} did not end within {timeout} s") from None
    code, peak_kib = stdout.decode().split()
    return int(code), stderr.decode(), int(peak_kib) / 1024


def test_the_bomb_is_small_and_valid(bombs) -> None:
    assert os.path.getsize(bombs["one"]) < 200_000
    from mcap.reader import make_reader

    with open(bombs["one"], "rb") as stream:
        summary = make_reader(stream).get_summary()
    assert [c.uncompressed_size for c in summary.chunk_indexes] == [GIB]


@pytest.mark.parametrize("kind", ["one", "eight", "no_summary"])
def test_a_chunk_over_the_limit_is_refused_with_its_offset(bombs, kind) -> None:
    with pytest.raises(LogFormatError, match=r"chunk at offset \d+ declares 1073741824 bytes "
                                             r"uncompressed, over the 512 MiB limit"):
        LogReader(bombs[kind])


@pytest.mark.parametrize("kind", ["one", "eight", "no_summary"])
def test_info_on_a_bomb_is_one_line_and_small(bombs, kind) -> None:
    code, stderr, peak_mb = run_measured("info", bombs[kind])
    assert code == 2, stderr
    assert "over the 512 MiB limit" in assert_one_error_line(stderr)
    assert "MemoryError" not in stderr
    assert peak_mb < PEAK_LIMIT_MB, f"info peaked at {peak_mb:.0f} MB"


def test_replay_of_a_bomb_is_one_line_and_small(bombs, models, tmp_path) -> None:
    out = tmp_path / "out.mcap"
    code, stderr, peak_mb = run_measured("replay", bombs["one"], "--model", models["good"],
                                         "--no-ik", "--out", out)
    assert code == 2, stderr
    assert "over the 512 MiB limit" in assert_one_error_line(stderr)
    assert peak_mb < PEAK_LIMIT_MB, f"replay peaked at {peak_mb:.0f} MB"
    assert not out.exists()


def test_a_damaged_size_field_is_a_damaged_chunk_not_a_refusal(bad_logs, tmp_path) -> None:
    """A size over the limit that the zstd frame contradicts is a flipped byte: the chunk
    is skipped with the usual warning, the rest is read."""
    from tests.hardening.inputs import chunk_offsets

    data = bytearray(bad_logs["good"].read_bytes())
    middle = chunk_offsets(bytes(data))[len(chunk_offsets(bytes(data))) // 2]
    data[middle + 9 + 16 + 7] ^= 0x01  # the high byte of the declared uncompressed size
    path = tmp_path / "flipped.mcap"
    path.write_bytes(bytes(data))
    with pytest.warns(DamagedLogWarning, match="1 damaged chunk"):
        reader = LogReader(path)
    assert reader.topics()[OPERATOR_REFERENCE].count > 0
    assert MAX_CHUNK_BYTES == 512 * MIB


# -- not regular files: refused at once ------------------------------------------------------
def test_a_fifo_is_refused_without_blocking(tmp_path) -> None:
    fifo = tmp_path / "in.mcap"
    os.mkfifo(fifo)
    started = time.monotonic()
    with pytest.raises(LogFormatError, match="is a FIFO, not an MCAP file"):
        LogReader(fifo)
    assert time.monotonic() - started < 5


@pytest.mark.parametrize("path", ["/dev/zero", "/dev/null"])
def test_a_device_is_refused(path) -> None:
    if not os.path.exists(path):
        pytest.skip(f"no {path} here")
    with pytest.raises(LogFormatError, match="is a device"):
        LogReader(path)


def test_info_of_dev_zero_is_refused_at_once() -> None:
    code, stderr, peak_mb = run_measured("info", "/dev/zero", timeout=60)
    assert code == 2
    assert "/dev/zero is a device, not an MCAP file" in assert_one_error_line(stderr)
    assert peak_mb < PEAK_LIMIT_MB


FIFO_COMMANDS = [
    ("info", ["info", "FIFO"]),
    ("cat", ["cat", "FIFO"]),
    ("diff", ["diff", "FIFO", "FIFO"]),
    ("train", ["train", "FIFO", "--out", "OUT/model.npz"]),
    ("replay", ["replay", "FIFO", "--model", "MODEL", "--no-ik", "--out", "OUT/out.mcap"]),
    ("stream", ["stream", "FIFO", "--to", "127.0.0.1:9"]),
    ("retarget", ["retarget", "FIFO", "--out", "OUT/ref.mcap"]),
    ("track", ["track", "FIFO", "--out", "OUT/track.mcap"]),
    ("simulate", ["simulate", "FIFO", "--out", "OUT/robot.mcap"]),
    ("view", ["view", "FIFO", "--rrd", "OUT/view.rrd"]),
    ("import-received", ["import", "received", "FIFO", "--out", "OUT"]),
    ("import-rosbag", ["import", "rosbag", "FIFO", "--out", "OUT"]),
    ("import-xsens", ["import", "xsens", "FIFO_CSV", "--out", "OUT"]),
]


@pytest.mark.parametrize("args", [c[1] for c in FIFO_COMMANDS], ids=[c[0] for c in FIFO_COMMANDS])
def test_a_fifo_as_input_hangs_no_command(tmp_path, models, args) -> None:
    fifo, fifo_csv = tmp_path / "in.mcap", tmp_path / "in.csv"
    os.mkfifo(fifo)
    os.mkfifo(fifo_csv)
    names = {"FIFO": fifo, "FIFO_CSV": fifo_csv, "MODEL": models["good"]}
    (tmp_path / "out").mkdir()  # an output file's folder must exist: the FIFO is the fault
    resolved = [str(names.get(a, a)).replace("OUT", str(tmp_path / "out")) for a in args]
    try:
        done = run_cli(*resolved, timeout=90)
    except subprocess.TimeoutExpired:
        pytest.fail(f"teleoplog {' '.join(args)} hangs on a FIFO")
    assert done.returncode == 2, done.stderr
    assert "is a FIFO" in assert_one_error_line(done.stderr)


def test_a_folder_is_refused_by_cat(tmp_path) -> None:
    done = run_cli("cat", tmp_path)
    assert done.returncode == 2
    assert "is a folder" in assert_one_error_line(done.stderr)


def test_no_warning_for_a_whole_log_read_in_pieces(bad_logs) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        reader = LogReader(bad_logs["good"], check=False)
        first, last = reader.time_range_ns(OPERATOR_REFERENCE)
        rows = list(reader.messages([OPERATOR_REFERENCE], start_ns=first, end_ns=first))
    assert len(rows) == 1 and last > first
