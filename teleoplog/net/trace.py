"""Trace-driven delay: replay recorded per-packet delays (and losses), packet by packet.

Two kinds of trace:

- **by index** (a CSV of delays without a ``seq`` column): the list d_0, d_1, ... of
  consecutive packets; packet k gets d_k. When the packets outnumber the trace,
  ``exhausted="cycle"`` (default) starts again at d_0 (packet k gets d_{k mod n}) and
  warns (:class:`TraceWarning`), ``exhausted="error"`` raises :class:`ConfigError`,
  ``exhausted="lost"`` drops the packets past its end.
- **by sequence number** (a log recorded by ``teleoplog record udp``, a replay's
  ``/robot/received``, or a CSV with a ``seq`` column): packet k is the recorded packet
  of sequence number ``first_seq + k`` (the streamer numbers packet k as k). It gets that
  packet's delay (receive - send; its first arrival when it arrived several times);
  a sequence number the trace does not hold was **lost** on the recorded link and is lost
  in the replay too (:meth:`TraceDelay.recorded_losses`); later arrivals of a packet are
  replayed as duplicates (:meth:`TraceDelay.recorded_copies`). Packets after the last
  (or before the first) recorded one: ``exhausted="lost"`` (default: the robot received
  nothing there, so nothing is received in the replay either; :class:`TraceWarning` says
  how many) or ``"error"``. A trace that records sequence numbers the replayed stream
  does not have, or other values than it (:meth:`TraceDelay.check_stream`), is the trace
  of another stream: :class:`ConfigError`.

CSV layouts accepted (``#`` starts a comment line):
- one number a line, no header: delays in ``unit`` (default seconds);
- a header with a column ``delay``, ``delay_s``, ``delay_ms``, ``delay_us`` or ``delay_ns``
  (the suffix gives the unit unless ``unit`` is given);
- a header with ``send_ns`` and ``receive_ns`` (or ``arrive_ns``) columns: d = difference;
- with a header, an optional ``seq`` column makes it a trace by sequence number.
"""

from __future__ import annotations

import csv
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.delay import DelayModel
from teleoplog.net.spec import Spec, parse_int

EXHAUSTED_POLICIES = ("cycle", "error", "lost")
UNIT_SCALE_NS = {"s": 1e9, "ms": 1e6, "us": 1e3, "ns": 1.0}
VALUE_TOLERANCE = 1e-9
"""Recorded values travel as float64 and must equal the stream's (the same stream)."""


class TraceWarning(UserWarning):
    """A trace does not cover every packet of a transmission (it repeats, or they are lost)."""


@dataclass(frozen=True)
class RecordedTrace:
    """What a trace file holds: per entry a delay, and maybe its sequence number and values."""

    delays_ns: np.ndarray
    seq: np.ndarray | None = None
    values: np.ndarray | None = None
    names: tuple[str, ...] = ()


def _column_unit(name: str) -> str | None:
    for unit in UNIT_SCALE_NS:
        if name == f"delay_{unit}":
            return unit
    return "s" if name == "delay" else None


def read_trace_csv(path: str | Path, unit: str | None = None) -> RecordedTrace:
    """The delays (int64 ns) of a CSV trace, and its ``seq`` column if it has one."""
    path = Path(path)
    if unit is not None and unit not in UNIT_SCALE_NS:
        raise ConfigError(f"trace: unknown unit {unit!r} (expected s, ms, us or ns)")
    try:
        text = path.read_text()
    except OSError as error:
        raise ConfigError(f"trace: cannot read {path}: {error.strerror}") from None
    rows = [row for row in csv.reader(line for line in text.splitlines()
                                      if line.strip() and not line.lstrip().startswith("#"))]
    if not rows:
        raise ConfigError(f"trace: {path} holds no delays")
    header = [cell.strip().lower() for cell in rows[0]]
    try:
        float(header[0])
        has_header = False
    except ValueError:
        has_header = True
    body = rows[1:] if has_header else rows
    first_row = 2 if has_header else 1  # the rows' numbers as a reader counts them

    def column(index: int, convert=float, what: str = "a number") -> np.ndarray:
        cells = []
        for number, row in enumerate(body, start=first_row):
            try:
                cells.append(convert(row[index]))
            except (ValueError, IndexError):
                cell = row[index] if index < len(row) else ""
                raise ConfigError(f"trace: {path}, row {number}: {cell.strip()!r} is not "
                                  f"{what}") from None
        return np.array(cells)

    seq = None
    if not has_header:
        delays = column(0) * UNIT_SCALE_NS[unit or "s"]
    elif "send_ns" in header and ("receive_ns" in header or "arrive_ns" in header):
        receive = "receive_ns" if "receive_ns" in header else "arrive_ns"
        delays = column(header.index(receive)) - column(header.index("send_ns"))
    else:
        columns = [(i, _column_unit(name)) for i, name in enumerate(header)]
        columns = [(i, u) for i, u in columns if u is not None]
        if not columns:
            raise ConfigError(f"trace: {path} has no delay column (delay, delay_s, "
                              "delay_ms, delay_us, delay_ns, or send_ns + receive_ns)")
        index, column_unit = columns[0]
        delays = column(index) * UNIT_SCALE_NS[unit or column_unit]
    if has_header and "seq" in header:
        seq = column(header.index("seq"), _sequence_number,
                     "a sequence number (a whole number >= 0)").astype(np.int64)
    return RecordedTrace(validate_delays(delays, str(path)), seq)


def _sequence_number(cell: str) -> int:
    value = float(cell)
    if not (np.isfinite(value) and value == int(value) and value >= 0):
        raise ValueError(cell)
    return int(value)


def read_delay_csv(path: str | Path, unit: str | None = None) -> np.ndarray:
    """The delays (int64 ns) of a CSV trace, in file order; see the module docstring."""
    return read_trace_csv(path, unit).delays_ns


def validate_delays(delays_ns: np.ndarray, source: str) -> np.ndarray:
    """Check a trace (finite, >= 0, not empty) and return it as int64 ns."""
    delays_ns = np.asarray(delays_ns, dtype=np.float64)
    if delays_ns.size == 0:
        raise ConfigError(f"trace: {source} holds no delays")
    if not np.all(np.isfinite(delays_ns)):
        raise ConfigError(f"trace: {source} holds a delay that is not a finite number")
    if np.any(delays_ns < 0):
        k = int(np.argmax(delays_ns < 0))
        raise ConfigError(f"trace: {source} holds a negative delay (entry {k})")
    return np.rint(delays_ns).astype(np.int64)


def read_trace_log(path: str | Path, topic: str | None = None) -> RecordedTrace:
    """The packets of a recorded log: seq, delay (receive - send), values, in log order."""
    from teleoplog.net.logs import read_packets  # the log layer, only when a log is asked for

    table = read_packets(path, topic)
    delays = np.asarray(table.receive_ns, dtype=np.int64) - np.asarray(table.send_ns)
    return RecordedTrace(validate_delays(delays, f"{path}"), np.asarray(table.seq, np.int64),
                         np.asarray(table.values, dtype=np.float64), tuple(table.names))


def read_delay_log(path: str | Path, topic: str | None = None) -> np.ndarray:
    """The delays (receive - send, int64 ns) of a recorded log's packets, in sequence order."""
    trace = read_trace_log(path, topic)
    return trace.delays_ns[np.argsort(trace.seq, kind="stable")]


def _same_values(recorded: np.ndarray, streamed: np.ndarray) -> np.ndarray:
    """Where recorded values equal the stream's (float64 both ways: to VALUE_TOLERANCE)."""
    return np.abs(recorded - streamed) <= VALUE_TOLERANCE * np.maximum(1.0, np.abs(streamed))


def _ranges(packets: np.ndarray) -> str:
    """``0-2, 900-919`` for sorted packet indices."""
    breaks = np.flatnonzero(np.diff(packets) != 1)
    starts = np.r_[packets[0], packets[breaks + 1]]
    ends = np.r_[packets[breaks], packets[-1]]
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in zip(starts, ends, strict=True))


@dataclass(frozen=True)
class _ByPacket:
    """A trace by sequence number laid on ``n`` packets."""

    delays_ns: np.ndarray     # [n], the first arrival's delay (nominal where not received)
    received: np.ndarray      # [n] bool
    copy_index: np.ndarray    # packets that arrived again
    copy_delay_ns: np.ndarray


@dataclass(frozen=True, eq=False)
class TraceDelay(DelayModel):
    """Recorded delays: packet k gets d_k (by index) or the delay of seq first_seq + k."""

    delays_ns: np.ndarray
    exhausted: str | None = None
    """cycle, error or lost; None: cycle by index, lost by sequence number."""
    source: str = field(default="<array>")
    source_spec: dict[str, str] = field(default_factory=dict)
    seq: np.ndarray | None = None
    """Per entry, its sequence number (None: a trace by index)."""
    first_seq: int = 0
    values: np.ndarray | None = field(default=None, repr=False)
    """Per entry, the values the recorded packet carried (for :meth:`check_stream`)."""
    names: tuple[str, ...] = ()
    kind: ClassVar[str] = "trace"

    def __post_init__(self) -> None:
        object.__setattr__(self, "delays_ns", validate_delays(self.delays_ns, self.source))
        self.delays_ns.setflags(write=False)
        if self.exhausted is None:
            object.__setattr__(self, "exhausted", "cycle" if self.seq is None else "lost")
        if self.exhausted not in EXHAUSTED_POLICIES:
            raise ConfigError(f"trace: exhausted must be cycle, error or lost, "
                              f"got {self.exhausted!r}")
        if self.seq is not None:
            seq = np.asarray(self.seq, dtype=np.int64)
            if seq.shape != self.delays_ns.shape:
                raise ConfigError(f"trace: {self.source} has {seq.size} sequence numbers "
                                  f"for {self.delays_ns.size} delays")
            seq.setflags(write=False)
            object.__setattr__(self, "seq", seq)
            if self.exhausted == "cycle":
                raise ConfigError(f"trace: {self.source} maps packets by sequence number; "
                                  "exhausted=cycle is for a trace of delays without seq "
                                  "(use lost or error)")

    @property
    def by_sequence(self) -> bool:
        """True when packets are matched to the trace by sequence number."""
        return self.seq is not None

    @property
    def nominal_ns(self) -> int:
        """The median of the trace (robust to its heavy tail)."""
        return int(np.median(self.delays_ns))

    def _by_packet(self, n: int, warn: bool = False) -> _ByPacket:
        """The trace by sequence number on packets 0..n-1 (checks that it is this stream's);
        laid out once per ``n``: one transmission asks for its delays, losses and copies."""
        cached = self.__dict__.get("_by_packet_cache")
        if cached is not None and cached[0] == n and not warn:
            return cached[1]
        layout = self._lay_on_packets(n, warn)
        for array in (layout.delays_ns, layout.received, layout.copy_index,
                      layout.copy_delay_ns):
            array.setflags(write=False)  # shared by the callers
        object.__setattr__(self, "_by_packet_cache", (n, layout))
        return layout

    def _lay_on_packets(self, n: int, warn: bool) -> _ByPacket:
        packet = self.seq - self.first_seq
        if packet.min() < 0 or packet.max() >= n:
            raise ConfigError(
                f"trace: {self.source} records packets seq {int(self.seq.min())}-"
                f"{int(self.seq.max())} but the replayed stream has {n} (seq "
                f"{self.first_seq}-{self.first_seq + n - 1}): it is the trace of another "
                "stream (a CSV of delays without seq applies to any stream)")
        order = np.lexsort((self.delays_ns, packet))
        packet, delay = packet[order], self.delays_ns[order]
        first = np.r_[True, packet[1:] != packet[:-1]]
        delays = np.full(n, self.nominal_ns, dtype=np.int64)
        delays[packet[first]] = delay[first]
        received = np.zeros(n, dtype=bool)
        received[packet[first]] = True
        lo, hi = int(packet[0]), int(packet[-1])
        outside = np.r_[np.arange(0, lo), np.arange(hi + 1, n)].astype(np.int64)
        if outside.size and self.exhausted == "error":
            raise ConfigError(f"trace: {self.source} has no record of packets "
                              f"{_ranges(outside)} of {n} (use exhausted=lost to lose them)")
        if outside.size and warn:
            warnings.warn(f"trace {self.source} records packets seq {lo + self.first_seq}-"
                          f"{hi + self.first_seq}: the stream's packets {_ranges(outside)} "
                          f"({outside.size} of {n}) have no record and are lost",
                          TraceWarning, stacklevel=4)
        return _ByPacket(delays, received, packet[~first].astype(np.int64),
                         delay[~first].astype(np.int64))

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """The delays of packets 0..n-1 (deterministic: ``rng`` is not used)."""
        if n == 0:
            return np.zeros(0, dtype=np.int64)
        if self.by_sequence:
            return self._by_packet(n, warn=True).delays_ns
        size = self.delays_ns.size
        if n > size:
            if self.exhausted == "error":
                raise ConfigError(f"trace: {self.source} holds {size} delays, {n} packets "
                                  "need them (use exhausted=cycle to replay it again)")
            if self.exhausted == "cycle":
                warnings.warn(f"trace {self.source} holds {size} delays for {n} packets: "
                              f"packets {size}-{n - 1} reuse its delays from the start",
                              TraceWarning, stacklevel=3)
            else:
                warnings.warn(f"trace {self.source} holds {size} delays for {n} packets: "
                              f"packets {size}-{n - 1} are lost", TraceWarning, stacklevel=3)
        return self.delays_ns[np.arange(n) % size].astype(np.int64)

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self.sample(n, rng).astype(np.float64)

    def recorded_losses(self, n: int) -> np.ndarray:
        """The packets the recorded link lost (or that the trace does not reach)."""
        if self.by_sequence:
            return ~self._by_packet(n).received
        lost = np.zeros(n, dtype=bool)
        if self.exhausted == "lost":
            lost[self.delays_ns.size:] = True
        return lost

    def recorded_copies(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The later arrivals of packets the recorded link duplicated: (packet, delay)."""
        if not self.by_sequence:
            return super().recorded_copies(n)
        by_packet = self._by_packet(n)
        return by_packet.copy_index, by_packet.copy_delay_ns

    def check_stream(self, values: np.ndarray, names: tuple[str, ...] | list[str]) -> None:
        """Refuse a trace recorded from another stream: its packets carry other values.

        ``values[k]`` is what packet k carries on ``names``; channels the trace did not
        record are not compared (nothing is checked without a common channel).
        """
        if not self.by_sequence or self.values is None or not self.names:
            return
        common = [name for name in names if name in self.names]
        if not common:
            return
        values = np.asarray(values, dtype=np.float64)
        packet = self.seq - self.first_seq
        inside = (packet >= 0) & (packet < len(values))
        mine = self.values[inside][:, [self.names.index(c) for c in common]]
        theirs = values[packet[inside]][:, [list(names).index(c) for c in common]]
        differ = ~_same_values(mine, theirs)
        if differ.any():
            row, column = (int(v[0]) for v in np.nonzero(differ))
            seq = int(self.seq[inside][row])
            raise ConfigError(f"trace: {self.source} is the trace of another stream: its "
                              f"packet seq {seq} carries {common[column]} = "
                              f"{mine[row, column]:.6g}, the stream's packet has "
                              f"{theirs[row, column]:.6g}"
                              + self._alignment_hint(values, names, common))

    def _alignment_hint(self, values: np.ndarray, names: Sequence[str],
                        common: list[str]) -> str:
        """Why a trace of this very stream may not line up with it, if it is one of the
        two known cases: the recording started late, or the stream was imported from it."""
        mine_at = {int(k): row for k, row in zip(self.seq.tolist(), self.values, strict=True)}
        order = sorted(mine_at)
        columns = [self.names.index(c) for c in common]
        theirs = values[:, [list(names).index(c) for c in common]]
        received = np.array([mine_at[k][columns] for k in order])
        contiguous = order[-1] - order[0] + 1 == len(order)
        if (order[0] != self.first_seq and contiguous
                and _same_values(received[:1], theirs[:1]).all()):
            return (f"; the recording starts at seq {order[0]}: give --forward-delay "
                    f"trace:log={self.source},first_seq={order[0]}")
        if len(received) == len(theirs) and _same_values(received, theirs).all():
            return ("; it is this recording's own stream imported without its lost packets "
                    "(`import received`): replay the log that was streamed instead")
        return ""

    def params(self) -> dict[str, Any]:  # noqa: D102
        first = {"first_seq": self.first_seq} if self.first_seq else {}
        return {**self.source_spec, **first, "exhausted": self.exhausted}

    @classmethod
    def from_csv(cls, path: str | Path, unit: str | None = None,
                 exhausted: str | None = None, first_seq: int = 0) -> TraceDelay:
        """A trace from a CSV file of delays (by sequence number if it has a seq column)."""
        spec = {"file": str(path), **({"unit": unit} if unit else {})}
        trace = read_trace_csv(path, unit)
        return cls(trace.delays_ns, exhausted, str(path), spec, trace.seq, first_seq)

    @classmethod
    def from_log(cls, path: str | Path, topic: str | None = None,
                 exhausted: str | None = None, first_seq: int = 0) -> TraceDelay:
        """A trace from the packets recorded in an MCAP log (``teleoplog record udp``)."""
        spec = {"log": str(path), **({"topic": topic} if topic else {})}
        trace = read_trace_log(path, topic)
        return cls(trace.delays_ns, exhausted, str(path), spec, trace.seq, first_seq,
                   trace.values, trace.names)

    @classmethod
    def from_spec(cls, spec: Spec) -> TraceDelay:
        """``trace:file=PATH[,unit=s|ms|us|ns]`` or ``trace:log=PATH[,topic=T]``,
        plus ``exhausted=cycle|error|lost`` and ``first_seq=N``."""
        p = spec.take({"file", "log", "unit", "topic", "exhausted", "first_seq"})
        exhausted = str(p["exhausted"]).lower() if "exhausted" in p else None
        first_seq = parse_int(p.get("first_seq", 0), "trace: first_seq", low=0)
        if ("file" in p) == ("log" in p):
            raise ConfigError(f"trace: give exactly one of file= or log= ({spec.text!r})")
        if "file" in p:
            if "topic" in p:
                raise ConfigError("trace: topic= is for log=, not file=")
            unit = str(p["unit"]).lower() if "unit" in p else None
            return cls.from_csv(str(p["file"]), unit, exhausted, first_seq)
        if "unit" in p:
            raise ConfigError("trace: unit= is for file=, not log= (logs are in ns)")
        return cls.from_log(str(p["log"]), p.get("topic"), exhausted, first_seq)
