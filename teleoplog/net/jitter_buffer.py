"""The operator-side jitter buffer that makes the backward delay constant (S7, III-D).

A packet sent at s is played at s + D, where D = tau_b,D + d is the buffer's playout
delay (the deterministic backward delay plus the buffer length d). What arrives within
that deadline is held and played in time-stamp order (re-ordered); what arrives after
it (or after a later packet was already played) is dropped. For a fixed buffer the
operator therefore sees the constant delay tau_b,D + d (S7), at the cost of the drops.

:class:`AdaptiveJitterBuffer` (beyond the paper, after the adaptive playout buffers
of video and voice streaming [27]) sets D to a high percentile of the delays of the
last packets, clipped to [tau_b,D + min_length, tau_b,D + max_length]; it exposes D
(``current_delay_ns()``) so that the robot can be told its backward delay (S9).

Both have the same interface: ``push`` a packet when it arrives, ``pop(now_ns)`` what
is due, or ``run(deliveries)`` offline over a whole transmission.
"""

from __future__ import annotations

import bisect
import heapq
from abc import ABC, abstractmethod
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.channel import Deliveries


@dataclass(frozen=True)
class Played:
    """A packet the buffer handed to the operator."""

    seq: int
    send_ns: int
    arrive_ns: int
    play_ns: int
    payload: Any = None


@dataclass(frozen=True)
class JitterBufferStats:
    """Counts since the buffer started."""

    received: int     # every arrival, duplicates included
    played: int
    late_drops: int   # arrived after their playout deadline (or after a later packet played)
    duplicates: int
    held: int         # waiting for their deadline

    @property
    def drop_rate(self) -> float:
        """late_drops / (unique packets received): the fraction the operator never sees."""
        unique = self.received - self.duplicates
        return 0.0 if unique == 0 else self.late_drops / unique


@dataclass(frozen=True)
class Playout:
    """The result of :meth:`JitterBuffer.run`: what the operator sees, in play order."""

    index: np.ndarray      # int64 packet index of the played packets (send order)
    send_ns: np.ndarray
    arrive_ns: np.ndarray
    play_ns: np.ndarray
    dropped: np.ndarray    # int64 indices of the packets dropped as late
    stats: JitterBufferStats

    @property
    def delay_ns(self) -> np.ndarray:
        """The backward delay the operator experiences, play - send, per played packet."""
        return self.play_ns - self.send_ns

    @property
    def drop_rate(self) -> float:  # noqa: D102
        return self.stats.drop_rate


class JitterBuffer(ABC):
    """Hold packets until send + current_delay_ns(), play them in time-stamp order."""

    def __init__(self, base_delay_ns: int) -> None:
        if base_delay_ns < 0:
            raise ConfigError("jitter buffer: the base delay cannot be negative")
        self.base_delay_ns = int(base_delay_ns)
        self.reset()

    def reset(self) -> None:
        """Forget every packet and count."""
        self._held: list[tuple[int, int, int, int, Any]] = []
        self._seen: set[int] = set()
        self._last_played_send: int | None = None
        self._last_play_ns: int | None = None
        self._received = self._played = self._late = self._duplicates = 0

    @abstractmethod
    def current_delay_ns(self) -> int:
        """D, the playout delay a packet arriving now gets: tau_b,D + the buffer length."""

    def current_length_ns(self) -> int:
        """d, the buffer's length: D - tau_b,D."""
        return self.current_delay_ns() - self.base_delay_ns

    def _observe(self, delay_ns: int) -> None:  # noqa: B027 - a hook, empty by default
        """Learn from the delay of a unique arrival (adaptive buffers)."""

    def push(self, seq: int, send_ns: int, arrive_ns: int, payload: Any = None) -> bool:
        """A packet arrives; returns False when it is dropped (duplicate or late)."""
        self._received += 1
        if seq in self._seen:
            self._duplicates += 1
            return False
        self._seen.add(seq)
        deadline = send_ns + self.current_delay_ns()
        self._observe(arrive_ns - send_ns)
        passed = self._last_played_send is not None and send_ns <= self._last_played_send
        if arrive_ns > deadline or passed:
            self._late += 1
            return False
        heapq.heappush(self._held, (send_ns, seq, deadline, arrive_ns, payload))
        return True

    def pop(self, now_ns: int) -> list[Played]:
        """The packets due by ``now_ns``, in time-stamp order (play times never decrease)."""
        out: list[Played] = []
        while self._held and self._held[0][2] <= now_ns:
            send_ns, seq, deadline, arrive_ns, payload = heapq.heappop(self._held)
            play_ns = deadline if self._last_play_ns is None else max(deadline, self._last_play_ns)
            self._last_play_ns = play_ns
            self._last_played_send = send_ns
            self._played += 1
            out.append(Played(seq, send_ns, arrive_ns, play_ns, payload))
        return out

    def stats(self) -> JitterBufferStats:
        """The counts so far."""
        return JitterBufferStats(self._received, self._played, self._late, self._duplicates,
                                 len(self._held))

    def run(self, deliveries: Deliveries) -> Playout:
        """Offline: the whole transmission through a fresh buffer (packet index = seq)."""
        self.reset()
        played: list[Played] = []
        dropped: list[int] = []
        for seq, send, arrive in zip(deliveries.index.tolist(), deliveries.send_ns.tolist(),
                                     deliveries.arrive_ns.tolist(), strict=True):
            played.extend(self.pop(arrive))
            duplicate = seq in self._seen
            if not self.push(seq, send, arrive) and not duplicate:
                dropped.append(seq)
        played.extend(self.pop(np.iinfo(np.int64).max))

        def column(name: str) -> np.ndarray:
            return np.array([getattr(p, name) for p in played], dtype=np.int64)

        return Playout(column("seq"), column("send_ns"), column("arrive_ns"), column("play_ns"),
                       np.array(sorted(dropped), dtype=np.int64), self.stats())


class FixedJitterBuffer(JitterBuffer):
    """A buffer of fixed length d: the operator sees tau_b,D + d for every packet (S7)."""

    def __init__(self, length_ns: int, base_delay_ns: int = 0) -> None:
        if length_ns < 0:
            raise ConfigError("jitter buffer: the length cannot be negative")
        self.length_ns = int(length_ns)
        super().__init__(base_delay_ns)

    def current_delay_ns(self) -> int:  # noqa: D102
        return self.base_delay_ns + self.length_ns

    def run(self, deliveries: Deliveries) -> Playout:
        """Offline, vectorised: the same playout as the packet-by-packet
        :meth:`JitterBuffer.run` (which it falls back to for arrivals out of order or
        distinct packets sharing a send stamp).

        With a constant playout delay D the deadlines s + D are in send order, so a packet
        that arrives by its deadline finds no later packet played yet: the first copy of
        each packet is played at s + D if it arrives by then, and dropped otherwise.
        """
        seq, send, arrive = deliveries.index, deliveries.send_ns, deliveries.arrive_ns
        unique_seq, first = np.unique(seq, return_index=True)   # first copy of each packet
        first_send, first_arrive = send[first], arrive[first]
        if np.any(np.diff(arrive) < 0) or np.unique(first_send).size != first.size:
            return super().run(deliveries)
        delay = self.current_delay_ns()
        on_time = first_arrive <= first_send + delay
        order = np.argsort(first_send[on_time], kind="stable")
        played_seq = unique_seq[on_time][order].astype(np.int64)
        played_send = first_send[on_time][order].astype(np.int64)
        self.reset()
        self._seen = set(unique_seq.tolist())
        self._received, self._duplicates = int(seq.size), int(seq.size - first.size)
        self._played, self._late = int(played_seq.size), int(first.size - played_seq.size)
        if played_seq.size:
            self._last_played_send = int(played_send[-1])
            self._last_play_ns = int(played_send[-1]) + delay
        return Playout(played_seq, played_send,
                       first_arrive[on_time][order].astype(np.int64), played_send + delay,
                       np.sort(unique_seq[~on_time]).astype(np.int64), self.stats())


class AdaptiveJitterBuffer(JitterBuffer):
    """A buffer whose length follows a high percentile of the recent delays.

    D = clip(quantile_q(delays of the last ``window`` packets) + margin,
             base + min_length, base + max_length); ``initial_length`` until
    ``min_samples`` packets have arrived. Late packets count in the statistics too, so
    the buffer grows when it drops.
    """

    def __init__(self, base_delay_ns: int = 0, *, percentile: float = 95.0, window: int = 200,
                 min_length_ns: int = 0, max_length_ns: int = 2_000_000_000,
                 initial_length_ns: int = 0, margin_ns: int = 0, min_samples: int = 10) -> None:
        if not 0.0 < percentile <= 100.0:
            raise ConfigError(f"adaptive jitter buffer: percentile must be in (0, 100], "
                              f"got {percentile:g}")
        if window < 1 or min_samples < 1:
            raise ConfigError("adaptive jitter buffer: window and min_samples must be >= 1")
        if not 0 <= min_length_ns <= max_length_ns:
            raise ConfigError("adaptive jitter buffer: need 0 <= min_length <= max_length")
        if not min_length_ns <= initial_length_ns <= max_length_ns:
            raise ConfigError("adaptive jitter buffer: initial_length outside [min, max]")
        if margin_ns < 0:
            raise ConfigError("adaptive jitter buffer: margin cannot be negative")
        self.percentile = float(percentile)
        self.window = int(window)
        self.min_length_ns = int(min_length_ns)
        self.max_length_ns = int(max_length_ns)
        self.initial_length_ns = int(initial_length_ns)
        self.margin_ns = int(margin_ns)
        self.min_samples = int(min_samples)
        super().__init__(base_delay_ns)

    def reset(self) -> None:  # noqa: D102
        super().reset()
        self._delays: deque[int] = deque()
        self._sorted: list[int] = []
        self._current = self.base_delay_ns + self.initial_length_ns

    def _observe(self, delay_ns: int) -> None:
        self._delays.append(delay_ns)
        bisect.insort(self._sorted, delay_ns)
        if len(self._delays) > self.window:
            del self._sorted[bisect.bisect_left(self._sorted, self._delays.popleft())]
        if len(self._delays) >= self.min_samples:
            target = _percentile(self._sorted, self.percentile)
            length = target + self.margin_ns - self.base_delay_ns
            length = min(max(length, self.min_length_ns), self.max_length_ns)
            self._current = self.base_delay_ns + int(round(length))

    def current_delay_ns(self) -> int:  # noqa: D102
        return self._current


def _percentile(ordered: list[int], percentile: float) -> float:
    """numpy's default (linear) percentile of an already sorted list."""
    position = percentile / 100.0 * (len(ordered) - 1)
    low = int(position)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (position - low) * (ordered[high] - ordered[low])
