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

    def _rows_from(self, i: int) -> np.ndarray | None:
        """The table from row i on if t = i x step is in it (built on first use), else None."""
        if i < 0 or (i > self._last and self._last == MAX_GRID_ROWS):
            return None
        table = self._table
        if table is None:
            times = np.arange(self._last + 1, dtype=np.int64) * self.step_ns
            table = self._table = self.evaluate(times)
            table.flags.writeable = False
        return table

    def row(self, t_ns: int) -> np.ndarray:
        """The row at t_ns since the onset (read-only when looked up)."""
        t_ns = int(t_ns)
        i, off = divmod(t_ns, self.step_ns)
        table = None if off else self._rows_from(i)
        if table is None:
            return self.evaluate(np.array([t_ns], dtype=np.int64))[0]
        return table[min(i, self._last)]

    def rows(self, t_ns: int, count: int) -> np.ndarray:
        """The rows at t_ns, t_ns + step, ... (count of them) [count, ...]."""
        t_ns = int(t_ns)
        i, off = divmod(t_ns, self.step_ns)
        table = None if off else self._rows_from(i)
        if table is not None and count and self._rows_from(i + count - 1) is None:
            table = None
        if table is None:
            return self.evaluate(t_ns + np.arange(count, dtype=np.int64) * self.step_ns)
        last = self._last
        if i + count - 1 <= last:
            return table[i:i + count]
        # Past the saturation every row is the last one.
        return table[np.minimum(np.arange(i, i + count), last)]
