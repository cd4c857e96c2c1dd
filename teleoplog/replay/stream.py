"""The operator stream a replay re-injects: the ideal (non-delayed) reference."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.errors import LogFormatError, ModelError
from teleoplog.log import LogReader
from teleoplog.log import types as t
from teleoplog.log.time_base import TimeBase
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.timebase import TICK_NS, check_gaps, check_tick_span

MIN_SAMPLES = 2


@dataclass(frozen=True)
class OperatorStream:
    """Samples ``values[T, C]`` on ``channels``, stamped on the operator clock (int64 ns)."""

    stamps_ns: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    source: str = ""
    time_base: TimeBase | None = None
    """What the stamps are relative to in the source log (None: a log older than that)."""

    def on_channels(self, channels: tuple[str, ...]) -> OperatorStream:
        """The stream restricted to (and ordered as) ``channels``."""
        if channels == self.channels:
            return self
        missing = [c for c in channels if c not in self.channels]
        if missing:
            raise ModelError(f"the model's channels are not in the log "
                             f"({', '.join(missing[:4])}{'...' if len(missing) > 4 else ''})")
        index = [self.channels.index(c) for c in channels]
        return OperatorStream(self.stamps_ns, self.values[:, index], channels, self.source,
                              self.time_base)


def validate_stream(stream: OperatorStream, purpose: str = "a replay") -> OperatorStream:
    """Reject what a replay (or ``purpose``) cannot use; one clear message per problem."""
    name = Path(stream.source).name or "the operator stream"
    if len(stream.stamps_ns) < MIN_SAMPLES:
        raise LogFormatError(f"{name}: the operator stream has {len(stream.stamps_ns)} "
                             f"samples; {purpose} needs at least {MIN_SAMPLES}")
    steps = np.diff(stream.stamps_ns)
    if np.any(steps <= 0):
        first = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise LogFormatError(f"{name}: time stamps go backwards or repeat at sample {first}")
    bad = ~np.isfinite(stream.values)
    if bad.any():
        row, column = (int(v[0]) for v in np.nonzero(bad))
        raise LogFormatError(f"{name}: non-finite value ({stream.values[row, column]}) in "
                             f"channel {stream.channels[column]} at sample {row}")
    check_gaps(stream.stamps_ns, name)
    check_tick_span(int(stream.stamps_ns[0]), int(stream.stamps_ns[-1]), TICK_NS, name)
    return stream


def read_operator_stream(path: Path, topic: str = OPERATOR_REFERENCE,
                         purpose: str = "a replay") -> OperatorStream:
    """The operator reference stream of a log (a named vector), validated."""
    reader = LogReader(path)
    reader.expect_type(topic, *t.NAMED_VECTOR_TYPES)
    columns = reader.columns(topic)
    return validate_stream(OperatorStream(columns.stamps_ns, columns.values, columns.names,
                                          str(path), reader.time_base), purpose)
