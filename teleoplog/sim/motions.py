"""Smooth joint-space motions to exercise the simulator (minimum-jerk interpolation).

A minimum-jerk move from q0 to q1 over T: q(t) = q0 + (q1 - q0) s(t/T) with
s(u) = 10 u^3 - 15 u^4 + 6 u^5 (zero velocity and acceleration at both ends).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.sim.joints import HOME_JOINTS, positions_vector
from teleoplog.timebase import NS_PER_S, TICK_NS


def minimum_jerk_profile(u: np.ndarray) -> np.ndarray:
    """s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] (clipped outside)."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10.0 - 15.0 * u + 6.0 * u**2)


def minimum_jerk_waypoints(
    waypoints: Sequence[Mapping[str, float]],
    durations_s: Sequence[float],
    hold_s: float = 0.0,
    tick_ns: int = TICK_NS,
    start_ns: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """A joint stream through postures (each: home overridden by the given joints).

    Moves between consecutive waypoints take ``durations_s``; the last posture is held
    ``hold_s``. Returns stamps (T,) int64 ns and positions (T, 32) in the order of
    :data:`teleoplog.sim.joints.CONTROLLED_JOINTS`.
    """
    if len(waypoints) != len(durations_s) + 1:
        raise ConfigError("need one duration per move (len(waypoints) - 1)")
    if any(d <= 0 for d in durations_s) or hold_s < 0:
        raise ConfigError("move durations must be positive and the hold non-negative")
    postures = [positions_vector(w) for w in waypoints]
    pieces = [postures[0][None, :]]
    for start, goal, duration in zip(postures[:-1], postures[1:], durations_s, strict=True):
        ticks = max(1, round(duration * NS_PER_S / tick_ns))
        u = np.arange(1, ticks + 1) / ticks
        pieces.append(start + np.outer(minimum_jerk_profile(u), goal - start))
    hold_ticks = round(hold_s * NS_PER_S / tick_ns)
    if hold_ticks:
        pieces.append(np.repeat(postures[-1][None, :], hold_ticks, axis=0))
    positions = np.concatenate(pieces)
    stamps = start_ns + np.arange(len(positions), dtype=np.int64) * tick_ns
    return stamps, positions


def reaching_motion(duration_s: float = 2.0, hold_s: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Reach forward with both arms, leaning the torso 0.3 rad and bending the knees, and
    come back to home: the kind of whole-body motion the teleoperation produces.

    The legs keep the pelvis level (ankle pitch = hip pitch + knee) so the centre of
    mass stays over the feet.
    """
    reach = {
        "torso_pitch": 0.3, "neck_pitch": -0.2,
        "l_hip_pitch": 0.3, "r_hip_pitch": 0.3, "l_knee": -0.6, "r_knee": -0.6,
        "l_ankle_pitch": -0.3, "r_ankle_pitch": -0.3,
    }
    for side, sign in (("l", 1.0), ("r", 1.0)):
        reach |= {
            f"{side}_shoulder_pitch": -1.1, f"{side}_shoulder_roll": 0.3 * sign,
            f"{side}_shoulder_yaw": 0.2, f"{side}_elbow": 0.5, f"{side}_wrist_prosup": 0.3,
        }
    home = dict(HOME_JOINTS)
    return minimum_jerk_waypoints([home, reach, home], [duration_s, duration_s], hold_s=hold_s)

