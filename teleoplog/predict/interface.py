"""The predictor interface: modes, observations, outputs, options, packet hygiene.

Every 100 Hz tick the replay loop calls ``step(now_ns, new_observations, tau_b_ns)`` with the
packets received since the previous tick (sorted by send stamp by the receiver; with a
jittery forward delay most of them are older than one received at an earlier tick: the
paper's N(750 ms, 100 ms) spreads packets sent 10 ms apart over 0.2 s) and gets a
:class:`PredictorOutput`. The predictors themselves are in :mod:`teleoplog.predict.baselines`
(with :mod:`teleoplog.predict.factory`) and :mod:`teleoplog.promp.prescient` (the ProMP
predictor); all depend on this module, which depends on none of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Protocol

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.predict.preset_names import PRESETS
from teleoplog.timebase import NS_PER_S

ALPHA_MODES = ("likelihood", "continuous", "discrete")
DISTANCE_SCALES = ("channel-std", "none")
FALLBACK_BOUNDS = ("std", "variance")


class Mode(StrEnum):
    """The predictor's mode at a tick (its value is what outputs and logs hold).

    The transitions between them are :mod:`teleoplog.promp.transitions`.
    """

    IDLE = "idle"
    """No observation yet, or no motion in progress (reference = delayed observation)."""
    DELAYED = "delayed"
    """A delayed-only reference: the delayed baseline, or the prescient predictor handing
    back to the delayed signal at the end of a motion (S29's blend)."""
    RECOGNISING = "recognising"
    """A motion has started; its first observations are being collected (S17)."""
    PRESCIENT = "prescient"
    """The reference is the prediction (S26), blended in from the delayed signal (S27)."""
    FALLBACK = "fallback"
    """The observations left the learned distribution: back to the delayed signal (S29)."""


MODES = tuple(m.value for m in Mode)
IDLE, DELAYED, RECOGNISING, PRESCIENT, FALLBACK = (
    Mode.IDLE, Mode.DELAYED, Mode.RECOGNISING, Mode.PRESCIENT, Mode.FALLBACK)
"""The modes as module names, for the per-tick comparisons: a member looked up on the Enum
class costs about 10 times a global name."""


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
    """A :class:`Mode`'s value."""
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
    """Options of the predictors, each with the equation it belongs to.

    The defaults are the project's (docs/predictor.md); :meth:`paper` gives the paper's
    S17-S29 as printed (docs/architecture.md lists every difference).
    """

    horizon_ticks: int = 50
    """S26: how many of the "remaining samples" after the reference are given (one per
    tick, for ticks without a new reference)."""
    recognition_window_ns: int = NS_PER_S // 2
    """S17: the send-time span T_obs after the onset before the task is recognised (the
    paper: "about 1 s"; 0.5 s here, docs/predictor.md)."""
    min_recognition_observations: int = 10
    """S17: at least this many observations n_obs in T_obs."""
    cartesian_noise_std: float = 0.002
    """S19: the observation accuracy Sigma_y* on Cartesian channels (m, a std)."""
    posture_noise_std: float = 0.005
    """S19: the observation accuracy Sigma_y* on postural channels (rad, a std)."""
    alpha_mode: str = "likelihood"
    """S18: "discrete" (S18: alpha in S_alpha,k), "continuous" (S18's objective minimised
    over a range) or "likelihood" (the maximum posterior of alpha under the ProMP)."""
    distance_scale: str = "channel-std"
    """S17, S18: "channel-std" divides each channel's |y - Phi mu| by the channel's standard
    deviation over the training motions and averages (metres and radians on one scale);
    "none": the plain absolute differences of S17 as printed (averaged: same argmin)."""
    re_recognition: bool = True
    """Beyond the paper: every ``refit_interval_ns`` re-estimate alpha (S18) and compare
    the tasks again (S17 at each task's best alpha) on all observations so far."""
    refit_interval_ns: int = NS_PER_S // 2
    """Re-recognition: how often alpha and the task are re-checked; also how long a rescued
    reading must hold before another rescue is tried."""
    alpha_tolerance: float = 0.01
    """Re-recognition: the relative change of alpha that triggers a re-conditioning
    (S19-S22 on all observations)."""
    task_switch_ratio: float | None = 0.7
    """Re-recognition: switch task when another task's S17 distance (each task at its best
    alpha) falls below this fraction of the current one's (None: never switch)."""
    rescue_search: bool = True
    """Beyond the paper: before S29 falls back, look for another task, or the same task at
    another speed, that keeps every observation so far inside its learned distribution."""
    silent_stream_hand_back: bool = True
    """Beyond the paper: a predicted motion falls back to the delayed signal (S29's blend)
    when no observation arrived for longer than the horizon covers."""
    fallback_margin: float = 0.05
    """S29: the threshold Delta_sigma is the learned spread plus this margin (m; 5 cm)."""
    fallback_bound: str = "std"
    """S29: the learned spread in Delta_sigma: "std" (the standard deviation, which has the
    unit of the margin) or "variance" (as printed: "the learned variance plus 5 cm")."""
    fallback_channels: tuple[str, ...] | None = None
    """S29: the channels checked (None: the hands' x, y, z, as in the paper)."""
    blend_min_ticks: int = 10
    """S28: the lower clamp of Delta y_n in ticks (the paper: none, i.e. 1)."""
    blend_max_ticks: int = 100
    """S28: the upper clamp of Delta y_n in ticks (the paper: none)."""
    blend_rescaled: bool = True
    """S28: rescale the sigmoid to exactly 0 at i = 0 and 1 at i = Delta y_n (False: the
    raw sigmoid, 0.0025 ... 0.9975, then 1 when the blend ends)."""
    rest_duration_ns: int = 300_000_000
    """Motion end (ours): how long the end-effectors must stay below the onset speed for
    the motion to have ended."""
    min_motion_m: float = 0.005
    """Motion end (ours): during recognition, a rest ends the motion only if no
    end-effector is this far from where the motion started (a twitch; otherwise it is a
    pause inside the motion, which only a rest longer than ``max_pause_ns`` ends)."""
    end_phase: float = 1.0
    """Motion end (ours): the phase (S23) after which a rest ends a predicted motion
    (before it, only a rest longer than ``max_pause_ns`` does)."""
    max_pause_ns: int = 3 * NS_PER_S
    """Motion end (ours): a rest this long ends any motion."""
    joint_covariance: bool = False
    """S19-S22 beyond the paper: condition with the cross-channel weight covariance (needs
    a model trained with it)."""
    constant_velocity_window_ns: int = 100_000_000
    """The constant-velocity baseline's velocity window (not the paper's predictor)."""

    def __post_init__(self) -> None:
        if self.horizon_ticks < 0:
            raise ConfigError(f"horizon_ticks must be >= 0, got {self.horizon_ticks}")
        if self.recognition_window_ns <= 0 or self.min_recognition_observations < 1:
            raise ConfigError("the recognition window and observation count must be positive")
        if not (self.cartesian_noise_std > 0 and self.posture_noise_std > 0):
            raise ConfigError("observation noise standard deviations must be positive")
        for name, value, known in (("alpha_mode", self.alpha_mode, ALPHA_MODES),
                                   ("distance_scale", self.distance_scale, DISTANCE_SCALES),
                                   ("fallback_bound", self.fallback_bound, FALLBACK_BOUNDS)):
            if value not in known:
                raise ConfigError(f"{name} must be one of {', '.join(known)}, got {value!r}")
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

    @classmethod
    def paper(cls, **overrides: Any) -> PredictorConfig:
        """The paper's S17-S29 as printed (:data:`PAPER_PREDICTOR_OPTIONS`), then
        ``overrides``."""
        return cls(**{**PAPER_PREDICTOR_OPTIONS, **overrides})

    @classmethod
    def preset(cls, name: str, **overrides: Any) -> PredictorConfig:
        """The options of preset ``name`` ("default" or "paper"), then ``overrides``."""
        return cls(**{**preset_predictor_options(name), **overrides})


PAPER_PREDICTOR_OPTIONS: dict[str, Any] = {
    "recognition_window_ns": NS_PER_S,        # S17: recognition "takes about 1 s"
    "alpha_mode": "discrete",                 # S18: alpha in S_alpha,k
    "distance_scale": "none",                 # S17, S18: plain |y - Phi mu|
    "re_recognition": False,                  # S17 once, S18 once
    "rescue_search": False,                   # S29 falls back at once
    "silent_stream_hand_back": False,         # S29 only on divergence
    "fallback_bound": "variance",             # S29: "learned variance plus 5 cm"
    "blend_min_ticks": 1,                     # S28: i = 0 ... Delta y_n, no clamp
    "blend_max_ticks": 1_000_000,
    "blend_rescaled": False,                  # S28: the raw sigmoid
}
"""The :class:`PredictorConfig` fields the paper preset changes (every other field is
either the paper's already or a choice the paper leaves open)."""


def preset_predictor_options(name: str) -> dict[str, Any]:
    """The :class:`PredictorConfig` options of a preset ("default": none changed)."""
    if name not in PRESETS:
        raise ConfigError(f"unknown preset {name!r} (choose from {', '.join(PRESETS)})")
    return dict(PAPER_PREDICTOR_OPTIONS) if name == "paper" else {}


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


def empty_output(mode: Mode, n_channels: int, tau_b_ns: int) -> PredictorOutput:
    """The output before the first observation: no reference yet."""
    return PredictorOutput(reference=None, delayed=None, predicted=None, horizon=None,
                           mode=Mode(mode).value, task=None, task_distances={}, alpha=None,
                           beta=np.zeros(n_channels), tau_f_ns=None, tau_b_ns=tau_b_ns)


