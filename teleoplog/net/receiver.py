"""The robot's receiving side: forward-delay measurement (S8), re-ordering and counts.

Packets are pushed as they are (or will be) received; each 100 Hz tick calls
``poll(now_ns)``, which hands over every packet arrived since the previous tick,
sorted by the operator's time stamp, with its measured forward delay

    tau_f = clock_robot(t_receive) - timestamp_operator                       (S8)

(the robot's clock may be offset, drift and be noisy: :class:`ClockError`), and the
latest observation (the newest time stamp received so far). A packet older than the
latest observation handed over at an earlier tick is *late*: it is still returned
(``late`` = True; the predictor may condition on it, Appendix III-C) but never becomes
the latest. Duplicates (a sequence number already seen) are counted and dropped.

Times ``arrive_ns`` and ``now_ns`` are in the replay's (true) time base; only the
measured tau_f goes through the robot's clock.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.channel import Deliveries
from teleoplog.net.clock import ClockError


@dataclass(frozen=True)
class Observation:
    """One received operator sample and its measured forward delay (S8)."""

    seq: int
    send_ns: int
    receive_ns: int   # robot clock at reception
    tau_f_ns: int     # receive_ns - send_ns (S8)
    values: np.ndarray


@dataclass(frozen=True)
class Observations:
    """What one tick hands over: the new packets sorted by send stamp, and the latest one."""

    names: tuple[str, ...]
    seq: np.ndarray        # int64 [k]
    send_ns: np.ndarray    # int64 [k], operator time stamps, increasing
    arrive_ns: np.ndarray  # int64 [k], true arrival times
    receive_ns: np.ndarray  # int64 [k], robot clock at arrival
    tau_f_ns: np.ndarray   # int64 [k], S8
    values: np.ndarray     # float64 [k, C]
    late: np.ndarray       # bool [k], older than the latest handed over at an earlier tick
    latest: Observation | None

    def __len__(self) -> int:
        return int(self.seq.size)


@dataclass(frozen=True)
class ReceiverStats:
    """Counts since the receiver started (``lost`` from sequence-number gaps so far)."""

    received: int     # arrivals handed over or dropped as duplicates
    unique: int
    duplicates: int
    reordered: int    # arrived after a packet with a higher sequence number
    late: int         # older than the latest already handed over
    lost: int         # sequence numbers missing between the first and the highest seen
    pending: int      # pushed, not yet arrived at the last poll

    @property
    def loss_rate(self) -> float:
        """lost / (lost + unique): the fraction of the expected packets still missing."""
        expected = self.lost + self.unique
        return 0.0 if expected == 0 else self.lost / expected


class Receiver:
    """Re-orders arriving packets by time stamp, measures tau_f (S8), counts anomalies.

    ``first_seq`` is the sequence number the stream starts at (gaps before the first
    packet received count as lost); None counts from the first sequence number seen.
    Sequence numbers are plain integers (no uint32 wrap-around: 497 days at 100 Hz).
    """

    def __init__(self, names: Sequence[str], clock: ClockError | None = None,
                 rng: np.random.Generator | None = None, first_seq: int | None = 0) -> None:
        self.names = tuple(names)
        self.clock = clock or ClockError()
        if self.clock.noise_std_ns and rng is None:
            raise ConfigError("receiver: a noisy clock needs a random generator")
        self._rng = rng
        self._first_seq = first_seq
        self._pending: list[tuple[int, int, int, int, int, np.ndarray]] = []
        self._order = 0
        self._seen: set[int] = set()
        self._min_seq: int | None = None
        self._max_seq: int | None = None
        self._latest: Observation | None = None
        self._received = self._duplicates = self._reordered = self._late = 0
        self._in_range = 0

    # -- input ---------------------------------------------------------------------
    def push_many(self, seq: np.ndarray, send_ns: np.ndarray, arrive_ns: np.ndarray,
                  values: np.ndarray) -> None:
        """Packets (in any order) that arrive at the true times ``arrive_ns``."""
        seq = np.asarray(seq, dtype=np.int64)
        send_ns = np.asarray(send_ns, dtype=np.int64)
        arrive_ns = np.asarray(arrive_ns, dtype=np.int64)
        # A private, read-only copy: poll hands out its rows (views), which neither the
        # caller reusing its array nor a consumer can then change.
        values = np.array(values, dtype=np.float64, ndmin=2)
        values.flags.writeable = False
        if not (seq.shape == send_ns.shape == arrive_ns.shape == values.shape[:1]):
            raise ConfigError("receiver: seq, send_ns, arrive_ns and values disagree in length")
        if values.shape[1] != len(self.names):
            raise ConfigError(f"receiver: packets have {values.shape[1]} values, "
                              f"{len(self.names)} channel names")
        receive_ns = self.clock.read(arrive_ns, self._rng)
        for k in range(seq.size):
            heapq.heappush(self._pending, (int(arrive_ns[k]), self._order, int(seq[k]),
                                           int(send_ns[k]), int(receive_ns[k]), values[k]))
            self._order += 1

    def push(self, seq: int, send_ns: int, arrive_ns: int, values: np.ndarray) -> None:
        """One packet arriving at true time ``arrive_ns``."""
        self.push_many(np.array([seq]), np.array([send_ns]), np.array([arrive_ns]),
                       np.asarray(values, dtype=np.float64)[None, :])

    def feed(self, deliveries: Deliveries, values: np.ndarray, first_seq: int = 0) -> None:
        """Everything a :class:`ForwardChannel` delivers; ``values[k]`` is sent packet k."""
        self.push_many(first_seq + deliveries.index, deliveries.send_ns, deliveries.arrive_ns,
                       np.asarray(values)[deliveries.index])

    # -- per tick ------------------------------------------------------------------
    def _arrivals(self, now_ns: int) -> list[tuple[int, int, int, int, int, np.ndarray, bool]]:
        """Unique packets arrived up to ``now_ns``, sorted by send stamp, with their late flag:
        (arrive, order, seq, send, receive, values, late); updates the counts and latest."""
        pending = self._pending
        if not pending or pending[0][0] > now_ns:
            return []
        fresh = []
        seen = self._seen
        while pending and pending[0][0] <= now_ns:
            item = heapq.heappop(pending)
            seq = item[2]
            self._received += 1
            if seq in seen:
                self._duplicates += 1
                continue
            seen.add(seq)
            if self._max_seq is not None and seq < self._max_seq:
                self._reordered += 1
            self._max_seq = seq if self._max_seq is None else max(self._max_seq, seq)
            self._min_seq = seq if self._min_seq is None else min(self._min_seq, seq)
            if self._first_seq is None or seq >= self._first_seq:
                self._in_range += 1
            fresh.append(item)
        fresh.sort(key=lambda item: (item[3], item[2]))
        previous = self._latest
        latest_send = previous.send_ns if previous is not None else None
        marked = [(*item, latest_send is not None and item[3] < latest_send) for item in fresh]
        self._late += sum(1 for item in marked if item[6])
        if marked and (previous is None or marked[-1][3] > previous.send_ns):
            _, _, seq, send, receive, values, _ = marked[-1]
            self._latest = Observation(seq, send, receive, receive - send, values)
        return marked

    def poll(self, now_ns: int) -> Observations:
        """Hand over what arrived up to ``now_ns`` (inclusive), sorted by send stamp."""
        fresh = self._arrivals(now_ns)
        seq = np.array([f[2] for f in fresh], dtype=np.int64)
        send = np.array([f[3] for f in fresh], dtype=np.int64)
        arrive = np.array([f[0] for f in fresh], dtype=np.int64)
        receive = np.array([f[4] for f in fresh], dtype=np.int64)
        values = (np.stack([f[5] for f in fresh]) if fresh
                  else np.zeros((0, len(self.names))))
        late = np.array([f[6] for f in fresh], dtype=bool)
        return Observations(self.names, seq, send, arrive, receive, receive - send, values,
                            late, self._latest)

    def poll_list(self, now_ns: int) -> list[Observation]:
        """:meth:`poll` as a list of observations (no arrays: the replay loop's fast path)."""
        return [Observation(seq, send, receive, receive - send, values)
                for _, _, seq, send, receive, values, _ in self._arrivals(now_ns)]

    @property
    def latest(self) -> Observation | None:
        """The newest (by time stamp) observation handed over so far."""
        return self._latest

    def stats(self) -> ReceiverStats:
        """The counts so far."""
        first = self._min_seq if self._first_seq is None else self._first_seq
        lost = 0
        if self._max_seq is not None and first is not None and self._max_seq >= first:
            lost = (self._max_seq - first + 1) - self._in_range
        return ReceiverStats(received=self._received, unique=len(self._seen),
                             duplicates=self._duplicates, reordered=self._reordered,
                             late=self._late, lost=lost, pending=len(self._pending))
