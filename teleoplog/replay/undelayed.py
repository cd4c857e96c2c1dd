"""The non-delayed trajectory of Table S2 on the robot side: the robot without a network.

Table S2 measures "the difference with the non-delayed trajectories". Without the IK the
non-delayed trajectory is the operator's stream itself. With it, it is what the robot
would have done had every sample arrived at once: the same robot side driven by the
operator's stream, sample by sample. Comparing the feedback with it isolates what the
delay (and its compensation) changes; comparing with the operator's stream also counts
what the IK cannot follow even without delay (postures weighted 0.11 that conflict with
the hand tasks), which no predictor can remove.
"""

from __future__ import annotations

import numpy as np

from teleoplog.replay.stream import OperatorStream
from teleoplog.timebase import NS_PER_S, TICK_NS


def undelayed_trajectory(stream: OperatorStream, robot) -> np.ndarray:
    """float64[T, C]: the reference channels as ``robot`` achieves ``stream`` with no delay.

    ``robot`` is a fresh robot side (:mod:`teleoplog.replay.robot_side`) on the stream's
    channels; it starts settled on the first sample, as in a replay, and steps once per
    sample over the sample's interval.
    """
    values = stream.values
    achieved = np.empty_like(values, dtype=np.float64)
    robot.reset(values[0])
    steps_s = np.diff(stream.stamps_ns, prepend=stream.stamps_ns[0] - TICK_NS) / NS_PER_S
    for i, (row, dt) in enumerate(zip(values, steps_s.tolist(), strict=True)):
        achieved[i] = robot.step(row, dt).achieved
    return achieved
