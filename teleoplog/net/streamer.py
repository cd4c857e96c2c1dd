"""Send an operator stream over UDP in real time, optionally through a delay model.

The stream (stamps, values[T, C], channel names) is resampled at ``rate_hz`` (100 Hz,
the paper's reception rate; the latest sample at or before each tick, zero-order hold)
and tick k becomes DATA packet k, stamped with the operator's wall clock (``time.time_ns``,
CLOCK_REALTIME) at that tick: the time stamp of S8. With a :class:`ForwardChannel` the
packet is held back by its own delay before ``sendto`` (so later packets may overtake it)
or never sent when the loss model drops it; a duplicated packet is sent twice.

The channel names travel in HELLO packets (:mod:`teleoplog.net.wire`): one before the
first DATA packet, then one every ``hello_interval_s``, never delayed or lost, so a
recorder started late still learns them within that interval.

``speed`` > 1 plays the stream faster than real time (the ticks, not the network
delays, are compressed): for tests and quick looks.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.address import check_destination, udp_socket
from teleoplog.net.channel import Deliveries, ForwardChannel
from teleoplog.net.defaults import DEFAULT_HELLO_INTERVAL_S
from teleoplog.net.wire import FLAG_DELAYED, encode_data, encode_hello
from teleoplog.timebase import NS_PER_S, TICK_RATE_HZ, check_tick_span

START_LEAD_NS = 20_000_000
"""The first tick is this far in the future, so that the HELLO and setup come first."""


@dataclass(frozen=True)
class StreamReport:
    """What a stream sent."""

    ticks: int          # DATA packets produced (sequence numbers 0 .. ticks - 1 + start)
    sent: int           # DATA datagrams sent, duplicates included
    dropped: int        # packets the loss model dropped (never sent)
    duplicated: int     # extra copies sent
    hellos: int
    bytes_sent: int
    dropped_seq: np.ndarray
    late_ns: int        # how far behind schedule the worst send was
    interrupted: bool


def resample_indices(stamps_ns: np.ndarray, rate_hz: float) -> np.ndarray:
    """For each tick at ``rate_hz`` over the stream, the index of the latest sample by then."""
    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    if stamps_ns.size == 0:
        raise ConfigError("the stream is empty")
    if np.any(np.diff(stamps_ns) < 0):
        raise ConfigError("the stream's stamps are not in order")
    period = NS_PER_S / rate_hz
    check_tick_span(int(stamps_ns[0]), int(stamps_ns[-1]), max(1, int(period)), "the stream")
    n_ticks = int((stamps_ns[-1] - stamps_ns[0]) // period) + 1
    ticks = stamps_ns[0] + np.rint(np.arange(n_ticks) * period).astype(np.int64)
    return np.searchsorted(stamps_ns, ticks, side="right") - 1


def check_stream_options(rate_hz: float, speed: float, hello_interval_s: float) -> None:
    """The rate, speed and HELLO interval of a stream: positive finite numbers."""
    for name, value in (("rate", rate_hz), ("speed", speed), ("hello interval", hello_interval_s)):
        if not (np.isfinite(value) and value > 0):
            raise ConfigError(f"the {name} must be a positive number, got {value}")


def stream_log(
    stamps_ns: np.ndarray,
    values: np.ndarray,
    names: Sequence[str],
    address: tuple[str, int],
    *,
    channel: ForwardChannel | None = None,
    rng: np.random.Generator | None = None,
    rate_hz: float = TICK_RATE_HZ,
    speed: float = 1.0,
    hello_interval_s: float = DEFAULT_HELLO_INTERVAL_S,
    start_seq: int = 0,
    stop: threading.Event | None = None,
    clock: Callable[[], int] = time.time_ns,
    allow_remote: bool = False,
) -> StreamReport:
    """Send the stream to ``address`` as UDP datagrams, in real time (see module docstring).

    Only to loopback unless ``allow_remote``; never to a multicast or broadcast address
    (:func:`teleoplog.net.address.check_destination`, checked before anything else)."""
    check_destination(address[0], allow_remote=allow_remote)
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 2 or values.shape[1] != len(names):
        raise ConfigError(f"values of shape {values.shape} do not match {len(names)} names")
    check_stream_options(rate_hz, speed, hello_interval_s)
    if not np.isfinite(values).all():  # refused before the first datagram, not half-way
        row = int(np.flatnonzero(~np.isfinite(values).all(axis=1))[0])
        raise ConfigError(f"sample {row} holds a value that is not finite; nothing was sent")
    if channel is not None and rng is None:
        raise ConfigError("a delay model needs a seeded random generator")
    encode_hello(start_seq, 0, names)  # fail early when the names cannot be sent
    rows = resample_indices(stamps_ns, rate_hz)
    n = rows.size
    period_ns = NS_PER_S / (rate_hz * speed)
    nominal = np.rint(np.arange(n) * period_ns).astype(np.int64)  # relative send stamps
    if channel is None:
        deliveries = ForwardChannel.ideal().transmit(nominal, np.random.default_rng(0))
    else:
        deliveries = channel.transmit(nominal, rng)
    flags = FLAG_DELAYED if channel is not None else 0
    hello_every = int(round(hello_interval_s * NS_PER_S))
    span = int(deliveries.arrive_ns.max()) if len(deliveries) else 0
    check_tick_span(0, span, max(1, min(hello_every, int(period_ns))), "the stream")
    hello_times = np.arange(-1, span + 1, hello_every, dtype=np.int64)
    hello_times[0] = -1  # the first HELLO precedes DATA packet 0
    events = _events(deliveries, hello_times)

    sock = udp_socket(address[0])
    sent = hellos = sent_bytes = 0
    late = 0
    interrupted = False
    start = clock() + START_LEAD_NS
    try:
        for when, kind, k in events:
            if stop is not None and stop.is_set():
                interrupted = True
                break
            wait = start + when - clock()
            if wait > 0:
                time.sleep(wait / NS_PER_S)
            late = max(late, clock() - (start + when))
            if kind == 0:
                next_seq = int(np.searchsorted(nominal, when, side="right"))
                datagram = encode_hello(start_seq + next_seq, clock(), names)
                hellos += 1
            else:
                datagram = encode_data(start_seq + k, start + int(nominal[k]),
                                       values[rows[k]], flags)
                sent += 1
            sent_bytes += _send(sock, datagram, address)
    finally:
        sock.close()
    return StreamReport(ticks=n, sent=sent, dropped=deliveries.n_lost,
                        duplicated=deliveries.n_duplicates, hellos=hellos, bytes_sent=sent_bytes,
                        dropped_seq=start_seq + deliveries.lost, late_ns=int(late),
                        interrupted=interrupted)


def _events(deliveries: Deliveries, hello_times: np.ndarray) -> list[tuple[int, int, int]]:
    """(relative time, 0 = HELLO / 1 = DATA, packet index), in time order, HELLO first on ties."""
    hello = [(int(t), 0, -1) for t in hello_times]
    data = [(int(t), 1, int(k)) for t, k in zip(deliveries.arrive_ns, deliveries.index,
                                                strict=True)]
    return sorted(hello + data)


def _send(sock: socket.socket, datagram: bytes, address: tuple[str, int]) -> int:
    try:
        return sock.sendto(datagram, address)
    except OSError as error:
        raise ConfigError(f"cannot send to {address[0]}:{address[1]}: "
                          f"{error.strerror or error}") from None
