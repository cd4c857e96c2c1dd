"""The baseline predictors: the delayed signal, and its constant-velocity extrapolation.

Every 100 Hz tick the replay loop calls ``step(now_ns, new_observations, tau_b_ns)`` and gets
a :class:`~teleoplog.predict.interface.PredictorOutput` (the interface:
:mod:`teleoplog.predict.interface`; the factory: :mod:`teleoplog.predict.factory`):

- ``"delayed"``: the latest received observation y(t - tau_f) (no compensation);
- ``"constant-velocity"``: the latest observation extrapolated by tau_f + tau_b at the
  velocity of the last observations.

Common rules (the ProMP predictor follows them too): ``reference`` is None only until the
first (finite) observation arrives; observations with NaN or infinite values are skipped and
counted (``skipped_non_finite``); an observation whose send stamp was already seen is a
duplicate, skipped and counted; one older than the latest (out of order) does not change the
delayed signal, but the ProMP still conditions on it. ``horizon`` holds the references of the
next ``horizon_ticks`` ticks (what to use if the next steps bring nothing).
"""

from __future__ import annotations

from collections import deque

import numpy as np

from teleoplog.predict.interface import (
    Mode,
    Observation,
    ObservationFilter,
    PredictorConfig,
    PredictorOutput,
    empty_output,
)
from teleoplog.timebase import NS_PER_S, TICK_NS


class DelayedPredictor:
    """The delayed baseline: the reference is the latest received observation."""

    def __init__(self, channels: tuple[str, ...], config: PredictorConfig | None = None) -> None:
        self.channels = tuple(channels)
        self.config = config or PredictorConfig()
        self.filter = ObservationFilter(len(self.channels))

    def reset(self) -> None:
        self.filter.reset()

    def step(self, now_ns: int, new_observations: list[Observation],
             tau_b_ns: int) -> PredictorOutput:
        for observation in new_observations:
            self.filter.accept(observation)
        latest = self.filter.latest
        c = len(self.channels)
        if latest is None:
            return empty_output(Mode.IDLE, c, tau_b_ns)
        reference = latest.values.copy()
        return PredictorOutput(
            reference=reference, delayed=latest.values.copy(), predicted=None,
            horizon=np.tile(reference, (self.config.horizon_ticks, 1)), mode=Mode.DELAYED.value,
            task=None, task_distances={}, alpha=None, beta=np.zeros(c),
            tau_f_ns=self.filter.tau_f_ns, tau_b_ns=tau_b_ns)


class ConstantVelocityPredictor:
    """Extrapolates the latest observation by tau_f + tau_b at the recent velocity.

    The velocity is the backward difference between the latest observation and the latest
    one at least ``constant_velocity_window_ns`` older (or the oldest kept, if none is).
    The prediction for tick t is y_k + v ((t - s_k) + tau_b), s_k the latest send stamp:
    (t - s_k) is tau_f plus the time since the packet arrived.
    """

    def __init__(self, channels: tuple[str, ...], config: PredictorConfig | None = None) -> None:
        self.channels = tuple(channels)
        self.config = config or PredictorConfig()
        self.filter = ObservationFilter(len(self.channels))
        self._recent: deque[tuple[int, np.ndarray]] = deque()

    def reset(self) -> None:
        self.filter.reset()
        self._recent.clear()

    def _velocity(self) -> np.ndarray | None:
        if len(self._recent) < 2:
            return None
        stamp, values = self._recent[-1]
        window = self.config.constant_velocity_window_ns
        earlier_stamp, earlier_values = self._recent[0]
        for s, v in reversed(self._recent):
            if s <= stamp - window:
                earlier_stamp, earlier_values = s, v
                break
        return (values - earlier_values) * (NS_PER_S / (stamp - earlier_stamp))

    def step(self, now_ns: int, new_observations: list[Observation],
             tau_b_ns: int) -> PredictorOutput:
        window = self.config.constant_velocity_window_ns
        for observation in new_observations:
            accepted = self.filter.accept(observation)
            if accepted is not None and accepted[1]:
                self._recent.append((int(observation.send_ns), accepted[0]))
                while len(self._recent) > 2 and self._recent[1][0] <= \
                        self._recent[-1][0] - window:
                    self._recent.popleft()
        latest = self.filter.latest
        c = len(self.channels)
        if latest is None:
            return empty_output(Mode.IDLE, c, tau_b_ns)
        velocity = self._velocity()
        horizon_ticks = self.config.horizon_ticks
        if velocity is None:
            reference = latest.values.copy()
            return PredictorOutput(
                reference=reference, delayed=latest.values.copy(), predicted=None,
                horizon=np.tile(reference, (horizon_ticks, 1)), mode=Mode.DELAYED.value, task=None,
                task_distances={}, alpha=None, beta=np.zeros(c),
                tau_f_ns=self.filter.tau_f_ns, tau_b_ns=tau_b_ns)
        lead_s = (now_ns - latest.send_ns + tau_b_ns) / NS_PER_S
        leads = lead_s + np.arange(horizon_ticks + 1) * (TICK_NS / NS_PER_S)
        samples = latest.values + np.multiply.outer(leads, velocity)
        return PredictorOutput(
            reference=samples[0].copy(), delayed=latest.values.copy(),
            predicted=samples[0].copy(), horizon=samples[1:], mode=Mode.PRESCIENT.value, task=None,
            task_distances={}, alpha=None, beta=np.ones(c), tau_f_ns=self.filter.tau_f_ns,
            tau_b_ns=tau_b_ns)


