"""Compare two logs topic by topic and channel by channel (`teleoplog diff`).

Structure first: the same topics with the same types, message counts and channel names
(unless ``check_structure=False``). Then values: B is aligned to A's header stamps
(identical stamps are compared row by row; otherwise B is linearly interpolated onto
A's stamps over their common span) and each channel's RMS and maximum absolute
difference is checked against ``atol + rtol * max|A|``. NaN (a value that does not exist,
such as alpha before a task is recognised) at the same row in both logs is the same; a
row where only one log has NaN is counted per channel (``one_sided``, outside the RMS and
maximum) and fails the channel whatever the tolerance. A named vector that one log writes
as a ReferenceVector (earlier versions) and the other as a JointState is a structural
difference, and its values are compared all the same.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.log import LogReader
from teleoplog.log import types as t
from teleoplog.log.columnar import Columns, numeric_fields

DEFAULT_ATOL = 1e-9


@dataclass(frozen=True)
class Tolerance:
    """Absolute and relative tolerance of one channel."""

    atol: float = DEFAULT_ATOL
    rtol: float = 0.0

    def limit(self, scale: float) -> float:
        """The largest admitted absolute difference for values of magnitude ``scale``."""
        return self.atol + self.rtol * scale


@dataclass
class ToleranceRules:
    """Tolerances by pattern: ``topic``, ``topic:channel`` or ``channel`` (glob patterns)."""

    default: Tolerance = field(default_factory=Tolerance)
    rules: list[tuple[str, Tolerance]] = field(default_factory=list)

    def for_channel(self, topic: str, channel: str) -> Tolerance:
        """The last rule that matches ``topic:channel``, ``topic`` or ``channel``."""
        chosen = self.default
        for pattern, tolerance in self.rules:
            target = pattern.split(":", 1)
            if len(target) == 2:
                matched = fnmatch.fnmatch(topic, target[0]) and fnmatch.fnmatch(channel, target[1])
            else:
                matched = fnmatch.fnmatch(topic, pattern) or fnmatch.fnmatch(channel, pattern)
            if matched:
                chosen = tolerance
        return chosen

    @classmethod
    def parse(cls, specs: Sequence[str], rtol: float = 0.0) -> ToleranceRules:
        """From CLI specs: ``1e-6`` (default atol) or ``PATTERN=ATOL[,RTOL]``."""
        if not (np.isfinite(rtol) and rtol >= 0):
            raise ConfigError(f"bad relative tolerance {rtol}: it must be finite and >= 0")
        rules = cls(Tolerance(DEFAULT_ATOL, rtol))
        for spec in specs:
            pattern, _, value = spec.rpartition("=")
            try:
                parts = [float(v) for v in value.split(",")]
            except ValueError:
                raise ConfigError(
                    f"bad tolerance {spec!r}: use ATOL or PATTERN=ATOL[,RTOL]") from None
            if len(parts) > 2 or any(p < 0 or not np.isfinite(p) for p in parts):
                raise ConfigError(f"bad tolerance {spec!r}: values must be finite and >= 0")
            tolerance = Tolerance(parts[0], parts[1] if len(parts) == 2 else rtol)
            if pattern:
                rules.rules.append((pattern, tolerance))
            else:
                rules.default = tolerance
        return rules


@dataclass(frozen=True)
class ChannelDiff:
    """How one channel of one topic differs."""

    topic: str
    field: str
    channel: str
    rms: float
    max: float
    limit: float
    one_sided: int = 0
    """Rows where one log has a value and the other NaN (not in rms and max)."""

    @property
    def ok(self) -> bool:
        """Within tolerance, and defined (not NaN) at the same rows in both logs."""
        return bool(self.max <= self.limit) and self.one_sided == 0


@dataclass
class DiffReport:
    """Everything `diff` found: structural mismatches and per-channel differences."""

    a: str
    b: str
    structure: list[str] = field(default_factory=list)
    channels: list[ChannelDiff] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """No structural mismatch and every channel within tolerance."""
        return not self.structure and all(c.ok for c in self.channels)

    def to_json(self) -> dict:
        """A JSON-ready form (print it with :func:`teleoplog.strict_json.dumps`)."""
        return {
            "a": self.a, "b": self.b, "ok": self.ok, "structure": self.structure,
            "channels": [
                {"topic": c.topic, "field": c.field, "channel": c.channel,
                 "rms": c.rms, "max": c.max, "limit": c.limit, "one_sided": c.one_sided,
                 "ok": c.ok}
                for c in self.channels
            ],
        }

    def format(self, show_all: bool = False) -> str:
        """Text lines: mismatches, then the channels beyond tolerance (all with show_all)."""
        lines = [f"structure: {s}" for s in self.structure]
        shown = [c for c in self.channels if show_all or not c.ok]
        for c in shown:
            flag = "ok  " if c.ok else "FAIL"
            one_sided = (f", NaN in only one log at {c.one_sided} rows" if c.one_sided
                         else "")
            lines.append(f"{flag} {c.topic} {c.field}/{c.channel}: rms {c.rms:.3g} "
                         f"max {c.max:.3g} (limit {c.limit:.3g}){one_sided}")
        failed = sum(not c.ok for c in self.channels)
        lines.append(f"{len(self.channels)} channels compared, {failed} beyond tolerance, "
                     f"{len(self.structure)} structural differences: "
                     + ("same" if self.ok else "DIFFERENT"))
        return "\n".join(lines)


def _align(a: Columns, b: Columns) -> tuple[np.ndarray, np.ndarray]:
    """Rows of A and B at the same stamps (B interpolated onto A where stamps differ)."""
    if a.stamps_ns.shape == b.stamps_ns.shape and np.array_equal(a.stamps_ns, b.stamps_ns):
        return a.values, b.values
    if len(b.stamps_ns) < 2 or len(a.stamps_ns) == 0:
        n = min(len(a.values), len(b.values))
        return a.values[:n], b.values[:n]
    order = np.argsort(b.stamps_ns, kind="stable")
    bs, bv = b.stamps_ns[order].astype(np.float64), b.values[order]
    inside = (a.stamps_ns >= bs[0]) & (a.stamps_ns <= bs[-1])
    at = a.stamps_ns[inside].astype(np.float64)
    interpolated = np.stack([np.interp(at, bs, bv[:, j]) for j in range(bv.shape[1])], axis=1) \
        if bv.shape[1] else np.zeros((len(at), 0))
    return a.values[inside], interpolated


def _string_sequences(reader: LogReader, topic: str) -> dict[str, list[str]]:
    modes, tasks = [], []
    for _, _, msg in reader.messages([topic]):
        modes.append(msg.mode)
        tasks.append(msg.task)
    return {"mode": modes, "task": tasks}


def diff_logs(
    path_a: Path,
    path_b: Path,
    topics: Sequence[str] | None = None,
    tolerances: ToleranceRules | None = None,
    check_structure: bool = True,
) -> DiffReport:
    """Compare two logs; see the module docstring."""
    tolerances = tolerances or ToleranceRules()
    a, b = LogReader(path_a), LogReader(path_b)
    report = DiffReport(str(path_a), str(path_b))
    topics_a, topics_b = a.topics(), b.topics()
    wanted = list(topics) if topics else sorted(set(topics_a) | set(topics_b))
    for topic in wanted:
        if topic not in topics_a or topic not in topics_b:
            where = "A" if topic not in topics_a else "B"
            if topics and topic not in topics_a and topic not in topics_b:
                raise ConfigError(f"topic {topic!r} is in neither log")
            report.structure.append(f"topic {topic} missing from {where}")
            continue
        info_a, info_b = topics_a[topic], topics_b[topic]
        if info_a.type != info_b.type:
            report.structure.append(f"topic {topic}: type {info_a.type} vs {info_b.type}")
            if {info_a.type, info_b.type} <= set(t.NAMED_VECTOR_TYPES):  # old and new layout
                _diff_field(a, b, topic, None, tolerances, check_structure, report)
            continue
        if check_structure and info_a.count != info_b.count:
            report.structure.append(f"topic {topic}: {info_a.count} vs {info_b.count} messages")
        for field_name in numeric_fields(info_a.type):
            _diff_field(a, b, topic, field_name, tolerances, check_structure, report)
        if info_a.type == t.PREDICTOR_STATE:
            _diff_labels(a, b, topic, report)
    return report


def _diff_field(a: LogReader, b: LogReader, topic: str, field_name: str | None,
                tolerances: ToleranceRules, check_structure: bool, report: DiffReport) -> None:
    """Compare one numeric field (None: each topic's default one, e.g. the values of a
    named vector written as a ReferenceVector in one log and a JointState in the other)."""
    ca, cb = a.columns(topic, field_name), b.columns(topic, field_name)
    field_name = field_name or "values"
    if ca.names != cb.names:
        if check_structure or set(ca.names) != set(cb.names):
            report.structure.append(f"topic {topic} {field_name}: channel names differ")
            return
        cb = Columns(cb.stamps_ns, cb.select(ca.names), ca.names, cb.log_times_ns)
    if ca.values.shape[1] != cb.values.shape[1]:
        report.structure.append(f"topic {topic} {field_name}: {ca.values.shape[1]} vs "
                                f"{cb.values.shape[1]} values")
        return
    va, vb = _align(ca, cb)
    names = ca.names or tuple(str(i) for i in range(va.shape[1]))
    for j, channel in enumerate(names):
        if j >= va.shape[1]:
            break
        x, y = va[:, j], vb[:, j]
        nan_x, nan_y = np.isnan(x), np.isnan(y)
        one_sided = nan_x != nan_y
        same = (x == y) | (nan_x & nan_y)  # equal infinities are the same too
        with np.errstate(invalid="ignore"):
            delta = np.where(same | one_sided, 0.0, np.abs(x - y))
        delta = np.where(np.isnan(delta), np.inf, delta)  # opposite infinities
        rms = float(np.sqrt(np.mean(delta**2))) if delta.size else 0.0
        worst = float(delta.max()) if delta.size else 0.0
        finite = np.abs(x[np.isfinite(x)])
        scale = float(finite.max()) if finite.size else 0.0
        limit = tolerances.for_channel(topic, channel).limit(scale)
        report.channels.append(ChannelDiff(topic, field_name, channel, rms, worst, limit,
                                           int(one_sided.sum())))


def _diff_labels(a: LogReader, b: LogReader, topic: str, report: DiffReport) -> None:
    labels_a, labels_b = _string_sequences(a, topic), _string_sequences(b, topic)
    for key in ("mode", "task"):
        xa, xb = labels_a[key], labels_b[key]
        n = min(len(xa), len(xb))
        differing = sum(1 for i in range(n) if xa[i] != xb[i])
        if differing:
            report.structure.append(f"topic {topic}: {key} differs at {differing} of {n} ticks")


def parse_topics(values: Sequence[str] | None) -> list[str] | None:
    """Topics from repeated or comma-separated options."""
    if not values:
        return None
    return [t_.strip() for v in values for t_ in v.split(",") if t_.strip()]


