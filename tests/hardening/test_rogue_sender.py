"""A rogue sender on loopback (issue 16, point 3): real UDP sockets, bounded in count and time.

A recording is one stream: the recorder locks onto its first sender's address and port.
Another local socket's HELLO (3 names, or 20 other names) must neither drop nor relabel
the stream's DATA packets; the summary counts what was ignored, and `import received`
warns about a recording that met any.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.importers.received import ForeignPacketsWarning, import_received
from teleoplog.log import LogReader
from teleoplog.net.logs import read_packets
from teleoplog.net.recorder import UdpRecorder
from teleoplog.net.wire import encode_data, encode_hello
from tests.hardening.inputs import cli_env

MS = 1_000_000
NAMES = tuple(REFERENCE_CHANNELS)  # the 20 channels of the operator stream
VALID = 50


def _values(k: int) -> np.ndarray:
    return np.linspace(0.0, 1.0, len(NAMES)) + 0.001 * k


class Sender:
    """A UDP socket of its own (its own port): the stream, or the rogue."""

    def __init__(self, address: tuple[str, int]) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.address = address

    def hello(self, seq: int, names) -> None:
        self.sock.sendto(encode_hello(seq, time.time_ns(), names), self.address)

    def data(self, seq: int, values: np.ndarray) -> None:
        self.sock.sendto(encode_data(seq, 1_000 * MS + seq * 10 * MS, values), self.address)

    def close(self) -> None:
        self.sock.close()


def _record(out: Path, rogue_names: tuple[str, ...]):
    """The stream (HELLO, 10 DATA), the rogue's HELLO, then 50 more valid DATA packets."""
    recorder = UdpRecorder(out)
    thread = threading.Thread(target=recorder.run, kwargs={"handle_signals": False},
                              daemon=True)
    thread.start()
    stream, rogue = Sender(recorder.address), Sender(recorder.address)
    try:
        stream.hello(0, NAMES)
        for k in range(10):
            stream.data(k, _values(k))
        deadline = time.monotonic() + 5
        while recorder.stats.recorded < 10 and time.monotonic() < deadline:
            time.sleep(0.005)
        rogue.hello(10, rogue_names)
        rogue.data(10, np.zeros(len(rogue_names)))
        time.sleep(0.05)  # the rogue's datagrams are read before the stream goes on
        for k in range(10, 10 + VALID):
            stream.data(k, _values(k))
        while recorder.stats.recorded < 10 + VALID and time.monotonic() < deadline:
            time.sleep(0.005)
    finally:
        recorder.stop()
        thread.join(5)
        recorder.close()
        stream.close()
        rogue.close()
    assert not thread.is_alive()
    return recorder.stats


def test_a_rogue_hello_with_3_names_does_not_drop_the_next_50_packets(tmp_path):
    out = tmp_path / "received.mcap"
    stats = _record(out, ("a", "b", "c"))
    assert stats.recorded == 10 + VALID
    assert stats.malformed_total == 0
    assert stats.foreign == 2 and len(stats.foreign_senders) == 1
    table = read_packets(out)
    assert table.seq.tolist() == list(range(10 + VALID))
    assert table.names == NAMES
    np.testing.assert_array_equal(table.values, np.stack([_values(k) for k in range(60)]))


def test_a_rogue_hello_with_20_other_names_does_not_relabel_packets(tmp_path):
    out = tmp_path / "received.mcap"
    other = tuple(f"rogue_{i}" for i in range(len(NAMES)))
    stats = _record(out, other)
    assert stats.recorded == 10 + VALID and stats.foreign == 2
    reader = LogReader(out)
    names = {tuple(msg.names) for _, _, msg in reader.messages()}
    assert names == {NAMES}  # every packet keeps the stream's own names
    assert reader.metadata_value("recorder", "names") == list(NAMES)
    assert reader.metadata_value("recorder", "foreign") == 2


def test_a_renaming_hello_of_the_sender_itself_is_counted_and_ignored(tmp_path):
    out = tmp_path / "received.mcap"
    recorder = UdpRecorder(out)
    thread = threading.Thread(target=recorder.run, kwargs={"handle_signals": False},
                              daemon=True)
    thread.start()
    stream = Sender(recorder.address)
    try:
        stream.hello(0, NAMES)
        stream.data(0, _values(0))
        stream.hello(1, tuple(reversed(NAMES)))  # the same socket: not the same stream
        stream.data(1, _values(1))
        deadline = time.monotonic() + 5
        while recorder.stats.recorded < 2 and time.monotonic() < deadline:
            time.sleep(0.005)
    finally:
        recorder.stop()
        thread.join(5)
        recorder.close()
        stream.close()
    assert recorder.stats.renamed == 1 and recorder.stats.names == NAMES
    assert read_packets(out).names == NAMES


def test_import_received_warns_when_the_recording_met_another_sender(tmp_path):
    out = tmp_path / "received.mcap"
    _record(out, ("a", "b", "c"))
    with pytest.warns(ForeignPacketsWarning, match="2 datagrams came from other senders"):
        [log] = import_received([out], tmp_path / "imported", task="reach")
    assert log.exists()


def test_import_received_of_a_clean_recording_does_not_warn(tmp_path):
    out = tmp_path / "received.mcap"
    recorder = UdpRecorder(out)
    thread = threading.Thread(target=recorder.run, kwargs={"handle_signals": False},
                              daemon=True)
    thread.start()
    stream = Sender(recorder.address)
    try:
        stream.hello(0, NAMES)
        for k in range(20):
            stream.data(k, _values(k))
        deadline = time.monotonic() + 5
        while recorder.stats.recorded < 20 and time.monotonic() < deadline:
            time.sleep(0.005)
    finally:
        recorder.stop()
        thread.join(5)
        recorder.close()
        stream.close()
    with warnings.catch_warnings():
        warnings.simplefilter("error", ForeignPacketsWarning)
        import_received([out], tmp_path / "imported", task="reach")


def test_record_udp_summary_counts_the_other_senders(tmp_path):
    out = tmp_path / "received.mcap"
    process = subprocess.Popen(
        [sys.executable, "-m", "teleoplog_cli", "record", "udp", "--listen", "127.0.0.1:0",
         "--out", str(out), "--duration", "1.5"],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=cli_env())
    try:
        line = process.stderr.readline()
        assert line.startswith("listening on "), line
        host, port = line.split()[2].rstrip(",").rsplit(":", 1)
        stream, rogue = Sender((host, int(port))), Sender((host, int(port)))
        stream.hello(0, NAMES)
        for k in range(5):
            stream.data(k, _values(k))
        rogue.hello(5, ("a", "b", "c"))
        for k in range(5, 10):
            stream.data(k, _values(k))
        stream.close()
        rogue.close()
        stdout, stderr = process.communicate(timeout=20)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, stderr
    assert "recorded 10 packets" in stdout and "1 from other senders" in stdout, stdout
    assert "datagrams from other senders" in stderr and "Traceback" not in stderr
