"""The two timelines of a teleoplog recording: the tick number and the time since start."""

from __future__ import annotations

import numpy as np
import rerun as rr

from teleoplog.viz import entities as e


class Timebase:
    """Maps stamps (int64 ns) onto the ``tick`` and ``time`` timelines of a replay."""

    def __init__(self, tick_ns: np.ndarray) -> None:
        self.tick_ns = np.asarray(tick_ns, dtype=np.int64)
        self.origin_ns = int(self.tick_ns[0]) if len(self.tick_ns) else 0

    def tick_of(self, stamps_ns: np.ndarray) -> np.ndarray:
        """The number of the last tick at or before each stamp (0 before the first)."""
        index = np.searchsorted(self.tick_ns, np.asarray(stamps_ns, np.int64), side="right") - 1
        return np.maximum(index, 0)

    def indexes(self, stamps_ns: np.ndarray) -> list[rr.TimeColumn]:
        """Time columns for rows stamped ``stamps_ns``: tick number and time since start."""
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        since = (stamps - self.origin_ns).astype("timedelta64[ns]")
        return [rr.TimeColumn(e.TICK_TIMELINE, sequence=self.tick_of(stamps)),
                rr.TimeColumn(e.TIME_TIMELINE, duration=since)]

    def set_time(self, recording: rr.RecordingStream, stamp_ns: int) -> None:
        """Point a row-wise log call at ``stamp_ns`` on both timelines."""
        recording.set_time(e.TICK_TIMELINE, sequence=int(self.tick_of(np.array([stamp_ns]))[0]))
        recording.set_time(e.TIME_TIMELINE,
                           duration=np.timedelta64(int(stamp_ns) - self.origin_ns, "ns"))
