"""One clock: integer nanoseconds everywhere between modules and in every log."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy is imported by the conversions only: the constants stay light
    import numpy as np

from teleoplog.errors import ConfigError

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


# -- limits (docs/hardening.md#limits) ------------------------------------------------------
MAX_SPAN_S = 24 * 3600
"""The longest span a tick loop runs (replay, the non-delayed pass, stream): 24 h."""
MAX_TICKS = MAX_SPAN_S * TICK_RATE_HZ
"""24 h of 100 Hz ticks (8,640,000): refused beyond, before any tick array is allocated."""
MAX_GAP_S = 600
"""The longest gap between two samples of one operator stream (10 min): a longer one is two
recordings in one log, whose replay would tick through the gap for nothing."""
MAX_STAMP_NS = (2**31 - 1) * NS_PER_S + NS_PER_S - 1
"""The last instant a ROS 2 builtin_interfaces/Time (int32 sec) holds: 2038-01-19 03:14:07
UTC. Stamps are int64 nanoseconds everywhere; only the messages' header stamps are 32-bit."""
MIN_STAMP_NS = -(2**31) * NS_PER_S


def check_tick_span(start_ns: int, end_ns: int, tick_ns: int, what: str) -> int:
    """The number of ticks from ``start_ns`` to ``end_ns``; raises ConfigError (naming the
    limits) when that is over :data:`MAX_TICKS` or when the end is past :data:`MAX_STAMP_NS`,
    before anything is allocated."""
    n = (int(end_ns) - int(start_ns)) // int(tick_ns) + 1
    if n > MAX_TICKS or n < 1:
        span = (int(end_ns) - int(start_ns)) / NS_PER_S
        raise ConfigError(f"{what} would run {n:,} ticks over {span:.6g} s, over the limit of "
                          f"{MAX_SPAN_S // 3600} h of {TICK_RATE_HZ} Hz ticks ({MAX_TICKS:,} "
                          "ticks); check the log's stamps, the delays and the rate")
    check_stamp_ns(end_ns, what)
    check_stamp_ns(start_ns, what)
    return n


def check_stamp_ns(stamp_ns: int, what: str) -> int:
    """A stamp that a message header (int32 seconds) can hold; ConfigError otherwise."""
    if not MIN_STAMP_NS <= int(stamp_ns) <= MAX_STAMP_NS:
        raise ConfigError(f"{what} reaches the time stamp {int(stamp_ns)} ns, past 2038-01-19 "
                          "03:14:07 UTC: a ROS 2 builtin_interfaces/Time holds 32-bit seconds")
    return int(stamp_ns)


def check_gaps(stamps_ns: np.ndarray, what: str) -> None:
    """No two consecutive samples more than :data:`MAX_GAP_S` apart; ConfigError otherwise."""
    import numpy as np

    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    if stamps_ns.size < 2:
        return
    gaps = np.diff(stamps_ns)
    k = int(np.argmax(gaps))
    if gaps[k] > MAX_GAP_S * NS_PER_S:
        raise ConfigError(f"{what}: samples {k} and {k + 1} are {gaps[k] / NS_PER_S:.6g} s apart, "
                          f"over the limit of {MAX_GAP_S} s between two samples of one stream "
                          "(two recordings in one log?)")
SYNTHETIC_EPOCH_NS = 1_735_689_600 * NS_PER_S
"""2025-01-01T00:00:00Z: where the clock of a synthetic log (``record synth``, replays of
logs that start at 0, ...) is put in the file, so that no viewer shows 1970. Inside
teleoplog every clock stays relative to it (docs/log-format.md, "Time")."""
