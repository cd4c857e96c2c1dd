"""Per-time quantities tabulated on the tick grid since a motion's onset.

The observations (send stamps) and the ticks of a replay fall on a 10 ms grid, so the times
since the onset at which the predictor reads its ProMPs (S23, S26) recur: t = i x 10 ms.
A quantity that depends only on that time (basis values at the modulated phase, prior
means) is computed for all grid times at once, in one vectorised call, and then looked up;
a time off the grid is computed directly. Once the phase saturates (v = 1 from
``saturation_ns`` on, S23's clamp) every row equals the last, so the table stops there.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from teleoplog.timebase import TICK_NS

MAX_GRID_ROWS = 10_000
"""Rows tabulated at most (100 s at 10 ms); later times are computed directly."""


class TimeGridTable:
    """Rows ``evaluate(times_ns)`` [n, ...] for the times t = i x step_ns since the onset.

    ``evaluate`` maps int64 times [n] to rows [n, ...] and must be row-wise (a row depends
    only on its time), so that a looked-up row is the row computed directly. The table is
    built on first use, from the onset to the saturation.
    """

    def __init__(self, evaluate: Callable[[np.ndarray], np.ndarray], saturation_ns: float,
                 step_ns: int = TICK_NS) -> None:
        self.evaluate = evaluate
        self.step_ns = int(step_ns)
        last = np.ceil(saturation_ns / self.step_ns) if np.isfinite(saturation_ns) else np.inf
        self._last = int(min(max(last, 0), MAX_GRID_ROWS))
        self._table: np.ndarray | None = None

    def _index(self, t_ns: int) -> int | None:
        """The row index of t_ns in the table, or None if it is not there."""
        i, off = divmod(t_ns, self.step_ns)
        if off or i < 0 or (i > self._last and self._last == MAX_GRID_ROWS):
            return None
        if self._table is None:
            times = np.arange(self._last + 1, dtype=np.int64) * self.step_ns
            self._table = self.evaluate(times)
            self._table.flags.writeable = False
        return min(i, self._last)

    def row(self, t_ns: int) -> np.ndarray:
        """The row at t_ns since the onset (read-only when looked up)."""
        index = self._index(int(t_ns))
        if index is None:
            return self.evaluate(np.array([t_ns], dtype=np.int64))[0]
        return self._table[index]

    def rows(self, t_ns: int, count: int) -> np.ndarray:
        """The rows at t_ns, t_ns + step, ... (count of them) [count, ...]."""
        t_ns = int(t_ns)
        start = self._index(t_ns)
        end = self._index(t_ns + (count - 1) * self.step_ns) if count else start
        if start is None or end is None:
            return self.evaluate(t_ns + np.arange(count, dtype=np.int64) * self.step_ns)
        if start + count - 1 == end:
            return self._table[start:start + count]
        return self._table[np.minimum(np.arange(start, start + count), end)]
