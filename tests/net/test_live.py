"""Live UDP on loopback: stream_log -> UdpRecorder -> MCAP, with real sockets (bounded in time)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.errors import ConfigError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log.topics import OPERATOR_REFERENCE, RECEIVED_PACKETS
from teleoplog.net import ForwardChannel, TraceDelay
from teleoplog.net.logs import read_packets
from teleoplog.net.recorder import UdpRecorder
from teleoplog.net.streamer import stream_log
from teleoplog.net.wire import MAX_DATAGRAM_BYTES, encode_data, encode_hello
from teleoplog_cli.commands.net import stream, udp

MS = 1_000_000
NAMES = ("com_x", "r_hand_z", "neck_yaw")
ROOT = Path(__file__).resolve().parents[2]


def operator_stream(n: int = 150):
    stamps = 5_000 * MS + np.arange(n, dtype=np.int64) * 10 * MS
    t = np.arange(n) / 100.0
    values = np.column_stack([0.01 * t, 0.6 + 0.1 * np.sin(t), np.cos(3 * t)])
    return stamps, values


class Recording:
    """A recorder running in a thread; ``finish(expected)`` waits for the packets, then stops."""

    def __init__(self, path: Path, **options) -> None:
        self.recorder = UdpRecorder(path, **options)
        self.stats = None
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        self.stats = self.recorder.run(handle_signals=False)

    @property
    def address(self):
        return self.recorder.address

    def finish(self, expected: int, timeout_s: float = 5.0):
        deadline = time.monotonic() + timeout_s
        while self.recorder.stats.recorded < expected and time.monotonic() < deadline:
            time.sleep(0.01)
        self.recorder.stop()
        self.thread.join(timeout_s)
        assert not self.thread.is_alive()
        self.recorder.close()
        return self.stats


def test_loopback_stream_is_recorded_in_order_with_plausible_stamps(tmp_path):
    out = tmp_path / "received.mcap"
    stamps, values = operator_stream()
    recording = Recording(out)
    before = time.time_ns()
    report = stream_log(stamps, values, NAMES, recording.address, speed=5.0)
    stats = recording.finish(report.sent)
    after = time.time_ns()
    assert report.sent == len(stamps) and report.dropped == 0
    assert stats.recorded == len(stamps) and stats.malformed_total == 0
    table = read_packets(out)
    np.testing.assert_array_equal(table.seq, np.arange(len(stamps)))   # every packet, in order
    np.testing.assert_array_equal(table.values, values)
    assert table.names == NAMES
    assert np.all(np.diff(table.send_ns) > 0)
    assert np.all(table.tau_f_ns >= 0)                                 # S8 on one clock
    assert before <= table.send_ns[0] and table.receive_ns[-1] <= after
    # the send stamps follow the 100 Hz ticks, compressed by the speed factor
    np.testing.assert_array_equal(np.diff(table.send_ns), 2 * MS)
    meta = LogReader(out).metadata()
    assert "provenance" in meta and "recorder" in meta


def test_injected_loss_recorded_count_is_sent_minus_dropped(tmp_path):
    out = tmp_path / "lossy.mcap"
    stamps, values = operator_stream(200)
    channel = ForwardChannel.from_specs("constant:1ms", "gilbert-elliott:p=0.05,r=0.3")
    recording = Recording(out)
    report = stream_log(stamps, values, NAMES, recording.address, channel=channel,
                        rng=np.random.default_rng(4), speed=5.0)
    stats = recording.finish(report.sent)
    assert report.dropped > 0
    assert report.sent == len(stamps) - report.dropped
    assert stats.recorded == report.sent
    table = read_packets(out)
    expected = np.setdiff1d(np.arange(len(stamps)), report.dropped_seq)
    np.testing.assert_array_equal(table.seq, expected)
    np.testing.assert_array_equal(table.values, values[expected])


def test_delayed_stream_arrives_reordered_no_earlier_than_its_delay(tmp_path):
    out = tmp_path / "delayed.mcap"
    stamps, values = operator_stream(100)
    channel = ForwardChannel.from_specs("normal:mean=30ms,std=10ms", None, "5%")
    recording = Recording(out)
    report = stream_log(stamps, values, NAMES, recording.address, channel=channel,
                        rng=np.random.default_rng(1), speed=5.0)
    stats = recording.finish(report.sent)
    assert stats.recorded == report.sent == 100 + report.duplicated
    table = read_packets(out)
    planned = channel.transmit(np.arange(100, dtype=np.int64) * 2 * MS, np.random.default_rng(1))
    assert np.count_nonzero(np.diff(table.seq) < 0) > 0               # re-ordered on the wire
    first_delay = {}
    for i, d in zip(planned.index.tolist(), planned.delay_ns.tolist(), strict=True):
        first_delay.setdefault(i, d)
    for seq, tau in zip(table.seq.tolist(), table.tau_f_ns.tolist(), strict=True):
        assert tau >= first_delay[seq]                                 # never sent early
    # a trace taken from this log replays every measured arrival, duplicates included:
    # packet k gets the delay(s) recorded for seq k
    again = ForwardChannel(TraceDelay.from_log(out)).transmit(
        np.arange(100, dtype=np.int64) * 2 * MS, np.random.default_rng(0))
    assert again.n_duplicates == report.duplicated and again.n_lost == 0
    assert (sorted(zip(again.index.tolist(), again.delay_ns.tolist(), strict=True))
            == sorted(zip(table.seq.tolist(), table.tau_f_ns.tolist(), strict=True)))


def test_malformed_and_oversized_datagrams_are_counted_and_skipped(tmp_path):
    out = tmp_path / "noisy.mcap"
    recording = Recording(out)
    host, port = recording.address
    good = [encode_data(k, 1000 + k, np.arange(3.0) + k) for k in range(5)]
    junk = [b"", b"hello robot", b"TPLG" + bytes(30), good[0][:-3],
            b"\0" * (MAX_DATAGRAM_BYTES + 100), encode_data(9, 9, np.zeros(2))]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.sendto(encode_hello(0, 0, NAMES), (host, port))
        for k, datagram in enumerate(good):
            sock.sendto(junk[k], (host, port))
            sock.sendto(datagram, (host, port))
        sock.sendto(junk[5], (host, port))
    stats = recording.finish(5)
    assert stats.recorded == 5
    assert stats.malformed_total == 6
    assert stats.malformed["oversized"] == 1 and stats.malformed["channels"] == 1
    assert read_packets(out).seq.tolist() == [0, 1, 2, 3, 4]


def test_packets_before_the_hello_wait_bounded_then_get_its_names(tmp_path):
    out = tmp_path / "late_hello.mcap"
    recording = Recording(out, max_unnamed=3)
    address = recording.address
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        for k in range(5):
            sock.sendto(encode_data(k, k, np.zeros(3)), address)
        time.sleep(0.2)
        sock.sendto(encode_hello(5, 5, NAMES), address)
        sock.sendto(encode_data(5, 5, np.zeros(3)), address)
    stats = recording.finish(4)
    assert stats.unnamed_dropped == 2          # the oldest two made room
    assert read_packets(out).seq.tolist() == [2, 3, 4, 5]


def test_duration_stops_and_finishes_the_file(tmp_path):
    out = tmp_path / "empty.mcap"
    with UdpRecorder(out, flush_interval_s=0.05) as recorder:
        stats = recorder.run(duration_s=0.3, handle_signals=False)
    assert out.exists() and not (tmp_path / "empty.mcap.partial").exists()
    assert stats.recorded == 0 and stats.flushes >= 1
    assert LogReader(out).metadata_value("recorder", "recorded") == 0


def _start_cli_recorder(out: Path) -> tuple[subprocess.Popen, tuple[str, int]]:
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{ROOT / 'cli'}"}
    code = "from teleoplog_cli.commands.net import udp; udp()"
    process = subprocess.Popen(
        [sys.executable, "-c", code, "--listen", "127.0.0.1:0", "--out", str(out)],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    line = process.stderr.readline()
    assert line.startswith("listening on "), line
    host, port = line.split()[2].rstrip(",").rsplit(":", 1)
    return process, (host, int(port))


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_record_udp_stops_cleanly_on_signals(tmp_path, signum):
    out = tmp_path / "signalled.mcap"
    process, address = _start_cli_recorder(out)
    try:
        stamps, values = operator_stream(30)
        report = stream_log(stamps, values, NAMES, address, speed=10.0)
        time.sleep(0.3)
        process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, stderr
    assert f"recorded {report.sent} packets" in stdout
    assert read_packets(out).seq.tolist() == list(range(30))


def test_stream_command_sends_a_log(tmp_path):
    log = tmp_path / "operator.mcap"
    stamps, values = operator_stream(60)
    with LogWriter(log) as writer:
        for stamp, row in zip(stamps.tolist(), values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, NAMES, row)
    out = tmp_path / "received.mcap"
    recording = Recording(out, topic=RECEIVED_PACKETS)
    host, port = recording.address
    result = CliRunner().invoke(stream, [str(log), "--to", f"{host}:{port}", "--speed", "10",
                                         "--loss", "bernoulli:p=0.2", "--seed", "3"])
    assert result.exit_code == 0, result.output
    sent = int(result.output.split("sent ")[1].split()[0])
    stats = recording.finish(sent)
    assert 0 < stats.recorded == sent < 60
    table = read_packets(out)
    np.testing.assert_array_equal(table.values, values[table.seq])


def test_stream_of_a_missing_log_is_a_usage_error(tmp_path):
    result = CliRunner().invoke(stream, [str(tmp_path / "missing.mcap"), "--to", "127.0.0.1:9"])
    assert result.exit_code == 2


@pytest.mark.parametrize(("command", "args"), [
    (stream, ["LOG", "--to", "127.0.0.1:0"]),
    (stream, ["LOG", "--to", "127.0.0.1:9", "--delay-model", "normal:mean=-1,std=0"]),
    (stream, ["LOG", "--to", "127.0.0.1:9", "--loss", "bernoulli:p=2"]),
    (stream, ["LOG", "--to", "127.0.0.1:9", "--rate", "0"]),
    (udp, ["--listen", "127.0.0.1:notaport", "--out", "x.mcap"]),
    (udp, ["--listen", "example.org:5", "--out", "x.mcap"]),
    (udp, ["--listen", "127.0.0.1:0", "--out", "x.mcap", "--flush-interval", "0"]),
    (udp, ["--listen", "127.0.0.1:0", "--out", "x.mcap", "--duration", "-1"]),
])
def test_cli_user_errors_are_config_errors(tmp_path, command, args):
    log = tmp_path / "operator.mcap"
    stamps, values = operator_stream(5)
    with LogWriter(log) as writer:
        for stamp, row in zip(stamps.tolist(), values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, NAMES, row)
    args = [str(log) if a == "LOG" else str(tmp_path / a) if a == "x.mcap" else a for a in args]
    result = CliRunner().invoke(command, args)
    refused_by_its_type = result.exit_code == 2 and "Invalid value" in result.output
    assert isinstance(result.exception, ConfigError) or refused_by_its_type, result.output


def test_datagrams_queued_before_the_recorder_runs_keep_their_arrival_stamps(tmp_path):
    """A datagram that reached the listening socket before the recording loop started is
    stamped when it arrived (by the kernel), not when it was read: it is neither late nor
    out of order with those after it."""
    out = tmp_path / "early.mcap"
    recorder = UdpRecorder(out)
    if sys.platform != "linux":
        pytest.skip("kernel receive stamps are a Linux feature")
    # Linux turns receive stamping on for the machine a moment after the first socket asks
    # (a deferred work item, when no other socket has it on): let that happen first.
    time.sleep(0.1)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.sendto(encode_hello(0, 0, NAMES), recorder.address)
        sent_first_ns = time.time_ns()
        sock.sendto(encode_data(0, 0, np.zeros(3)), recorder.address)
        time.sleep(0.3)  # the loop is not running yet: the datagram waits in the buffer
        thread = threading.Thread(target=recorder.run, kwargs={"handle_signals": False},
                                  daemon=True)
        thread.start()
        for k in range(1, 4):
            sock.sendto(encode_data(k, k * 10 * MS, np.zeros(3)), recorder.address)
    deadline = time.monotonic() + 5.0
    while recorder.stats.recorded < 4 and time.monotonic() < deadline:
        time.sleep(0.01)
    recorder.stop()
    thread.join(5.0)
    recorder.close()
    packets = read_packets(out)
    assert packets.seq.tolist() == [0, 1, 2, 3]
    assert packets.receive_ns[0] - sent_first_ns < 100 * MS  # not the 300 ms it waited


def test_a_running_recording_is_never_replaced_even_with_force(tmp_path):
    """A second recorder on the output of a running one is refused, --force or not (it
    would truncate the .partial being written); once the first is closed, --force works."""
    out = tmp_path / "live.mcap"
    first = Recording(out)
    holder = rf"being written by another writer \(PID {os.getpid()}\)"
    with pytest.raises(ConfigError, match=holder):
        UdpRecorder(out, overwrite=True)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.sendto(encode_hello(0, 0, NAMES), first.address)
        for k in range(3):
            sock.sendto(encode_data(k, k * 10 * MS, np.zeros(3)), first.address)
    first.finish(3)
    assert read_packets(out).seq.tolist() == [0, 1, 2]
    assert not list(tmp_path.glob(".*.lock"))
    UdpRecorder(out, overwrite=True).close()
