"""The time base of a log: what its file stamps are relative to (docs/log-format.md, "Time").

A log stores absolute stamps, nanoseconds since the Unix epoch (so that Foxglove, Rerun and
PlotJuggler show real dates), and names their origin in its ``time_base`` metadata record:
``epoch_ns`` (the instant teleoplog's own clock of that log counts from) and ``origin``
(``synthetic``: the fixed :data:`~teleoplog.timebase.SYNTHETIC_EPOCH_NS`; ``recording``:
the stamps are the recording's own absolute clock and ``epoch_ns`` is 0). Inside teleoplog
every clock stays relative: :class:`~teleoplog.log.writer.LogWriter` adds ``epoch_ns`` to
every stamp it writes and :class:`~teleoplog.log.reader.LogReader` takes it away, so the
analyses see the same numbers as before the time base existed (and old logs, with no
record, read with an epoch of 0).

Stamps are the MCAP log and publish times, every ``builtin_interfaces/Time`` inside a
message (header stamps, transforms) and every integer field whose name ends in
``_time_ns`` (``Packet.send_time_ns``, ``receive_time_ns``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from teleoplog.timebase import NS_PER_S, SYNTHETIC_EPOCH_NS

TIME_BASE = "time_base"
"""The metadata record of the time base."""
SYNTHETIC = "synthetic"
RECORDING = "recording"
_ABSOLUTE_AFTER_NS = 365 * 24 * 3600 * NS_PER_S
"""Stamps past 1971-01-01 are taken as absolute already (a recording's clock)."""


@dataclasses.dataclass(frozen=True)
class TimeBase:
    """What a log's stamps are relative to inside teleoplog."""

    epoch_ns: int = SYNTHETIC_EPOCH_NS
    origin: str = SYNTHETIC

    def record(self) -> dict[str, Any]:
        """The ``time_base`` metadata record."""
        return {"epoch_ns": int(self.epoch_ns), "origin": self.origin}


SYNTHETIC_TIME_BASE = TimeBase()
RECORDED_TIME_BASE = TimeBase(0, RECORDING)
"""For stamps that are absolute already (UDP recordings, ROS bags)."""


def from_metadata(metadata: Mapping[str, Mapping[str, str]]) -> TimeBase | None:
    """The time base a log's metadata names, or None (a log older than the record)."""
    record = metadata.get(TIME_BASE)
    if not record:
        return None
    try:
        return TimeBase(int(record.get("epoch_ns", "0")), str(record.get("origin", "")))
    except ValueError:
        return None


def for_output_of(source: TimeBase | None, first_stamp_ns: int | None) -> TimeBase:
    """The time base of an output made from a log read relative to ``source``.

    An output keeps its input's base; an input without one (an older log) that starts
    near 0 gets the synthetic epoch, one with absolute stamps keeps them as they are.
    """
    if source is not None:
        return source
    if first_stamp_ns is not None and first_stamp_ns >= _ABSOLUTE_AFTER_NS:
        return RECORDED_TIME_BASE
    return SYNTHETIC_TIME_BASE


def _is_time(value: Any) -> bool:
    return hasattr(value, "sec") and hasattr(value, "nanosec")


def _shifted_time(value: Any, delta_ns: int) -> Any:
    total = int(value.sec) * NS_PER_S + int(value.nanosec) + delta_ns
    sec, nanosec = divmod(total, NS_PER_S)
    return dataclasses.replace(value, sec=sec, nanosec=nanosec) if dataclasses.is_dataclass(
        value) else type(value)(sec=sec, nanosec=nanosec)


def shift_stamps(message: Any, delta_ns: int) -> Any:
    """A copy of ``message`` with every stamp moved by ``delta_ns`` (the message itself is
    left as it is; parts without stamps are shared, not copied)."""
    if not delta_ns or not dataclasses.is_dataclass(message):
        return message
    changes: dict[str, Any] = {}
    for field in dataclasses.fields(message):
        value = getattr(message, field.name)
        if _is_time(value):
            changes[field.name] = _shifted_time(value, delta_ns)
        elif field.name.endswith("_time_ns") and isinstance(value, int):
            changes[field.name] = value + delta_ns
        elif dataclasses.is_dataclass(value):
            moved = shift_stamps(value, delta_ns)
            if moved is not value:
                changes[field.name] = moved
        elif isinstance(value, list) and value and dataclasses.is_dataclass(value[0]):
            changes[field.name] = [shift_stamps(item, delta_ns) for item in value]
    return dataclasses.replace(message, **changes) if changes else message
