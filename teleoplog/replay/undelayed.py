"""The non-delayed trajectory of Table S2 on the robot side: the robot without a network.

Table S2 measures "the difference with the non-delayed trajectories". Without the IK the
non-delayed trajectory is the operator's stream itself. With it, it is what the robot
would have done had every sample arrived at once: the same robot side driven by the
operator's stream, tick by tick. Comparing the feedback with it isolates what the
delay (and its compensation) changes; comparing with the operator's stream also counts
what the IK cannot follow even without delay (postures weighted 0.11 that conflict with
the hand tasks), which no predictor can remove.

The trajectory depends on the stream and the robot side only, not on the network or the
predictor, so :func:`cached_undelayed_trajectory` computes it once per process for the
replays of one log under several networks or predictors (Table S2 replays every motion
with and without compensation; a delay sweep, under every delay).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Hashable

import numpy as np

from teleoplog.replay.process_cache import ProcessCache
from teleoplog.replay.stream import OperatorStream
from teleoplog.timebase import NS_PER_S, TICK_NS, check_tick_span

CACHE_SIZE = 16
"""Non-delayed trajectories kept per process (a few hundred kB each)."""
_CACHE: ProcessCache[tuple[np.ndarray, np.ndarray]] = ProcessCache(CACHE_SIZE)


def undelayed_trajectory(stream: OperatorStream, robot,
                         tick_ns: int = TICK_NS) -> tuple[np.ndarray, np.ndarray]:
    """(stamps_ns [T], achieved [T, C]): the reference channels as ``robot`` achieves
    ``stream`` with no delay, on the replay's tick grid from the first sample to the last.

    ``robot`` is a fresh robot side (:mod:`teleoplog.replay.robot_side`) on the stream's
    channels; it starts settled on the first sample, as in a replay, and each tick tracks
    the latest sample by then (what a receiver without delay would hold) for one tick.
    """
    stamps, values = stream.stamps_ns, stream.values
    check_tick_span(int(stamps[0]), int(stamps[-1]), tick_ns, "the non-delayed pass")
    ticks = np.arange(int(stamps[0]), int(stamps[-1]) + 1, tick_ns, dtype=np.int64)
    latest = np.searchsorted(stamps, ticks, side="right") - 1
    achieved = np.empty((len(ticks), values.shape[1]), dtype=np.float64)
    robot.reset(values[0])
    dt = tick_ns / NS_PER_S
    for i, sample in enumerate(latest.tolist()):
        achieved[i] = robot.step_achieved(values[sample], dt)
    return ticks, achieved


def stream_digest(stream: OperatorStream) -> str:
    """A digest of a stream's content: channels, stamps and values (not its source)."""
    digest = hashlib.sha256("\0".join(stream.channels).encode())
    digest.update(np.ascontiguousarray(stream.stamps_ns, dtype=np.int64).tobytes())
    digest.update(np.ascontiguousarray(stream.values, dtype=np.float64).tobytes())
    return digest.hexdigest()


def cached_undelayed_trajectory(stream: OperatorStream, robot_key: Hashable,
                                make_robot: Callable[[], object],
                                tick_ns: int = TICK_NS) -> tuple[np.ndarray, np.ndarray]:
    """:func:`undelayed_trajectory` of ``stream`` on the robot side ``make_robot()``,
    computed once per process for a stream's content, ``robot_key`` (what identifies the
    robot side: its kind and model) and ``tick_ns``; returns copies."""
    key = (stream_digest(stream), robot_key, int(tick_ns))
    ticks, achieved = _CACHE.get_or_compute(
        key, lambda: undelayed_trajectory(stream, make_robot(), tick_ns))
    return ticks.copy(), achieved.copy()


def clear_cache() -> None:
    """Forget the cached trajectories (benchmarks time a replay's first pass with this)."""
    _CACHE.clear()
