"""The non-delayed trajectory of Table S2 on the robot side: the robot without a network.

Table S2 measures "the difference with the non-delayed trajectories". Without the IK the
non-delayed trajectory is the operator's stream itself. With it, it is what the robot
would have done had every sample arrived at once: the same robot side driven by the
operator's stream, tick by tick. Comparing the feedback with it isolates what the
delay (and its compensation) changes; comparing with the operator's stream also counts
what the IK cannot follow even without delay (postures weighted 0.11 that conflict with
the hand tasks), which no predictor can remove.
"""

from __future__ import annotations

import numpy as np

from teleoplog.replay.stream import OperatorStream
from teleoplog.timebase import NS_PER_S, TICK_NS


def undelayed_trajectory(stream: OperatorStream, robot,
                         tick_ns: int = TICK_NS) -> tuple[np.ndarray, np.ndarray]:
    """(stamps_ns [T], achieved [T, C]): the reference channels as ``robot`` achieves
    ``stream`` with no delay, on the replay's tick grid from the first sample to the last.

    ``robot`` is a fresh robot side (:mod:`teleoplog.replay.robot_side`) on the stream's
    channels; it starts settled on the first sample, as in a replay, and each tick tracks
    the latest sample by then (what a receiver without delay would hold) for one tick.
    """
    stamps, values = stream.stamps_ns, stream.values
    ticks = np.arange(int(stamps[0]), int(stamps[-1]) + 1, tick_ns, dtype=np.int64)
    latest = np.searchsorted(stamps, ticks, side="right") - 1
    achieved = np.empty((len(ticks), values.shape[1]), dtype=np.float64)
    robot.reset(values[0])
    dt = tick_ns / NS_PER_S
    for i, sample in enumerate(latest.tolist()):
        achieved[i] = robot.step(values[sample], dt).achieved
    return ticks, achieved
