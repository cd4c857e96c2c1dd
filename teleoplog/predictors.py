"""The predictor interface of the replay loop, the baselines, and the factory.

Every 100 Hz tick the replay loop calls ``step(now_ns, new_observations, tau_b_ns)`` with the
packets received since the previous tick (sorted by send stamp by the receiver; with a
jittery forward delay most of them are older than one received at an earlier tick: the
paper's N(750 ms, 100 ms) spreads packets sent 10 ms apart over 0.2 s) and gets a
:class:`PredictorOutput`. Three kinds:

- ``"delayed"``: the latest received observation y(t - tau_f) (no compensation);
- ``"constant-velocity"``: the latest observation extrapolated by tau_f + tau_b at the
  velocity of the last observations;
- ``"promp"``: the prescient predictor of Appendix IV (S17-S29),
  :class:`teleoplog.promp.prescient.PrescientPredictor`.

Common rules: ``reference`` is None only until the first (finite) observation arrives;
observations with NaN or infinite values are skipped and counted (``skipped_non_finite``);
an observation whose send stamp was already seen is a duplicate, skipped and counted; one
older than the latest (out of order) does not change the delayed signal, but the ProMP still
conditions on it. ``horizon`` holds the references of the next ``horizon_ticks`` ticks (what
to use if the next steps bring nothing).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.timebase import NS_PER_S, TICK_NS

if TYPE_CHECKING:
    from teleoplog.promp.model import ProMPModel

PREDICTOR_KINDS = ("promp", "delayed", "constant-velocity")
ALPHA_MODES = ("likelihood", "continuous", "discrete")
MODES = ("idle", "delayed", "recognising", "prescient", "fallback")
"""idle: no observation yet, or no motion in progress (reference = delayed observation);
delayed: a delayed-only reference (the delayed baseline; or the prescient predictor handing
back to the delayed signal at the end of a motion, S29 blend); recognising: a motion has
started and its first observations are being collected (S17); prescient: the reference is
the prediction (S26), blended in from the delayed signal (S27); fallback: the observations
left the learned distribution, back to the delayed signal (S29)."""


@dataclass
class Observation:
    """One received packet, already re-ordered by the receiver."""

    send_ns: int
    """Operator time stamp: the sample's time on the operator clock."""
    receive_ns: int
    """Robot clock when received (tau_f = receive_ns - send_ns, S8)."""
    values: np.ndarray
    """float64[C] on the predictor's channels."""


@dataclass
class PredictorOutput:
    """What a predictor gives the controller at one tick."""

    reference: np.ndarray | None
    """float64[C]: the reference for the controller (after blending); None until the first
    observation."""
    delayed: np.ndarray | None
    """The latest received observation y(t - tau_f)."""
    predicted: np.ndarray | None
    """The raw prediction y_hat(t + tau_b) before blending (None when not predicting)."""
    horizon: np.ndarray | None
    """float64[H, C]: the references of the H ticks after this one."""
    mode: str
    task: str | None
    task_distances: dict[str, float]
    alpha: float | None
    beta: np.ndarray
    """float64[C] in [0, 1]: the weight of the prediction in the reference."""
    tau_f_ns: int | None
    """The forward delay of the latest observation (receive - send, S8)."""
    tau_b_ns: int


@dataclass(frozen=True)
class PredictorConfig:
    """Options of the predictors (defaults are the paper's numbers where it gives them).

    horizon_ticks: samples in ``horizon`` (S26's "remaining samples"); recognition_window_ns:
    how much motion (send-time span after the onset) T_obs covers before S17 decides (the
    paper: "about 1 s"; 0.5 s here, see docs/predictor.md), with at least
    min_recognition_observations observations; cartesian_noise_std (m) and
    posture_noise_std (rad): the observation accuracy Sigma_y* of S19; alpha_mode:
    "likelihood" (maximum posterior), "continuous" (S18's objective, minimised over a range)
    or "discrete" (S18: alpha in S_alpha,k); refit_interval_ns: how often alpha and the task
    are re-checked; alpha_tolerance: the relative change of alpha that triggers a
    re-conditioning; task_switch_ratio: switch task when another task's S17 distance (each
    task at its best alpha) falls below this fraction of the current one's (None: never
    switch); fallback_margin (m): S29's 5 cm added to the learned standard deviation;
    fallback_channels: the channels checked (None: the hands' x, y, z); blend_min_ticks /
    blend_max_ticks: clamp of S28's Delta y_n; rest_duration_ns: how long the end-effectors
    must stay below the onset speed for the motion to have ended; min_motion_m: during
    recognition, a rest ends the motion only if no end-effector is this far from where the
    motion started (a twitch; otherwise it is a pause inside the motion, which only a rest
    longer than max_pause_ns ends); end_phase: the phase after which a rest ends a
    predicted motion (before it, only a rest longer than max_pause_ns does);
    joint_covariance: condition with the cross-channel weight covariance (needs a model
    trained with it); constant_velocity_window_ns: the velocity window of the
    constant-velocity baseline.
    """

    horizon_ticks: int = 50
    recognition_window_ns: int = NS_PER_S // 2
    min_recognition_observations: int = 10
    cartesian_noise_std: float = 0.002
    posture_noise_std: float = 0.005
    alpha_mode: str = "likelihood"
    refit_interval_ns: int = NS_PER_S // 2
    alpha_tolerance: float = 0.01
    task_switch_ratio: float | None = 0.7
    fallback_margin: float = 0.05
    fallback_channels: tuple[str, ...] | None = None
    blend_min_ticks: int = 10
    blend_max_ticks: int = 100
    rest_duration_ns: int = 300_000_000
    min_motion_m: float = 0.005
    end_phase: float = 1.0
    max_pause_ns: int = 3 * NS_PER_S
    joint_covariance: bool = False
    constant_velocity_window_ns: int = 100_000_000

    def __post_init__(self) -> None:
        if self.horizon_ticks < 0:
            raise ConfigError(f"horizon_ticks must be >= 0, got {self.horizon_ticks}")
        if self.recognition_window_ns <= 0 or self.min_recognition_observations < 1:
            raise ConfigError("the recognition window and observation count must be positive")
        if not (self.cartesian_noise_std > 0 and self.posture_noise_std > 0):
            raise ConfigError("observation noise standard deviations must be positive")
        if self.alpha_mode not in ALPHA_MODES:
            raise ConfigError(f"alpha_mode must be one of {', '.join(ALPHA_MODES)}, "
                              f"got {self.alpha_mode!r}")
        if not 1 <= self.blend_min_ticks <= self.blend_max_ticks:
            raise ConfigError("need 1 <= blend_min_ticks <= blend_max_ticks")
        if self.min_motion_m < 0:
            raise ConfigError(f"min_motion_m must be >= 0, got {self.min_motion_m}")
        if self.fallback_margin < 0 or self.rest_duration_ns <= 0 or self.refit_interval_ns <= 0:
            raise ConfigError("fallback margin, rest duration and refit interval must be "
                              "positive")
        if self.task_switch_ratio is not None and not 0 < self.task_switch_ratio <= 1:
            raise ConfigError("task_switch_ratio must be in (0, 1] or None")
        if self.constant_velocity_window_ns <= 0:
            raise ConfigError("the constant-velocity window must be positive")


class Predictor(Protocol):
    """What the replay loop drives every tick."""

    channels: tuple[str, ...]

    def reset(self) -> None: ...

    def step(self, now_ns: int, new_observations: list[Observation],
             tau_b_ns: int) -> PredictorOutput: ...


@dataclass
class ObservationCounters:
    """Observations a predictor did not use as they came."""

    skipped_non_finite: int = 0
    duplicates: int = 0
    out_of_order: int = 0


@dataclass
class ObservationFilter:
    """Shared packet hygiene: drops non-finite and duplicate observations, flags order."""

    n_channels: int
    counters: ObservationCounters = field(default_factory=ObservationCounters)
    latest: Observation | None = None
    _seen: set[int] = field(default_factory=set)

    def reset(self) -> None:
        self.counters = ObservationCounters()
        self.latest = None
        self._seen = set()

    def accept(self, observation: Observation) -> tuple[np.ndarray, bool] | None:
        """(values, in_order) of a usable observation, or None if it is to be skipped."""
        values = np.asarray(observation.values, dtype=np.float64)
        if values.shape != (self.n_channels,):
            raise ConfigError(f"an observation has shape {values.shape}, expected "
                              f"({self.n_channels},) values on the predictor's channels")
        # The sum of squares is finite only if every value is (a huge value may overflow
        # it: then the values are checked one by one).
        if not math.isfinite(values @ values) and not np.isfinite(values).all():
            self.counters.skipped_non_finite += 1
            return None
        stamp = int(observation.send_ns)
        if stamp in self._seen:
            self.counters.duplicates += 1
            return None
        self._seen.add(stamp)
        in_order = self.latest is None or stamp > self.latest.send_ns
        if in_order:
            self.latest = Observation(stamp, int(observation.receive_ns), values)
        else:
            self.counters.out_of_order += 1
        return values, in_order

    @property
    def tau_f_ns(self) -> int | None:
        return None if self.latest is None else self.latest.receive_ns - self.latest.send_ns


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
            return empty_output("idle", c, tau_b_ns)
        reference = latest.values.copy()
        return PredictorOutput(
            reference=reference, delayed=latest.values.copy(), predicted=None,
            horizon=np.tile(reference, (self.config.horizon_ticks, 1)), mode="delayed",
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
            return empty_output("idle", c, tau_b_ns)
        velocity = self._velocity()
        horizon_ticks = self.config.horizon_ticks
        if velocity is None:
            reference = latest.values.copy()
            return PredictorOutput(
                reference=reference, delayed=latest.values.copy(), predicted=None,
                horizon=np.tile(reference, (horizon_ticks, 1)), mode="delayed", task=None,
                task_distances={}, alpha=None, beta=np.zeros(c),
                tau_f_ns=self.filter.tau_f_ns, tau_b_ns=tau_b_ns)
        lead_s = (now_ns - latest.send_ns + tau_b_ns) / NS_PER_S
        leads = lead_s + np.arange(horizon_ticks + 1) * (TICK_NS / NS_PER_S)
        samples = latest.values + np.multiply.outer(leads, velocity)
        return PredictorOutput(
            reference=samples[0].copy(), delayed=latest.values.copy(),
            predicted=samples[0].copy(), horizon=samples[1:], mode="prescient", task=None,
            task_distances={}, alpha=None, beta=np.ones(c), tau_f_ns=self.filter.tau_f_ns,
            tau_b_ns=tau_b_ns)


def empty_output(mode: str, n_channels: int, tau_b_ns: int) -> PredictorOutput:
    """The output before the first observation: no reference yet."""
    return PredictorOutput(reference=None, delayed=None, predicted=None, horizon=None,
                           mode=mode, task=None, task_distances={}, alpha=None,
                           beta=np.zeros(n_channels), tau_f_ns=None, tau_b_ns=tau_b_ns)


def make_predictor(kind: str, model: ProMPModel | None,
                   config: PredictorConfig | None = None,
                   channels: tuple[str, ...] | None = None) -> Predictor:
    """A predictor of ``kind`` ("promp", "delayed" or "constant-velocity").

    The baselines take their channels from ``model`` if given, else from ``channels``
    (default: the 20 reference channels).
    """
    config = config or PredictorConfig()
    if kind not in PREDICTOR_KINDS:
        raise ConfigError(f"unknown predictor {kind!r} (choose from {', '.join(PREDICTOR_KINDS)})")
    if kind == "promp":
        if model is None:
            raise ConfigError("the promp predictor needs a trained model (teleoplog train)")
        from teleoplog.promp.prescient import PrescientPredictor

        return PrescientPredictor(model, config)
    if channels is None:
        if model is not None:
            channels = model.channels
        else:
            from teleoplog.channels import REFERENCE_CHANNELS

            channels = REFERENCE_CHANNELS
    if kind == "delayed":
        return DelayedPredictor(channels, config)
    return ConstantVelocityPredictor(channels, config)
