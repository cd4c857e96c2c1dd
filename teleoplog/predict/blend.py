"""Policy blending between delayed and predicted references (S27-S29).

When the reference switches from one signal (the *source*) to another (the *target*), the
output is (1 - beta) source + beta target, with a per-channel beta rising from 0 to 1 along
the sigmoid of S28:

    beta_n(i) = 1 / (1 + exp(-12 (i / Delta y_n - 1/2))),   i = 0, 1, ..., Delta y_n.

Our reading of S28: i counts the ticks since the switch and Delta y_n is the initial
difference |target - source| of channel n expressed in mm (Cartesian channels) or in tenths
of a degree (postures), rounded up to a whole number of ticks; so a 5 cm jump is blended
over 50 ticks (0.5 s at 100 Hz). The duration is clamped to [min_ticks, max_ticks] (default
10 and 100 ticks, 0.1 s and 1 s) so that a tiny difference still blends smoothly and a huge
one does not take forever. The raw sigmoid is 0.0025 at i = 0 and 0.9975 at i = Delta y_n;
we rescale it affinely to be exactly 0 at the switch and exactly 1 at the end, so the
output is continuous at both ends, and beta stays in [0, 1].

S27 (delayed -> predicted): source = the delayed observation, target = the prediction.
S29 (predicted -> delayed, fallback): source = the last predicted reference, frozen; target
= the delayed observation. The same blend also smooths any other change of target (a
re-estimated alpha or task).
"""

from __future__ import annotations

import math

import numpy as np

BETA_STEEPNESS = 12.0
"""The slope factor of the sigmoid of S28."""
MM = 1e-3
"""m: the unit of Delta y for Cartesian channels (S28)."""
DECI_DEGREE = math.radians(0.1)
"""rad: the unit of Delta y for postural channels (S28)."""
DEFAULT_MIN_TICKS = 10
DEFAULT_MAX_TICKS = 100

_SIGMOID_AT_START = 1.0 / (1.0 + math.exp(BETA_STEEPNESS / 2))
_SIGMOID_SPAN = 1.0 - 2.0 * _SIGMOID_AT_START


def blend_durations(initial_difference: np.ndarray, cartesian: np.ndarray,
                    min_ticks: int = DEFAULT_MIN_TICKS,
                    max_ticks: int = DEFAULT_MAX_TICKS) -> np.ndarray:
    """Delta y_n in ticks: |difference| in mm or 0.1 deg, rounded up, clamped (S28)."""
    unit = np.where(cartesian, MM, DECI_DEGREE)
    ticks = np.ceil(np.abs(initial_difference) / unit - 1e-9)
    return np.clip(ticks, min_ticks, max_ticks).astype(np.int64)


def sigmoid_beta(ticks_since_switch: int | np.ndarray, durations: np.ndarray,
                 rescaled: bool = True) -> np.ndarray:
    """beta_n of S28, in [0, 1]: rescaled to exactly 0 at i = 0 and 1 at i >= Delta y_n
    (``rescaled``), else the raw sigmoid as printed (0.0025 ... 0.9975)."""
    progress = np.clip(np.divide.outer(ticks_since_switch, durations), 0.0, 1.0)
    raw = 1.0 / (1.0 + np.exp(-BETA_STEEPNESS * (progress - 0.5)))
    if not rescaled:
        return raw
    return np.clip((raw - _SIGMOID_AT_START) / _SIGMOID_SPAN, 0.0, 1.0)


class PolicyBlend:
    """One switch from a source to a target signal, advancing one tick at a time.

    The whole S28 schedule beta(i), i = 0 ... max Delta y_n, and its complement 1 - beta(i)
    are computed once at the switch (a blend lasts at most ``max_ticks``); every tick then
    reads a row of them. ``rescaled``: see :func:`sigmoid_beta`.
    """

    def __init__(self, source: np.ndarray, target: np.ndarray, cartesian: np.ndarray,
                 min_ticks: int = DEFAULT_MIN_TICKS, max_ticks: int = DEFAULT_MAX_TICKS,
                 rescaled: bool = True) -> None:
        self.durations = blend_durations(np.asarray(target) - np.asarray(source), cartesian,
                                         min_ticks, max_ticks)
        self.ticks = 0
        self._last_tick = int(self.durations.max())
        self._schedule = sigmoid_beta(np.arange(self._last_tick + 1), self.durations,
                                      rescaled)                                   # S28
        self._complement = 1.0 - self._schedule
        self._schedule.flags.writeable = False
        self._complement.flags.writeable = False
        self.beta = self._schedule[0]
        self.source_weight = self._complement[0]
        """1 - beta at the current tick (the source's weight, read-only)."""

    @property
    def done(self) -> bool:
        return self.ticks >= self._last_tick

    def advance(self) -> np.ndarray:
        """Move to the next tick and return its beta (read-only)."""
        self.ticks += 1
        tick = min(self.ticks, self._last_tick)
        self.beta = self._schedule[tick]
        self.source_weight = self._complement[tick]
        return self.beta

    def mix(self, source: np.ndarray, target: np.ndarray) -> np.ndarray:
        """(1 - beta) source + beta target at the current tick (S27 / S29)."""
        mixed = self.source_weight * source
        mixed += self.beta * target
        return mixed

    def mix_ahead(self, source: np.ndarray, target: np.ndarray, n_ticks: int) -> np.ndarray:
        """(1 - beta) source + beta target at this tick and the next n [1 + n, C] (the
        reference and horizon samples of S27 / S29); source and target are [C] (held) or
        [1 + n, C]."""
        mixed = self._ahead(self._complement, n_ticks) * source
        mixed += self._ahead(self._schedule, n_ticks) * target
        return mixed

    def _ahead(self, rows: np.ndarray, n_ticks: int) -> np.ndarray:
        """The rows of this tick and the next n [1 + n, C]."""
        first = self.ticks
        if first + n_ticks <= self._last_tick:
            return rows[first:first + n_ticks + 1]
        # Past the end of the blend every row is the last one (progress clipped to 1).
        return rows[np.minimum(np.arange(first, first + n_ticks + 1), self._last_tick)]
