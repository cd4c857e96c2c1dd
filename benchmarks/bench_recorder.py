"""The live recorder under load, and what a SIGKILL costs it (loopback only, bounded).

``flood``: a `teleoplog record udp` subprocess on 127.0.0.1 receives about 10x the
nominal 100 Hz stream's rate (10,000 datagrams/s) for a few seconds, with malformed and
oversized datagrams mixed in and DATA packets sent before any HELLO (they wait in the
bounded queue). Reported: rate, duration, datagrams sent, packets recorded, malformed
counted by the recorder (its ``recorder`` metadata record), the kernel's drops on the
socket (/proc/net/udp) and the recorder's peak resident memory (VmHWM).

``recovery``: a recorder is killed with SIGKILL in the middle of a 100 Hz stream; the
``.partial`` file it leaves is read back: recovered packets / packets sent before the
kill (on loopback every datagram sent is received), for the default 1 s flush interval
and a shorter one.

Nothing here is a peer comparison: ``peer`` and ``speedup`` are None.
"""

import os
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from tempfile import TemporaryDirectory

import numpy as np

from teleoplog.files.atomic import leftover_partials

ROOT = Path(__file__).resolve().parents[1]
NAMES = tuple(f"ch{i}" for i in range(20))
"""20 channels, as the reference vector (182-byte DATA packets)."""


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{ROOT / 'cli'}"}


# -- the recorder process ---------------------------------------------------------------
@dataclass
class RecorderProcess:
    """A `python -m teleoplog_cli record udp` subprocess, ready when constructed."""

    out: Path
    flush_interval_s: float = 1.0
    process: subprocess.Popen = field(init=False)
    address: tuple[str, int] = field(init=False)

    def __post_init__(self) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "teleoplog_cli", "record", "udp", "--listen",
             "127.0.0.1:0", "--out", str(self.out), "--flush-interval",
             str(self.flush_interval_s)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
        line = self.process.stderr.readline()  # printed once the file is open, signals set
        if not line.startswith("listening on "):
            self.process.kill()
            raise RuntimeError(f"the recorder did not start: {line!r}")
        host, port = line.split()[2].rstrip(",").rsplit(":", 1)
        self.address = (host, int(port))

    def status_kib(self, key: str) -> int:
        """A memory figure of /proc/<pid>/status (VmRSS, VmHWM), KiB."""
        for line in Path(f"/proc/{self.process.pid}/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1])
        raise KeyError(key)

    def socket_counters(self) -> tuple[int, int]:
        """(bytes waiting in the receive queue, datagrams the kernel dropped) of its socket."""
        port = f"{self.address[1]:04X}"
        for line in Path("/proc/net/udp").read_text().splitlines()[1:]:
            fields = line.split()
            if fields[1].endswith(":" + port):
                return int(fields[4].split(":")[1], 16), int(fields[-1])
        raise LookupError(f"no UDP socket on port {self.address[1]}")

    def drain(self, timeout_s: float = 10.0) -> None:
        """Wait until the recorder has read every queued datagram."""
        deadline = time.monotonic() + timeout_s
        while self.socket_counters()[0] and time.monotonic() < deadline:
            time.sleep(0.02)

    def stop(self, signum: int = signal.SIGINT, timeout_s: float = 30.0) -> tuple[str, str]:
        """Send a signal and wait for the process; (stdout, stderr)."""
        self.process.send_signal(signum)
        try:
            return self.process.communicate(timeout=timeout_s)
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.process.wait()


# -- datagrams ---------------------------------------------------------------------------
def _datagrams() -> dict[str, bytes]:
    from teleoplog.net.wire import MAX_DATAGRAM_BYTES, encode_data

    valid = encode_data(0, time.time_ns(), np.zeros(len(NAMES)))
    return {
        "magic": b"XXXX" + valid[4:],
        "version": valid[:4] + bytes([9]) + valid[5:],
        "truncated": valid[:10],
        "length": valid + b"\x00" * 3,
        "channels": encode_data(0, time.time_ns(), np.zeros(3)),  # 3 values, HELLO names 20
        "oversized": valid + b"\x00" * (MAX_DATAGRAM_BYTES + 100 - len(valid)),
        "oversized_64k": valid + b"\x00" * (60_000 - len(valid)),
    }


MALFORMED_REASONS = {"magic": "magic", "version": "version", "truncated": "truncated",
                     "length": "length", "channels": "channels", "oversized": "oversized",
                     "oversized_64k": "oversized"}
"""Each bad datagram kind and the reason the recorder must count it under."""


@dataclass
class FloodReport:
    """What was sent, and what the recorder says and wrote."""

    rate_hz: float
    duration_s: float
    sent: int
    data_sent: int
    unnamed_sent: int
    bad_sent: dict[str, int]
    recorded: int
    logged: int
    malformed: dict[str, int]
    unnamed_dropped: int
    datagrams_seen: int
    kernel_drops: int
    peak_rss_kib: int
    idle_rss_kib: int
    exit_code: int


def flood(out: Path, rate_hz: float = 10_000.0, duration_s: float = 3.0, *,
          bad_every: int = 20, unnamed: int = 1500, flush_interval_s: float = 1.0
          ) -> FloodReport:
    """Flood a recorder subprocess on loopback; stop it with SIGINT and read its log."""
    from teleoplog.log import LogReader
    from teleoplog.log.topics import RECEIVED_PACKETS
    from teleoplog.net.wire import encode_data, encode_hello

    recorder = RecorderProcess(out, flush_interval_s)
    try:
        idle = recorder.status_kib("VmRSS")
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        bad = _datagrams()
        bad_kinds = list(bad)
        bad_sent = dict.fromkeys(bad_kinds, 0)
        values = np.linspace(0.0, 1.0, len(NAMES))
        seq = hellos = sent = data_sent = 0
        total = int(rate_hz * duration_s)
        start = time.perf_counter()
        k = 0
        while k < total:
            due = min(total, int((time.perf_counter() - start) * rate_hz) + 1)
            while k < due:
                if k < unnamed:  # before any HELLO: at most 1000 wait, the oldest dropped
                    datagram = encode_data(seq, time.time_ns(), values)
                    seq += 1
                    data_sent += 1
                elif k == unnamed or k % 1000 == 500:
                    datagram = encode_hello(seq, time.time_ns(), NAMES)
                    hellos += 1
                elif bad_every and k % bad_every == bad_every - 1:
                    kind = bad_kinds[(k // bad_every) % len(bad_kinds)]
                    datagram = bad[kind]
                    bad_sent[kind] += 1
                else:
                    datagram = encode_data(seq, time.time_ns(), values)
                    seq += 1
                    data_sent += 1
                sock.sendto(datagram, recorder.address)
                sent += 1
                k += 1
            time.sleep(0.0005)
        elapsed = time.perf_counter() - start
        sock.close()
        recorder.drain()
        drops = recorder.socket_counters()[1]
        peak = recorder.status_kib("VmHWM")
        recorder.stop(signal.SIGINT)
    finally:
        if recorder.process.poll() is None:
            recorder.process.kill()
    reader = LogReader(out)
    stats = {k: reader.metadata_value("recorder", k) for k in reader.metadata()["recorder"]}
    logged = reader.topics()[RECEIVED_PACKETS].count if reader.has_topic(RECEIVED_PACKETS) else 0
    return FloodReport(rate_hz, elapsed, sent, data_sent, unnamed, bad_sent, stats["recorded"],
                       logged, stats["malformed"], stats["unnamed_dropped"],
                       stats["datagrams"], drops, peak, idle, recorder.process.returncode)


# -- SIGKILL ----------------------------------------------------------------------------
@dataclass
class KillReport:
    """A recorder killed mid-stream: what had been sent, what its .partial file holds."""

    sent_before_kill: int
    recovered: int
    seqs_are_a_prefix: bool
    final_file_exists: bool
    partial_file_exists: bool

    @property
    def rate(self) -> float:
        return self.recovered / self.sent_before_kill if self.sent_before_kill else 1.0


def kill_mid_stream(out: Path, flush_interval_s: float, kill_after_s: float,
                    rate_hz: float = 100.0, quiet_s: float = 0.0) -> KillReport:
    """Stream at ``rate_hz``; SIGKILL the recorder ``kill_after_s`` seconds in (after
    ``quiet_s`` without packets, if given); read back what the .partial file holds."""
    from teleoplog.net.logs import read_packets
    from teleoplog.net.wire import encode_data, encode_hello

    recorder = RecorderProcess(out, flush_interval_s)
    sent = 0
    stop = threading.Event()

    def send() -> None:
        nonlocal sent
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            sock.sendto(encode_hello(0, time.time_ns(), NAMES), recorder.address)
            start = time.perf_counter()
            while not stop.is_set():
                sock.sendto(encode_data(sent, time.time_ns(), np.full(len(NAMES), sent * 1e-3)),
                            recorder.address)
                sent += 1
                wait = start + sent / rate_hz - time.perf_counter()
                if wait > 0:
                    time.sleep(wait)

    sender = threading.Thread(target=send, daemon=True)
    try:
        sender.start()
        time.sleep(kill_after_s)
        if quiet_s:
            stop.set()
            sender.join()
            time.sleep(quiet_s)
        sent_before = sent
        recorder.process.send_signal(signal.SIGKILL)
        recorder.process.wait(timeout=10)
    finally:
        stop.set()
        sender.join()
        if recorder.process.poll() is None:
            recorder.process.kill()
        recorder.process.communicate()
    partials = leftover_partials(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        seqs = read_packets(partials[0]).seq.tolist() if len(partials) == 1 else []
    return KillReport(sent_before, len(seqs), seqs == list(range(len(seqs))), out.exists(),
                      len(partials) == 1)


def _row(name: str, value: float, unit: str) -> dict:
    return {"name": name, "value": float(value), "unit": unit, "peer": None, "speedup": None}


def _serialization_rows(n: int) -> list[dict]:
    """The recorder's per-packet serialization: the template against rosbags (its peer)."""
    from teleoplog.log import messages as m
    from teleoplog.log import types as t
    from teleoplog.log.packet_template import PacketTemplate

    values = np.linspace(0.0, 1.0, len(NAMES))
    template = PacketTemplate(NAMES)

    def ours() -> None:
        for k in range(n):
            template.serialize(k, k, k, values)

    def peer() -> None:
        for k in range(n):
            t.serialize(m.packet(k, k, k, NAMES, values), t.PACKET)

    best = {}
    for name, function in (("ours", ours), ("peer", peer)):
        best[name] = min(_timed(function) for _ in range(3)) / n
    return [{"name": "Packet CDR bytes (20 channels)", "value": best["ours"] * 1e6,
             "unit": "us/packet", "peer": "rosbags serialize_cdr",
             "speedup": best["peer"] / best["ours"]}]


def _timed(function) -> float:
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def run(quick: bool) -> list[dict]:
    """Rows: the flood (rate, duration, sent, recorded, malformed, drops, peak RSS), the
    recovery rate after SIGKILL, and the per-packet serialization."""
    rows = _serialization_rows(2000 if quick else 20000)
    with TemporaryDirectory() as scratch:
        for seconds in ((1.5,) if quick else (2.0, 6.0)):
            report = flood(Path(scratch) / f"flood_{seconds}.mcap", 10_000.0, seconds)
            label = f"flood {report.rate_hz:.0f}/s {seconds:g} s"
            rows += [
                _row(f"{label}: duration", report.duration_s, "s"),
                _row(f"{label}: datagrams sent", report.sent, "datagrams"),
                _row(f"{label}: DATA packets sent", report.data_sent, "packets"),
                _row(f"{label}: packets recorded", report.recorded, "packets"),
                _row(f"{label}: nameless dropped", report.unnamed_dropped, "packets"),
                _row(f"{label}: malformed sent", sum(report.bad_sent.values()), "datagrams"),
                _row(f"{label}: malformed counted", sum(report.malformed.values()),
                     "datagrams"),
                _row(f"{label}: kernel drops", report.kernel_drops, "datagrams"),
                _row(f"{label}: peak RSS", report.peak_rss_kib / 1024, "MiB"),
                _row(f"{label}: RSS growth", (report.peak_rss_kib - report.idle_rss_kib)
                     / 1024, "MiB"),
            ]
        runs = 2 if quick else 5
        rng = np.random.default_rng(0)
        for flush in (1.0, 0.2):
            reports = [kill_mid_stream(Path(scratch) / f"kill_{flush}_{i}.mcap", flush,
                                       float(rng.uniform(1.2, 2.5))) for i in range(runs)]
            sent = sum(r.sent_before_kill for r in reports)
            recovered = sum(r.recovered for r in reports)
            rows.append(_row(f"SIGKILL at 100 Hz, flush {flush:g} s: recovered/sent "
                             f"({runs} runs, {sent} sent)", recovered / sent, "fraction"))
    return rows

if __name__ == "__main__":
    for row in run("--quick" in sys.argv):
        print(f"{row['name']:<64} {row['value']:>10.4g} {row['unit']}")
