"""Motion onset and end detection from the end-effector velocity (Appendix IV-C).

The recognition of S17 "starts whenever a motion is detected, i.e. the derivative of the
observed end-effector trajectories exceeds a given threshold". We estimate the velocity of
each end-effector (the 3-D hand positions) by a backward difference over a short window,
take its norm, and call the motion started at the first sample where the fastest
end-effector's speed exceeds the threshold. The same estimator serves offline (to cut the
demonstrations, phase 0 = onset, phase 1 = end) and online (on the delayed observations),
so that phase 0 means the same thing in learning and in prediction.

Online the observations arrive out of order (the forward jitter, S8: the receiver re-orders
them by their send stamps). :class:`StampOrderedSpeeds` keeps the recent observations sorted
by stamp and gives the speed at each from the one a velocity window earlier, as
:func:`backward_speeds` does on the whole recording: the onset found online is then the
training onset, only found later (when the observations around it have arrived).
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from teleoplog.channels import HAND_CHANNELS
from teleoplog.errors import ConfigError
from teleoplog.timebase import NS_PER_S

DEFAULT_SPEED_THRESHOLD = 0.02
"""m/s: a hand moving faster than 2 cm/s is moving. A resting hand's 100-ms speed noise stays
below 1.3 cm/s in filtered recordings such as the sample logs; noisier recordings (white
0.5 mm position noise reaches 3 cm/s) need a higher threshold (``--onset-speed 0.05``)."""
DEFAULT_VELOCITY_WINDOW_NS = 100_000_000
"""The backward-difference window of the velocity estimate (100 ms, 10 samples at 100 Hz)."""


@dataclass(frozen=True)
class SegmentationConfig:
    """How a motion's onset and end are detected.

    ``motion_channels``: the end-effector channels whose speed is thresholded; ``None`` takes
    the hand channels (r_hand_*, l_hand_*) present, or every channel if there is none. The
    channels are grouped by their name without the last ``_x``/``_y``/``_z`` part, and the
    speed of a group is the norm of its velocity vector.
    """

    speed_threshold: float = DEFAULT_SPEED_THRESHOLD
    velocity_window_ns: int = DEFAULT_VELOCITY_WINDOW_NS
    motion_channels: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if not self.speed_threshold > 0:
            raise ConfigError(f"the onset speed threshold must be positive, "
                              f"got {self.speed_threshold}")
        if self.velocity_window_ns <= 0:
            raise ConfigError(f"the velocity window must be positive, "
                              f"got {self.velocity_window_ns} ns")

    def groups(self, channels: Sequence[str]) -> list[np.ndarray]:
        """Column indices of each end-effector's channels in ``channels``."""
        wanted = self.motion_channels
        if wanted is None:
            wanted = tuple(c for c in channels if c in HAND_CHANNELS) or tuple(channels)
        position = {c: i for i, c in enumerate(channels)}
        missing = [c for c in wanted if c not in position]
        if missing:
            raise ConfigError(f"motion channels not present: {', '.join(missing)}")
        grouped: dict[str, list[int]] = {}
        for name in wanted:
            stem = name.rsplit("_", 1)[0] if name[-2:] in ("_x", "_y", "_z") else name
            grouped.setdefault(stem, []).append(position[name])
        return [np.array(g, dtype=np.intp) for g in grouped.values()]


def speed_between(later: np.ndarray, earlier: np.ndarray, dt_ns: int,
                  groups: Sequence[np.ndarray]) -> float:
    """The fastest end-effector's speed between two samples (backward difference)."""
    delta = later - earlier
    scale = NS_PER_S / dt_ns
    return max(math.sqrt(np.dot(d, d)) for d in (delta[g] for g in groups)) * scale


def backward_speeds(stamps_ns: np.ndarray, values: np.ndarray, groups: Sequence[np.ndarray],
                    window_ns: int) -> np.ndarray:
    """Speed at every sample k from sample j, the latest with t_j <= t_k - window (0 if none)."""
    earlier = np.searchsorted(stamps_ns, stamps_ns - window_ns, side="right") - 1
    valid = earlier >= 0
    speeds = np.zeros(len(stamps_ns))
    if not np.any(valid):
        return speeds
    k = np.nonzero(valid)[0]
    j = earlier[valid]
    dt = (stamps_ns[k] - stamps_ns[j]).astype(np.float64) / NS_PER_S
    delta = values[k] - values[j]
    group_speeds = [np.linalg.norm(delta[:, g], axis=1) for g in groups]
    speeds[k] = np.max(group_speeds, axis=0) / dt
    return speeds


def detect_motion(stamps_ns: np.ndarray, values: np.ndarray, channels: Sequence[str],
                  config: SegmentationConfig) -> tuple[int, int] | None:
    """(onset, end) sample indices of the motion, or None when the speed never passes.

    Onset: the first sample whose speed exceeds the threshold. End: the last such sample
    (after it, the end-effectors stay below the threshold until the end of the recording).
    """
    speeds = backward_speeds(np.asarray(stamps_ns, dtype=np.int64), values,
                             config.groups(channels), config.velocity_window_ns)
    moving = np.nonzero(speeds > config.speed_threshold)[0]
    if len(moving) == 0:
        return None
    return int(moving[0]), int(moving[-1])


RECENT_SPAN_NS = 1_000_000_000
"""How far (in send time) behind the newest observation :class:`StampOrderedSpeeds` keeps
observations: 1 s, several times the spread of the paper's forward jitter (std 100 ms)."""


class StampOrderedSpeeds:
    """The observations received so far within ``span_ns`` of the newest, in send-stamp
    order (S8), with the end-effector speed at each: from the latest observation at least
    ``window_ns`` earlier, as :func:`backward_speeds` on the whole stream (0 if none).

    An observation received late can be the earlier sample of observations already held,
    whose speeds are then computed again (with a smaller, correct window). Each
    :meth:`add` is a sorted insert into a buffer of about ``(span + window) x rate``
    observations plus those few recomputations; nothing is re-sorted.
    """

    def __init__(self, groups: Sequence[np.ndarray], window_ns: int,
                 span_ns: int = RECENT_SPAN_NS) -> None:
        self.groups = list(groups)
        self.window_ns = int(window_ns)
        self.span_ns = int(span_ns)
        self.reset()

    def reset(self) -> None:
        self.stamps: list[int] = []
        self.values: list[np.ndarray] = []
        self.speeds: list[float] = []

    def add(self, stamp: int, values: np.ndarray) -> list[tuple[int, float]]:
        """Insert an observation (a stamp not held yet); return (stamp, speed) of every
        observation whose speed was (re)computed: the new one, and the later ones whose
        earlier sample it now is. An observation more than ``span_ns`` older than the newest
        is not kept (and nothing is returned)."""
        stamps = self.stamps
        if stamps and stamp < stamps[-1] - self.span_ns:
            return []
        window = self.window_ns
        i = bisect_left(stamps, stamp)
        stamps.insert(i, stamp)
        self.values.insert(i, values)
        self.speeds.insert(i, 0.0)
        j = bisect_right(stamps, stamp - window) - 1
        if j >= 0:
            self.speeds[i] = speed_between(values, self.values[j], stamp - stamps[j], self.groups)
        changed = [(stamp, self.speeds[i])]
        # Later observations k with stamp <= t_k - window < the next stamp: their earlier
        # sample was older than this one.
        following = stamps[i + 1] if i + 1 < len(stamps) else None
        first = bisect_left(stamps, stamp + window, lo=i + 1)
        last = len(stamps) if following is None else bisect_left(stamps, following + window,
                                                                   lo=first)
        for k in range(first, last):
            speed = speed_between(self.values[k], values, stamps[k] - stamp, self.groups)
            self.speeds[k] = speed
            changed.append((stamps[k], speed))
        cut = bisect_left(stamps, stamps[-1] - self.span_ns - window)
        if cut > 0:
            del stamps[:cut], self.values[:cut], self.speeds[:cut]
        return changed

    def since(self, stamp: int) -> tuple[list[int], list[np.ndarray]]:
        """The stamps and values held from ``stamp`` on, in stamp order."""
        i = bisect_left(self.stamps, stamp)
        return self.stamps[i:], self.values[i:]
