"""The oracle: a perfect predictor from the first moment the design allows (Table S2's bound).

It is given the operator's true (non-delayed) trajectory. Until the first moment of
compensation it gives the delayed signal, as the ProMP predictor does while it waits; from
then on it gives exactly the operator's value at the time the ProMP predicts for.

- The first moment: the motion's onset t0 is detected on the true trajectory with the
  segmentation the ProMP predictor uses online (:mod:`teleoplog.promp.segmentation`: the
  first sample whose end-effector speed exceeds the threshold, the training onset, which
  the online detector finds too, only later). Recognition (S17) needs the observations of
  ``recognition_window_ns`` after the onset, so compensation starts at the first tick at
  which an observation sent at or after t0 + recognition_window_ns has been received.
- The target: at tick t the ProMP's reference is the posterior mean at (t - t0) + tau_b
  (S26), i.e. the operator's input at t + tau_b, and its horizon the next ticks; the oracle
  gives y(t + tau_b) and y(t + tau_b + k tick), k = 1 ... H, linearly interpolated on the
  true trajectory (its first / last sample held outside it).
- Blended: by default the switch from the delayed signal to the truth is blended in like
  the ProMP's (S27, S28, the same :class:`~teleoplog.predict.blend.PolicyBlend` and
  options), because the blend is part of the design: a perfect predictor under the same
  design still cannot jump by the delay's displacement at once (the robot side would take
  the step). ``blended=False`` switches at once (the tests pin the truth with it).

After the switch it never hands back: a perfect prediction needs no fallback (S29) and no
end-of-motion hand-back. Only the first motion of the trajectory is considered.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.predict.blend import PolicyBlend
from teleoplog.predict.interface import (
    Mode,
    Observation,
    ObservationFilter,
    PredictorConfig,
    PredictorOutput,
    empty_output,
)
from teleoplog.promp.segmentation import SegmentationConfig, detect_motion
from teleoplog.promp.units import cartesian_mask
from teleoplog.timebase import TICK_NS


class OraclePredictor:
    """The delayed signal until the first moment of compensation, then the truth."""

    def __init__(self, channels: Sequence[str], truth_stamps_ns: np.ndarray,
                 truth_values: np.ndarray, config: PredictorConfig | None = None,
                 segmentation: SegmentationConfig | None = None, blended: bool = True) -> None:
        self.channels = tuple(channels)
        self.config = config = config or PredictorConfig()
        stamps = np.asarray(truth_stamps_ns, dtype=np.int64)
        values = np.asarray(truth_values, dtype=np.float64)
        if values.ndim != 2 or values.shape != (len(stamps), len(self.channels)) \
                or len(stamps) < 2 or np.any(np.diff(stamps) <= 0):
            raise ConfigError("the oracle needs a true trajectory of at least 2 samples with "
                              "increasing stamps on the predictor's channels")
        self._stamps, self._values = stamps, values
        self.blended = blended
        detected = detect_motion(stamps, values, self.channels,
                                 segmentation or SegmentationConfig())
        self.onset_ns: int | None = None if detected is None else int(stamps[detected[0]])
        """t0: the motion's onset on the true trajectory (None: it never moves)."""
        self.first_send_ns: int | None = (None if self.onset_ns is None
                                          else self.onset_ns + config.recognition_window_ns)
        """S17: compensation starts once an observation sent at or after this arrived."""
        self._cartesian = cartesian_mask(self.channels)
        self._offsets = np.arange(1 + config.horizon_ticks, dtype=np.int64) * TICK_NS
        self.filter = ObservationFilter(len(self.channels))
        self.reset()

    def reset(self) -> None:
        """Back to before the first observation."""
        self.filter.reset()
        self.started_ns: int | None = None
        """The tick at which compensation started (None: not yet)."""
        self._blend: PolicyBlend | None = None
        self._blend_started = False

    def truth_at(self, times_ns: np.ndarray) -> np.ndarray:
        """The true trajectory at ``times_ns`` [n] (linear, ends held) [n, C]."""
        times = np.clip(np.asarray(times_ns, dtype=np.int64), self._stamps[0], self._stamps[-1])
        right = np.clip(np.searchsorted(self._stamps, times, side="left"), 1,
                        len(self._stamps) - 1)
        left = right - 1
        span = (self._stamps[right] - self._stamps[left]).astype(np.float64)
        weight = ((times - self._stamps[left]) / span)[:, None]
        return (1.0 - weight) * self._values[left] + weight * self._values[right]

    def step(self, now_ns: int, new_observations: list[Observation],
             tau_b_ns: int) -> PredictorOutput:
        """One tick: the delayed signal, or y(t + tau_b) and the next ticks' (S26)."""
        first = self.first_send_ns
        for observation in new_observations:
            accepted = self.filter.accept(observation)
            if accepted is not None and self.started_ns is None and first is not None \
                    and int(observation.send_ns) >= first:
                self.started_ns = now_ns                                    # S17's window
        latest = self.filter.latest
        c = len(self.channels)
        if latest is None:
            return empty_output(Mode.IDLE, c, tau_b_ns)
        delayed = latest.values
        horizon_ticks = self.config.horizon_ticks
        if self.started_ns is None:
            samples = np.tile(delayed, (1 + horizon_ticks, 1))
            return PredictorOutput(
                reference=samples[0], delayed=delayed.copy(), predicted=None,
                horizon=samples[1:], mode=Mode.DELAYED.value, task=None, task_distances={},
                alpha=None, beta=np.zeros(c), tau_f_ns=self.filter.tau_f_ns, tau_b_ns=tau_b_ns)
        truth = self.truth_at(now_ns + tau_b_ns + self._offsets)           # S26's target
        predicted = truth[0].copy()
        beta = np.ones(c)
        samples = truth
        if self.blended and self.started_ns == now_ns and self._blend is None \
                and not self._blend_started:                                # S27, S28
            self._blend = PolicyBlend(delayed, predicted, self._cartesian,
                                      self.config.blend_min_ticks, self.config.blend_max_ticks,
                                      self.config.blend_rescaled)
        if self._blend is not None:
            if self._blend_started:
                self._blend.advance()
            self._blend_started = True
            samples = self._blend.mix_ahead(delayed, truth, horizon_ticks)  # S27
            beta = self._blend.beta.copy()
            if self._blend.done:
                self._blend = None
        return PredictorOutput(
            reference=samples[0].copy(), delayed=delayed.copy(), predicted=predicted,
            horizon=samples[1:].copy(), mode=Mode.PRESCIENT.value, task=None,
            task_distances={}, alpha=None, beta=beta, tau_f_ns=self.filter.tau_f_ns,
            tau_b_ns=tau_b_ns)
