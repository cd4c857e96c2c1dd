"""One clock: integer nanoseconds everywhere between modules and in every log."""

from __future__ import annotations

import numpy as np

NS_PER_S = 1_000_000_000
TICK_RATE_HZ = 100
"""The rate of the replay loop, of the IK and of the motor commands (Appendix I-B)."""
TICK_NS = NS_PER_S // TICK_RATE_HZ


def seconds_to_ns(seconds: float | np.ndarray) -> int | np.ndarray:
    """Seconds (float) to integer nanoseconds, rounded to the nearest ns."""
    if isinstance(seconds, np.ndarray):
        return np.rint(seconds * NS_PER_S).astype(np.int64)
    return int(round(seconds * NS_PER_S))


def ns_to_seconds(ns: int | np.ndarray) -> float | np.ndarray:
    """Integer nanoseconds to float seconds (only for the maths)."""
    if isinstance(ns, np.ndarray):
        return ns.astype(np.float64) / NS_PER_S
    return ns / NS_PER_S

SYNTHETIC_EPOCH_NS = 1_735_689_600 * NS_PER_S
"""2025-01-01T00:00:00Z: where the clock of a synthetic log (``record synth``, replays of
logs that start at 0, ...) is put in the file, so that no viewer shows 1970. Inside
teleoplog every clock stays relative to it (docs/log-format.md, "Time")."""
