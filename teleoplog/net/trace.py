"""Trace-driven delay: replay recorded per-packet delays, packet by packet.

A trace is the list of one-way delays d_0, d_1, ... of consecutive packets, from
a CSV file or from the packets of a recorded log (d = receive - send, in sequence
order). Packet k of a transmission gets d_k. When the packets outnumber the trace,
``exhausted="cycle"`` (default) starts again at d_0 (packet k gets d_{k mod n}), and
``exhausted="error"`` raises :class:`ConfigError`. Losses of the recorded link are not
replayed: combine a trace with a loss model for that.

CSV layouts accepted (``#`` starts a comment line):
- one number a line, no header: delays in ``unit`` (default seconds);
- a header with a column ``delay``, ``delay_s``, ``delay_ms``, ``delay_us`` or ``delay_ns``
  (the suffix gives the unit unless ``unit`` is given);
- a header with ``send_ns`` and ``receive_ns`` (or ``arrive_ns``) columns: d = difference.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.delay import DelayModel
from teleoplog.net.spec import Spec

EXHAUSTED_POLICIES = ("cycle", "error")
UNIT_SCALE_NS = {"s": 1e9, "ms": 1e6, "us": 1e3, "ns": 1.0}


def _column_unit(name: str) -> str | None:
    for unit in UNIT_SCALE_NS:
        if name == f"delay_{unit}":
            return unit
    return "s" if name == "delay" else None


def read_delay_csv(path: str | Path, unit: str | None = None) -> np.ndarray:
    """The delays (int64 ns) of a CSV trace; see the module docstring for the layouts."""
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
    try:
        if not has_header:
            values = np.array([float(row[0]) for row in body])
            delays = values * UNIT_SCALE_NS[unit or "s"]
        elif "send_ns" in header and ("receive_ns" in header or "arrive_ns" in header):
            send = header.index("send_ns")
            recv = header.index("receive_ns" if "receive_ns" in header else "arrive_ns")
            delays = np.array([float(row[recv]) - float(row[send]) for row in body])
        else:
            columns = [(i, _column_unit(name)) for i, name in enumerate(header)]
            columns = [(i, u) for i, u in columns if u is not None]
            if not columns:
                raise ConfigError(f"trace: {path} has no delay column (delay, delay_s, "
                                  "delay_ms, delay_us, delay_ns, or send_ns + receive_ns)")
            column, column_unit = columns[0]
            delays = np.array([float(row[column]) for row in body])
            delays *= UNIT_SCALE_NS[unit or column_unit]
    except (ValueError, IndexError):
        raise ConfigError(f"trace: {path} has a row that is not a number") from None
    return validate_delays(delays, str(path))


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


def read_delay_log(path: str | Path, topic: str | None = None) -> np.ndarray:
    """The delays (receive - send, int64 ns) of a recorded log's packets, in sequence order."""
    from teleoplog.net.logs import read_packets  # the log layer, only when a log is asked for

    table = read_packets(path, topic)
    order = np.argsort(np.asarray(table.seq), kind="stable")
    delays = np.asarray(table.receive_ns, dtype=np.int64) - np.asarray(table.send_ns)
    return validate_delays(delays[order], f"{path}")


@dataclass(frozen=True, eq=False)
class TraceDelay(DelayModel):
    """Packet k gets the trace's delay d_k (cycling, or an error, past the end)."""

    delays_ns: np.ndarray
    exhausted: str = "cycle"
    source: str = field(default="<array>")
    source_spec: dict[str, str] = field(default_factory=dict)
    kind: ClassVar[str] = "trace"

    def __post_init__(self) -> None:
        object.__setattr__(self, "delays_ns", validate_delays(self.delays_ns, self.source))
        self.delays_ns.setflags(write=False)
        if self.exhausted not in EXHAUSTED_POLICIES:
            raise ConfigError(f"trace: exhausted must be cycle or error, got {self.exhausted!r}")

    @property
    def nominal_ns(self) -> int:
        """The median of the trace (robust to its heavy tail)."""
        return int(np.median(self.delays_ns))

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """The first ``n`` delays of the trace (deterministic: ``rng`` is not used)."""
        size = self.delays_ns.size
        if n > size and self.exhausted == "error":
            raise ConfigError(f"trace: {self.source} holds {size} delays, {n} packets need them"
                              " (use exhausted=cycle to replay it again)")
        return self.delays_ns[np.arange(n) % size].astype(np.int64)

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self.sample(n, rng).astype(np.float64)

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {**self.source_spec, "exhausted": self.exhausted}

    @classmethod
    def from_csv(cls, path: str | Path, unit: str | None = None,
                 exhausted: str = "cycle") -> TraceDelay:
        """A trace from a CSV file of delays."""
        spec = {"file": str(path), **({"unit": unit} if unit else {})}
        return cls(read_delay_csv(path, unit), exhausted, str(path), spec)

    @classmethod
    def from_log(cls, path: str | Path, topic: str | None = None,
                 exhausted: str = "cycle") -> TraceDelay:
        """A trace from the packets recorded in an MCAP log (``teleoplog record udp``)."""
        spec = {"log": str(path), **({"topic": topic} if topic else {})}
        return cls(read_delay_log(path, topic), exhausted, str(path), spec)

    @classmethod
    def from_spec(cls, spec: Spec) -> TraceDelay:
        """``trace:file=PATH[,unit=s|ms|us|ns]`` or ``trace:log=PATH[,topic=T]``,
        plus ``exhausted=cycle|error``."""
        p = spec.take({"file", "log", "unit", "topic", "exhausted"})
        exhausted = str(p.get("exhausted", "cycle")).lower()
        if ("file" in p) == ("log" in p):
            raise ConfigError(f"trace: give exactly one of file= or log= ({spec.text!r})")
        if "file" in p:
            if "topic" in p:
                raise ConfigError("trace: topic= is for log=, not file=")
            unit = str(p["unit"]).lower() if "unit" in p else None
            return cls.from_csv(str(p["file"]), unit, exhausted)
        if "unit" in p:
            raise ConfigError("trace: unit= is for file=, not log= (logs are in ns)")
        return cls.from_log(str(p["log"]), p.get("topic"), exhausted)
