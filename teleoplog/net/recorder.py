"""Record the operator packets arriving over UDP into an MCAP log (``record udp``).

The recorder binds a UDP socket (loopback, 127.0.0.1, unless told otherwise) and
writes every valid DATA packet it receives, as it comes, as a teleoplog_msgs/Packet on
``/robot/received``: sequence number, the operator's send stamp and the receive stamp
(the kernel's arrival stamp, CLOCK_REALTIME, see :mod:`teleoplog.net.rxstamp`: the robot
clock of S8),
the channel names and values. Duplicates and re-ordered packets are recorded as they
arrive (the log is what the robot received). Malformed or oversized datagrams (see
:mod:`teleoplog.net.wire`) are counted by reason and skipped; they never stop it.

A recording is one stream: one sender and one session. The recorder locks onto the
address and port of the first valid packet's sender; every datagram from any other
address or port (another local process, a streamer restarted on a new socket) is counted
apart as ``foreign`` and never changes the recorded names or values, and a HELLO of the
locked sender that names other channels is counted as ``renamed`` and ignored: the names
are those of the stream's first HELLO. The summary and the ``recorder`` metadata report
both, and ``import received`` warns about a recording that holds any.

Memory is bounded: packets go to the writer at once (the writer holds at most one
chunk), the receive buffer is one datagram, and the DATA packets that arrive before the
first HELLO (which carries the channel names) wait in a queue of at most
``max_unnamed`` packets, the oldest dropped first; the ones still nameless at the end
are counted as ``unnamed_dropped``. Every ``flush_interval_s`` the chunk in progress is
written and fsynced, which bounds what a crash loses (the ``.partial`` file of an
interrupted recording stays readable up to its last chunk).

It stops after ``duration_s``, when ``stop()`` is called (from any thread), or on
SIGINT / SIGTERM (when running in the main thread), and then finishes the file: it
writes a ``recorder`` metadata record with the counts and renames the file into place.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import threading
import time
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from teleoplog.errors import ConfigError
from teleoplog.files.atomic import check_output_file
from teleoplog.files.lock import OutputLock
from teleoplog.log import LogWriter
from teleoplog.log.packet_template import PacketTemplate
from teleoplog.log.time_base import RECORDED_TIME_BASE
from teleoplog.log.topics import RECEIVED_PACKETS
from teleoplog.log.types import PACKET
from teleoplog.log.writer import DEFAULT_CHUNK_SIZE, partial_paths
from teleoplog.net.address import LOOPBACK, udp_socket
from teleoplog.net.defaults import DEFAULT_FLUSH_INTERVAL_S
from teleoplog.net.rxstamp import DatagramReader
from teleoplog.net.wire import MAX_DATAGRAM_BYTES, DataPacket, MalformedPacket, decode_packet
from teleoplog.provenance import PROVENANCE, provenance

POLL_INTERVAL_S = 0.05
"""How often the receive loop wakes up to check the stop conditions and the flush timer."""
DEFAULT_MAX_UNNAMED = 1000
MAX_FOREIGN_LISTED = 16
"""How many other senders' addresses the ``recorder`` metadata lists (all are counted)."""
RECEIVE_BUFFER_BYTES = 4 << 20
"""The kernel's socket buffer (capped by net.core.rmem_max): datagrams wait there while
the recorder compresses a chunk or fsyncs; 4 MiB holds minutes of a 100 Hz stream and
about 0.3 s of a 10x flood (10,000 datagrams/s)."""


def check_duration(duration_s: float | None) -> float | None:
    """A recording duration: None (until stopped) or a positive number of seconds."""
    if duration_s is not None and not (duration_s > 0 and duration_s < float("inf")):
        raise ConfigError(f"the duration must be a positive number of seconds, got {duration_s}")
    return duration_s


DRAIN_POLL_S = 0.02
"""On stop, datagrams already queued are read until the socket stays empty this long..."""
DRAIN_MAX_S = 0.5
"""...or for at most this long (a sender that keeps flooding does not hold the stop)."""


@dataclass
class RecorderStats:
    """Counts of one recording."""

    datagrams: int = 0        # every datagram received
    recorded: int = 0         # DATA packets written to the log
    hellos: int = 0
    malformed: Counter = field(default_factory=Counter)  # by reason (oversized, magic, ...)
    unnamed_dropped: int = 0  # DATA packets that never met a HELLO
    flushes: int = 0
    names: tuple[str, ...] = ()
    kernel_stamps: bool = False
    first_receive_ns: int | None = None
    last_receive_ns: int | None = None
    sender: str | None = None  # HOST:PORT of the stream the recorder locked onto
    foreign: int = 0          # datagrams from any other sender: counted, never recorded
    foreign_senders: list[str] = field(default_factory=list)  # the first MAX_FOREIGN_LISTED
    renamed: int = 0          # HELLOs of the sender naming other channels: ignored

    @property
    def malformed_total(self) -> int:
        """All the datagrams skipped as malformed."""
        return sum(self.malformed.values())

    @property
    def intruded(self) -> bool:
        """Whether anything but the one stream reached the recorder (foreign or renamed)."""
        return self.foreign > 0 or self.renamed > 0

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the log's ``recorder`` metadata."""
        return {"datagrams": self.datagrams, "recorded": self.recorded, "hellos": self.hellos,
                "malformed": dict(sorted(self.malformed.items())),
                "unnamed_dropped": self.unnamed_dropped, "flushes": self.flushes,
                "names": list(self.names), "kernel_stamps": self.kernel_stamps,
                "first_receive_ns": self.first_receive_ns,
                "last_receive_ns": self.last_receive_ns, "sender": self.sender,
                "foreign": self.foreign, "foreign_senders": list(self.foreign_senders),
                "renamed": self.renamed}


def sender_label(address: tuple) -> str:
    """``HOST:PORT`` (``[HOST]:PORT`` for IPv6) of a datagram's source address."""
    host, port = address[0], address[1]
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def check_recording_target(out: Path) -> None:
    """A live recording cannot be made again: it never replaces a log, nor the ``.partial``
    file a killed recorder left (which holds what it had flushed), unless told to
    (``overwrite``, the CLI's ``--force``). An ``out`` naming a folder is refused before,
    as for every output (:func:`teleoplog.files.atomic.check_output_file`)."""
    if os.path.lexists(out):
        raise ConfigError(f"{out} exists: a recording never replaces a file; give another "
                          f"--out, or --force to replace it")
    left = partial_paths(out)
    if left:
        raise ConfigError(f"{left[0]} holds an unfinished recording (its recorder was "
                          f"stopped before it finished); move it away, or --force to "
                          f"record anyway")


class UdpRecorder:
    """Listen on ``host:port`` (port 0: a free port, see :attr:`address`) and record to ``out``."""

    def __init__(self, out: str | Path, host: str = LOOPBACK, port: int = 0, *,
                 topic: str = RECEIVED_PACKETS,
                 flush_interval_s: float | None = DEFAULT_FLUSH_INTERVAL_S,
                 chunk_size: int = DEFAULT_CHUNK_SIZE,
                 max_unnamed: int = DEFAULT_MAX_UNNAMED,
                 overwrite: bool = False) -> None:
        if flush_interval_s is not None and not (0 < flush_interval_s < float("inf")):
            raise ConfigError(f"the flush interval must be a positive number of seconds, "
                              f"got {flush_interval_s}")
        if max_unnamed < 0:
            raise ConfigError("max_unnamed cannot be negative")
        self.out = check_output_file(out)
        self._lock = OutputLock(self.out)  # even with overwrite: never a live recording's
        try:
            if not overwrite:
                check_recording_target(self.out)
        except ConfigError:
            self._lock.release()
            raise
        self.topic = topic
        self.flush_interval_s = flush_interval_s
        self.chunk_size = chunk_size
        self.max_unnamed = max_unnamed
        self._stop = threading.Event()
        self._sock = udp_socket(host)
        try:
            self._sock.bind((host, port))
        except OSError as error:
            self._sock.close()
            self._lock.release()
            raise ConfigError(f"cannot listen on {host}:{port}: "
                              f"{error.strerror or error}") from None
        self._sock.settimeout(POLL_INTERVAL_S)
        with contextlib.suppress(OSError):
            self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECEIVE_BUFFER_BYTES)
        # Kernel stamps from the moment the socket listens: a datagram queued before the
        # option is set carries none, and would be stamped when read (late, out of order).
        self._reader = DatagramReader(self._sock)
        self.address: tuple[str, int] = self._sock.getsockname()[:2]
        self.stats = RecorderStats()
        self._template: PacketTemplate | None = None

    # -- control -------------------------------------------------------------------
    def stop(self) -> None:
        """Ask the recording to end (thread-safe; also what SIGINT / SIGTERM do)."""
        self._stop.set()

    def close(self) -> None:
        """Release the socket and the output's lock."""
        self._sock.close()
        self._lock.release()

    def __enter__(self) -> UdpRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- recording -----------------------------------------------------------------
    def run(self, duration_s: float | None = None, *, handle_signals: bool = True,
            config: dict[str, Any] | None = None,
            on_start: Callable[[], None] | None = None) -> RecorderStats:
        """Record until the duration, ``stop()`` or a signal; returns the counts.

        ``on_start`` is called once the log is open and the signal handlers are in place:
        from then on a SIGINT / SIGTERM finishes the file properly.
        """
        check_duration(duration_s)
        previous = self._install_signals() if handle_signals else {}
        settings = {"listen": f"{self.address[0]}:{self.address[1]}", "topic": self.topic,
                    "duration_s": duration_s, "flush_interval_s": self.flush_interval_s,
                    **(config or {})}
        metadata = {PROVENANCE: provenance("record udp", settings)}
        try:
            with LogWriter(self.out, chunk_size=self.chunk_size, metadata=metadata,
                           keep_partial=True, lock=self._lock,
                           time_base=RECORDED_TIME_BASE) as writer:
                if on_start is not None:
                    on_start()
                self._loop(writer, duration_s)
                writer.add_metadata("recorder", self.stats.to_dict())
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
        return self.stats

    def _install_signals(self) -> dict[int, Any]:
        if threading.current_thread() is not threading.main_thread():
            return {}
        previous = {}
        for signum in (signal.SIGINT, signal.SIGTERM):
            previous[signum] = signal.signal(signum, lambda *_: self._stop.set())
        return previous

    def _loop(self, writer: LogWriter, duration_s: float | None) -> None:
        stats = self.stats
        unnamed: deque[tuple[DataPacket, int]] = deque()
        names: tuple[str, ...] | None = None
        begin = time.monotonic()
        deadline = None if duration_s is None else begin + duration_s
        next_flush = None if self.flush_interval_s is None else begin + self.flush_interval_s
        buffer = bytearray(MAX_DATAGRAM_BYTES + 1)
        reader = self._reader
        stats.kernel_stamps = reader.kernel_stamps
        drain_until = None
        sender: tuple | None = None  # (host, port) of the stream, from its first valid packet
        while True:
            now = time.monotonic()
            ending = self._stop.is_set() or (deadline is not None and now >= deadline)
            if ending and drain_until is None:
                # What already sits in the socket buffer arrived before the end: keep it.
                drain_until = now + DRAIN_MAX_S
                self._sock.settimeout(DRAIN_POLL_S)
            if drain_until is not None and now >= drain_until:
                break
            if next_flush is not None and now >= next_flush:
                writer.flush()
                stats.flushes += 1
                next_flush = now + self.flush_interval_s
            try:
                size, receive_ns, source = reader.read(buffer)
            except TimeoutError:
                if drain_until is not None:
                    break
                continue
            except OSError:
                if self._stop.is_set():
                    break
                raise
            stats.datagrams += 1
            source = tuple(source[:2])
            if sender is not None and source != sender:
                self._count_foreign(source)
                continue
            try:
                packet = decode_packet(bytes(buffer[:size]))
            except MalformedPacket as error:
                stats.malformed[error.reason] += 1
                continue
            if sender is None:
                sender = source
                stats.sender = sender_label(source)
            if not isinstance(packet, DataPacket):
                stats.hellos += 1
                if names is not None and packet.names != names:
                    stats.renamed += 1  # one stream, one set of names: the first HELLO's
                    continue
                names = packet.names
                stats.names = names
                while unnamed:
                    self._write(writer, *unnamed.popleft(), names)
                continue
            if names is None:
                if self.max_unnamed == 0:
                    stats.unnamed_dropped += 1
                    continue
                if len(unnamed) >= self.max_unnamed:
                    unnamed.popleft()
                    stats.unnamed_dropped += 1
                unnamed.append((packet, receive_ns))
                continue
            self._write(writer, packet, receive_ns, names)
        stats.unnamed_dropped += len(unnamed)

    def _count_foreign(self, source: tuple) -> None:
        stats = self.stats
        stats.foreign += 1
        label = sender_label(source)
        if len(stats.foreign_senders) < MAX_FOREIGN_LISTED and label not in stats.foreign_senders:
            stats.foreign_senders.append(label)

    def _write(self, writer: LogWriter, packet: DataPacket, receive_ns: int,
               names: tuple[str, ...]) -> None:
        stats = self.stats
        if packet.values.size != len(names):
            stats.malformed["channels"] += 1
            return
        if self._template is None or self._template.names != names:
            self._template = PacketTemplate(names)
        writer.write_serialized(self.topic, PACKET, self._template.serialize(
            packet.seq, packet.send_ns, receive_ns, packet.values), receive_ns)
        stats.recorded += 1
        if stats.first_receive_ns is None:
            stats.first_receive_ns = receive_ns
        stats.last_receive_ns = receive_ns

