"""One clock: integer nanoseconds everywhere between modules and in every log."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy is imported by the conversions only: the constants stay light
    import numpy as np

NS_PER_S = 1_000_000_000
TICK_RATE_HZ = 100
"""The rate of the replay loop, of the IK and of the motor commands (Appendix I-B)."""
TICK_NS = NS_PER_S // TICK_RATE_HZ


def seconds_to_ns(seconds: float | np.ndarray) -> int | np.ndarray:
    """Seconds (float) to integer nanoseconds, rounded to the nearest ns."""
    import numpy as np

    if isinstance(seconds, np.ndarray):
        return np.rint(seconds * NS_PER_S).astype(np.int64)
    return int(round(seconds * NS_PER_S))


def ns_to_seconds(ns: int | np.ndarray) -> float | np.ndarray:
    """Integer nanoseconds to float seconds (only for the maths)."""
    import numpy as np

    if isinstance(ns, np.ndarray):
        return ns.astype(np.float64) / NS_PER_S
    return ns / NS_PER_S
