"""The prescient predictor: recognise, time-modulate, condition, anticipate, blend.

At every tick (Appendix IV-C to IV-G):

1. each new observation (send stamp s, values y) is checked (finite, not a duplicate) and
   inserted, in send-stamp order (S8), into the recent observations, which give the
   end-effector speed at each stamp as training does; while no motion is in progress, the
   first stamp whose speed exceeds the threshold is the motion onset t0
   (:mod:`teleoplog.promp.segmentation`). Under jitter most observations arrive out of
   order, so the onset is often found after later ones: the motion then holds every
   observation received from t0 on, and while recognising, an earlier onset revealed by
   observations arriving late replaces it (S23's t* = s - t0 then means what it did in
   training);
2. once the first observations span ``recognition_window_ns`` after the onset, the task
   k_hat minimising the S17 distance is recognised, alpha is estimated (S18), the task's
   ProMPs are conditioned on those observations (S19-S22) and the reference starts to blend
   from the delayed signal to the prediction (S27, S28);
3. afterwards, each new observation conditions the ProMPs at t* = s - t0 (S23), with a
   rank-1 update per observation (batched over channels; never a re-fit), updates the
   running S17 distances, and is checked against the learned distribution: leaving the
   learned mean by more than the learned standard deviation + 5 cm on a hand coordinate
   switches to the delayed signal (fallback, S29);
4. the reference is the posterior mean at (t - t0) + tau_b (S26) and the horizon the
   following samples, one per tick;
5. a predicted motion hands back to the delayed signal when it ends (a rest at its end, or
   a long pause), and also when the stream falls silent for longer than the horizon covers
   (:meth:`PrescientPredictor.silence_limit_ns`): without observations no rest can be seen
   and the posterior is no longer corrected, so the reference would stay on the learned
   mean, away from the operator's last pose, for as long as the silence lasts (S29).

The modes and the transitions between them are :mod:`teleoplog.promp.transitions`.

Beyond the paper, each a :class:`~teleoplog.predict.interface.PredictorConfig` option (the paper
preset turns them off): ``re_recognition``, every ``refit_interval_ns`` alpha is
re-estimated on all observations so far and the tasks compared again, each at its best time
modulation (with hysteresis); ``rescue_search``, before S29 falls back, another task, or
the same task at another speed, that keeps every observation so far inside its learned
distribution is looked for; ``silent_stream_hand_back`` (step 5's silent stream). A change
of alpha or task re-conditions the new prior on all observations at once (closed form from
sufficient statistics) and blends from the previous reference to the new prediction.
During recognition a pause does not end a motion that has moved (only a twitch's rest
does).
"""

from __future__ import annotations

from bisect import bisect_left
from dataclasses import dataclass, field

import numpy as np

from teleoplog.channels import HAND_CHANNELS
from teleoplog.errors import ConfigError
from teleoplog.predict.blend import PolicyBlend
from teleoplog.predict.interface import (
    PRESCIENT,
    RECOGNISING,
    Mode,
    Observation,
    ObservationCounters,
    ObservationFilter,
    PredictorConfig,
    PredictorOutput,
    empty_output,
)
from teleoplog.promp.anticipation import anticipation_time, phase_of, phases_at, phases_at_rates
from teleoplog.promp.conditioning import ChannelwisePosterior, JointPosterior
from teleoplog.promp.model import ProMPModel
from teleoplog.promp.recognition import ModulatedDistances, RunningDistances, TaskBank, recognise
from teleoplog.promp.segmentation import StampOrderedSpeeds
from teleoplog.promp.task_model import TaskModel
from teleoplog.promp.task_posterior import (
    condition_task,
    estimate_task_alpha,
    task_covariance_factors,
)
from teleoplog.promp.time_grid import TimeGridTable
from teleoplog.promp.time_modulation import CONTINUOUS_SPAN
from teleoplog.promp.transitions import Event, Situation, next_event
from teleoplog.promp.units import cartesian_mask
from teleoplog.timebase import NS_PER_S, TICK_NS

ALPHA_GRID_POINTS = 15
"""Time modulations tried per task when the tasks are compared again (refits, S29)."""
INSIDE_GRID_POINTS = 41
"""Time modulations tried when the observations left the learned distribution (S29)."""
INSIDE_SEARCH_POINTS = 60
"""Observations (evenly subsampled) on which those time modulations are compared."""


@dataclass
class _Blend:
    """A blend in progress: from ``source`` (frozen, or None = the live delayed signal)
    towards the prediction (``to_prediction``) or the delayed signal."""

    blend: PolicyBlend
    source: np.ndarray | None
    to_prediction: bool
    source_weight: np.ndarray
    """The weight of the prediction in the source (0 for the delayed signal)."""
    source_rest: np.ndarray
    """1 - source_weight."""
    started: bool = False


@dataclass(frozen=True)
class _Reading:
    """Per-time quantities of one reading of the motion (a task at a time modulation),
    on the tick grid since the onset (:mod:`teleoplog.promp.time_grid`)."""

    task_index: int
    alpha: float
    basis: TimeGridTable
    """phi(v) rows [m] at v = alpha t / T_k (S23)."""
    bounds: TimeGridTable
    """The S29 test's rows [2, F]: the learned mean and Delta_sigma on the fallback
    channels."""


@dataclass
class _Motion:
    """One detected motion, from its onset."""

    onset_ns: int
    modulated_distances: ModulatedDistances
    """The tasks compared at their best speeds on the observations so far (refits, S29)."""
    stamps: list[int] = field(default_factory=list)
    values: list[np.ndarray] = field(default_factory=list)
    last_moving_ns: int = 0
    task_index: int | None = None
    alpha: float | None = None
    posterior: ChannelwisePosterior | JointPosterior | None = None
    last_refit_ns: int = 0
    diverged: bool = False
    """An observation left the recognised task's learned distribution (S29's trigger)."""
    last_rescue_ns: int = -(2**62)
    """When a divergence was last resolved by another task or speed."""
    reading: _Reading | None = None

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(seconds since onset [n], values [n, C]) of the observations so far."""
        t_s = (np.array(self.stamps, dtype=np.int64) - self.onset_ns) / NS_PER_S
        return t_s, np.array(self.values)


class PrescientPredictor:
    """The ProMP predictor of Appendix IV behind the :class:`Predictor` interface."""

    def __init__(self, model: ProMPModel, config: PredictorConfig | None = None) -> None:
        self.model = model
        self.config = config = config or PredictorConfig()
        self.channels = model.channels
        if config.joint_covariance and not model.has_joint_covariance:
            raise ConfigError("joint_covariance needs a model trained with the joint "
                              "covariance (teleoplog train --joint-covariance)")
        self._cartesian = cartesian_mask(self.channels)
        self._groups = model.segmentation.groups(self.channels)
        self._speed_threshold = model.segmentation.speed_threshold
        self._velocity_window = model.segmentation.velocity_window_ns
        wanted = config.fallback_channels or tuple(c for c in self.channels
                                                    if c in HAND_CHANNELS)
        position = {c: i for i, c in enumerate(self.channels)}
        missing = [c for c in wanted if c not in position]
        if missing:
            raise ConfigError(f"fallback channels not in the model: {', '.join(missing)}")
        self._fallback_index = np.array([position[c] for c in wanted], dtype=np.intp)
        self._noise_var = np.where(self._cartesian, config.cartesian_noise_std,
                                   config.posture_noise_std) ** 2
        self._bank = TaskBank(model, scaled=config.distance_scale == "channel-std")
        index = self._fallback_index
        self._fallback_priors = [
            (np.ascontiguousarray(t.weight_mean[index]),
             np.ascontiguousarray(t.weight_cov[index]).reshape(len(index) * model.basis.n_basis,
                                                             -1))
            for t in model.tasks]
        self._factors: dict[str, np.ndarray] = {}
        all_alphas = np.concatenate([t.alphas for t in model.tasks])
        self._alpha_grid = np.geomspace(all_alphas.min() / CONTINUOUS_SPAN,
                                        all_alphas.max() * CONTINUOUS_SPAN, ALPHA_GRID_POINTS)
        self._inside_grid = np.geomspace(all_alphas.min() / CONTINUOUS_SPAN,
                                         all_alphas.max() * CONTINUOUS_SPAN, INSIDE_GRID_POINTS)
        self.filter = ObservationFilter(len(self.channels))
        self._ones = np.ones(len(self.channels))
        self._silence_limit_ns = max(config.horizon_ticks * TICK_NS, config.rest_duration_ns)
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget everything: back to idle, before the first observation."""
        self.filter.reset()
        self.mode = Mode.IDLE
        self._recent = StampOrderedSpeeds(self._groups, self._velocity_window)
        self._idle_from_ns: int | None = None
        """Onsets are looked for after this stamp (the newest when the last motion ended)."""
        self._motion: _Motion | None = None
        self._distances = RunningDistances(self._bank)
        self._blend: _Blend | None = None
        self._last_reference: np.ndarray | None = None
        self._last_beta = np.zeros(len(self.channels))
        self._last_arrival_ns: int | None = None

    @property
    def silence_limit_ns(self) -> int:
        """How long the stream may fall silent (no new observation received) before a
        predicted motion hands back to the delayed signal: the horizon's span, which S26
        gives the controller for the ticks without a new reference, and at least a rest
        (``rest_duration_ns``)."""
        return self._silence_limit_ns

    @property
    def counters(self) -> ObservationCounters:
        """Skipped (non-finite), duplicate and out-of-order observation counts."""
        return self.filter.counters

    @property
    def onset_ns(self) -> int | None:
        """The send stamp t0 of the motion in progress (S23's origin), None when idle."""
        return None if self._motion is None else self._motion.onset_ns

    @property
    def task(self) -> TaskModel | None:
        motion = self._motion
        if motion is None or motion.task_index is None:
            return None
        return self.model.tasks[motion.task_index]

    # ------------------------------------------------------------------ tick
    def step(self, now_ns: int, new_observations: list[Observation],
             tau_b_ns: int) -> PredictorOutput:
        """One tick: take the new observations, update the state, give the reference."""
        for observation in new_observations:
            accepted = self.filter.accept(observation)
            if accepted is not None:
                self._last_arrival_ns = now_ns
                self._observe(int(observation.send_ns), accepted[0])
        if self.filter.latest is None:
            return empty_output(Mode.IDLE, len(self.channels), tau_b_ns)
        self._update_mode(now_ns, tau_b_ns)
        return self._output(now_ns, tau_b_ns)

    def _observe(self, stamp: int, values: np.ndarray) -> None:
        """Take one observation (in any order, S8): the onset and rests from the speeds in
        send-stamp order, then the motion's observations (S17-S23, S29's trigger)."""
        threshold = self._speed_threshold
        moving = [s for s, speed in self._recent.add(stamp, values) if speed > threshold]
        motion = self._motion
        if motion is None:
            if self._idle_from_ns is not None:
                moving = [s for s in moving if s > self._idle_from_ns]
            if moving:                                                # ONSET
                self._start_motion(min(moving), max(moving))
            return
        if moving:
            motion.last_moving_ns = max(motion.last_moving_ns, max(moving))
        if stamp < motion.onset_ns:
            earlier = [s for s in moving if s < motion.onset_ns
                       and (self._idle_from_ns is None or s > self._idle_from_ns)]
            if earlier and self.mode is RECOGNISING:                 # EARLIER_ONSET
                self._start_motion(min(earlier), motion.last_moving_ns, motion)
            return
        self._add_observation(motion, stamp, values)

    def _start_motion(self, onset_ns: int, last_moving_ns: int,
                      previous: _Motion | None = None) -> None:
        """A motion from ``onset_ns``: the first stamp whose speed exceeds the threshold,
        possibly found after later observations (the onset of training, S17). Its
        observations are every one received from the onset on, in stamp order, and those
        of ``previous`` (the same motion, whose onset was found later, still recognising)."""
        motion = self._motion = _Motion(
            onset_ns=onset_ns, last_moving_ns=last_moving_ns,
            modulated_distances=ModulatedDistances(self._bank, self._alpha_grid))
        self._distances.reset()
        self.mode = Mode.RECOGNISING
        stamps, values = self._recent.since(onset_ns)
        if previous is not None:
            held = bisect_left(stamps, previous.onset_ns)
            stamps, values = stamps[:held] + previous.stamps, values[:held] + previous.values
        for stamp, value in zip(stamps, values, strict=True):
            self._add_observation(motion, stamp, value)

    def _add_observation(self, motion: _Motion, stamp: int, values: np.ndarray) -> None:
        """One observation of the motion (from its onset on): S17's running distances and,
        once prescient, S19-S23 and S29's trigger."""
        motion.stamps.append(stamp)
        motion.values.append(values)
        since_onset = stamp - motion.onset_ns
        self._distances.add(since_onset, values)
        if self.mode is PRESCIENT:
            reading = self._reading(motion)
            motion.posterior.condition(reading.basis.row(since_onset), values)  # S19-S23
            if self._fallback_index.size:                                   # S29's trigger
                bounds = reading.bounds.row(since_onset)                    # mean, Delta_sigma
                if (np.abs(values[self._fallback_index] - bounds[0]) > bounds[1]).any():
                    motion.diverged = True

    def _reading(self, motion: _Motion) -> _Reading:
        """The tabulated quantities of the motion's current task and alpha."""
        reading = motion.reading
        if reading is None or reading.task_index != motion.task_index \
                or reading.alpha != motion.alpha:
            task_index, alpha = motion.task_index, motion.alpha
            task = self.model.tasks[task_index]

            def basis_rows(times_ns: np.ndarray) -> np.ndarray:
                return self.model.basis(phases_at(times_ns, alpha, task.mean_duration_ns))

            def bound_rows(times_ns: np.ndarray) -> np.ndarray:
                return np.stack(self._fallback_bounds(task_index, basis_rows(times_ns)), axis=1)

            # From T_k / alpha on the phase is 1 (one tick more: clamped for sure).
            saturation_ns = task.mean_duration_ns / alpha + TICK_NS
            reading = motion.reading = _Reading(
                task_index, alpha, TimeGridTable(basis_rows, saturation_ns),
                TimeGridTable(bound_rows, saturation_ns))
        return reading

    def _diverges(self, task_index: int, phi: np.ndarray, values: np.ndarray) -> bool:
        """The S29 trigger: |y - mean| > std + margin on a fallback channel (prior, learned).

        ``phi`` [n, m] and ``values`` [n, C] of n observations.
        """
        if len(self._fallback_index) == 0:
            return False
        return self._excess(task_index, phi, values) > 0.0

    def _learned_spread(self, task_index: int,
                        phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """S29: the learned (prior) mean and spread on the fallback channels at phi
        [..., m]: ([..., F], [..., F]). The spread is the standard deviation
        (``fallback_bound`` "std") or, as printed, the variance."""
        mean_w, flat_cov = self._fallback_priors[task_index]       # [F, m], [F m, m]
        lead, m = phi.shape[:-1], phi.shape[-1]
        flat = phi.reshape(-1, m)                                   # [n, m]
        mean = flat @ mean_w.T                                      # [n, F]
        cov_phi = (flat @ flat_cov.T).reshape(len(flat), len(mean_w), m)  # [n, F, m]
        variance = np.maximum(np.einsum("nfi,ni->nf", cov_phi, flat), 0.0)
        spread = variance if self.config.fallback_bound == "variance" else np.sqrt(variance)
        return mean.reshape(*lead, -1), spread.reshape(*lead, -1)

    def _fallback_bounds(self, task_index: int,
                         phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The learned mean and the threshold Delta_sigma = spread + margin on the fallback
        channels at phi [n, m] (S29): ([n, F], [n, F])."""
        mean, spread = self._learned_spread(task_index, phi)
        return mean, spread + self.config.fallback_margin

    def _excess(self, task_index: int, phi: np.ndarray, values: np.ndarray) -> float:
        """The largest |y - mean| - Delta_sigma of n observations on the fallback
        channels (S29 fires when it is positive): phi [n, m], values [n, C]."""
        mean, limit = self._fallback_bounds(task_index, phi)
        return float(np.max(np.abs(values[:, self._fallback_index] - mean) - limit))

    def _alpha_inside(self, task_index: int, t_s: np.ndarray, y: np.ndarray) -> float | None:
        """The time modulation (on a grid) that keeps the observations farthest inside
        task k's learned distribution (S29's test), or None if none keeps them all in.

        The grid is searched on at most INSIDE_SEARCH_POINTS observations (evenly
        subsampled); the chosen alpha is then checked on all of them.
        """
        if len(self._fallback_index) == 0:
            return None
        task = self.model.tasks[task_index]
        keep = np.linspace(0, len(t_s) - 1, min(len(t_s), INSIDE_SEARCH_POINTS))
        keep = keep.round().astype(np.intp)
        rates = self._inside_grid / task.mean_duration_s
        phi = self.model.basis(phases_at_rates(rates, t_s[keep]))  # [A, n, m]
        mean, spread = self._learned_spread(task_index, phi)       # [A, n, F]
        excess = (np.abs(y[keep][:, self._fallback_index] - mean) - spread).max(axis=(1, 2))
        alpha = float(self._inside_grid[int(np.argmin(excess))])
        phases = phases_at(t_s, alpha, task.mean_duration_s)
        return None if self._diverges(task_index, self.model.basis(phases), y) else alpha

    def _situation(self, now_ns: int) -> Situation:
        """The conditions of the transitions at this tick (:mod:`~teleoplog.promp.transitions`)."""
        motion = self._motion
        latest = self.filter.latest.send_ns
        mode = self.mode
        pause = latest - motion.last_moving_ns
        phase = 0.0
        if mode is PRESCIENT:
            task = self.model.tasks[motion.task_index]
            phase = phase_of(latest - motion.onset_ns, motion.alpha, task.mean_duration_ns)
        return Situation(  # positional: a tick's cost (the fields in order)
            mode,                                                   # mode
            pause >= self.config.rest_duration_ns,                  # resting
            pause,                                                  # pause_ns
            mode is not RECOGNISING or self._has_moved(motion),     # moved
            latest - motion.onset_ns,                               # window_ns
            len(motion.stamps),                                     # n_observations
            motion.diverged,                                        # diverged
            now_ns - self._last_arrival_ns,                         # silence_ns
            self._silence_limit_ns,                                 # silence_limit_ns
            phase,                                                  # phase
            latest - motion.last_refit_ns,                          # since_refit_ns
            self._blend is not None)                                # blending

    def _update_mode(self, now_ns: int, tau_b_ns: int) -> None:
        """The event of this tick (:func:`~teleoplog.promp.transitions.next_event`), acted on."""
        if self._motion is None:
            return
        event = next_event(self._situation(now_ns), self.config)
        if event is None:
            return
        match event:
            case Event.TWITCH_ENDED | Event.HANDED_BACK | Event.FALLBACK_ENDED:
                self._end_motion()
            case Event.WINDOW_FULL:
                self._recognise(now_ns, tau_b_ns)
            case Event.DIVERGED:
                self._on_divergence(now_ns, tau_b_ns)
            case Event.SILENT:
                # No observation for longer than the horizon covers: no rest can be seen
                # and the posterior is not corrected any more, so the motion's end cannot
                # be told from the observations; back to the last observation (S29,
                # "fallback": as after a divergence, delayed until the motion ends at a rest).
                self._start_fallback()
            case Event.MOTION_ENDED:
                self._hand_back(Mode.DELAYED)
            case Event.REFIT_DUE:
                self._refit(now_ns, tau_b_ns)

    def _has_moved(self, motion: _Motion) -> bool:
        """Whether an end-effector is now at least ``min_motion_m`` from where the motion
        started (else the detected onset was a twitch or noise)."""
        delta = self.filter.latest.values - motion.values[0]
        return max(float(np.sqrt(np.dot(delta[g], delta[g]))) for g in self._groups) \
            >= self.config.min_motion_m

    def _end_motion(self) -> None:
        self._idle_from_ns = self.filter.latest.send_ns
        self._motion = None
        self.mode = Mode.IDLE

    def _estimate_alpha(self, task: TaskModel, t_s: np.ndarray, y: np.ndarray,
                        around: float | None = None) -> float:
        """alpha_hat by ``alpha_mode`` (S18 or its variants), shared with the offline
        forecasts (:func:`teleoplog.promp.task_posterior.estimate_task_alpha`)."""
        factors = self._cov_factors(task) if self.config.alpha_mode == "likelihood" else None
        return estimate_task_alpha(task, self.config.alpha_mode, t_s, y, self.model.basis,
                                   self._bank.inv_scales, self._noise_var, factors,
                                   around=around)

    def _cov_factors(self, task: TaskModel) -> np.ndarray:
        factors = self._factors.get(task.name)
        if factors is None:
            factors = self._factors[task.name] = task_covariance_factors(task)
        return factors

    def _condition_all(self, motion: _Motion, t_s: np.ndarray, y: np.ndarray) -> None:
        """A fresh posterior of the motion's task on all its observations (closed form,
        :func:`teleoplog.promp.task_posterior.condition_task`)."""
        motion.posterior = condition_task(self.model.tasks[motion.task_index], motion.alpha,
                                          t_s, y, self.model.basis, self._noise_var,
                                          self.config.joint_covariance)

    def _recognise(self, now_ns: int, tau_b_ns: int) -> None:
        """S17 on the first observations, then S18, S19-S23 and the S27 blend."""
        motion = self._motion
        t_s, y = motion.arrays()
        motion.task_index = recognise(self._distances.distances)            # S17
        task = self.model.tasks[motion.task_index]
        motion.alpha = self._estimate_alpha(task, t_s, y)                   # S18
        motion.last_refit_ns = self.filter.latest.send_ns
        phases = phases_at(t_s, motion.alpha, task.mean_duration_s)
        if self._diverges(motion.task_index, self.model.basis(phases), y):  # S29
            # S29 on the recognition window: alpha was estimated from the first part of
            # the motion; with rescue_search keep the task if another speed keeps the
            # observations inside it.
            alpha = self._alpha_inside(motion.task_index, t_s, y) \
                if self.config.rescue_search else None
            if alpha is None:
                self.mode = Mode.FALLBACK
                return
            motion.alpha = alpha
        self._condition_all(motion, t_s, y)
        self.mode = Mode.PRESCIENT
        predicted = self._predict(now_ns, tau_b_ns)[0]
        delayed = self.filter.latest.values
        source = None if self._blend is None else self._mix_current(delayed, predicted)
        self._new_blend(delayed if source is None else source, predicted, source,
                        to_prediction=True)

    def _refit(self, now_ns: int, tau_b_ns: int) -> None:
        """Re-check the task (hysteresis) and re-estimate alpha on all observations."""
        motion = self._motion
        motion.last_refit_ns = self.filter.latest.send_ns
        t_s, y = motion.arrays()
        task_index = motion.task_index
        ratio = self.config.task_switch_ratio
        if ratio is not None:
            distances = motion.modulated_distances(t_s, y)
            best = int(np.argmin(distances))
            if best != task_index and distances[best] < ratio * distances[task_index]:
                task_index = best
        task = self.model.tasks[task_index]
        if task_index == motion.task_index and self.config.alpha_mode == "discrete":
            return
        same_task = task_index == motion.task_index
        alpha = self._estimate_alpha(task, t_s, y, around=motion.alpha if same_task else None)
        if task_index == motion.task_index and \
                abs(alpha - motion.alpha) <= self.config.alpha_tolerance * motion.alpha:
            return
        previous = self._last_reference
        motion.task_index, motion.alpha = task_index, alpha
        self._condition_all(motion, t_s, y)
        predicted = self._predict(now_ns, tau_b_ns)[0]
        self._new_blend(previous, predicted, previous.copy(), to_prediction=True)

    def _on_divergence(self, now_ns: int, tau_b_ns: int) -> None:
        """S29's trigger fired. Before falling back to the delayed signal, look for a
        reading of the motion that keeps every observation so far inside a learned
        distribution: another task that fits the observations better (the first
        recognition may have confused two tasks that start alike), else the same task at
        another speed (alpha was estimated from the start of the motion). A reading that
        does not hold for ``refit_interval_ns`` is not looked for again: S29 falls back.
        Without ``rescue_search``, S29 falls back at once (the paper)."""
        motion = self._motion
        latest = self.filter.latest.send_ns
        if not self.config.rescue_search:
            self._start_fallback()
            return
        if latest - motion.last_rescue_ns < self.config.refit_interval_ns:
            self._start_fallback()       # the last reading did not hold: the motion is new
            return
        t_s, y = motion.arrays()
        distances = motion.modulated_distances(t_s, y)
        better = [k for k in np.argsort(distances).tolist()
                  if distances[k] < distances[motion.task_index]]
        for candidate in [*better, motion.task_index]:
            alpha = self._alpha_inside(candidate, t_s, y)
            if alpha is None:
                continue
            previous = self._last_reference
            motion.task_index, motion.alpha, motion.diverged = candidate, alpha, False
            motion.last_refit_ns = motion.last_rescue_ns = latest
            self._condition_all(motion, t_s, y)
            predicted = self._predict(now_ns, tau_b_ns)[0]
            self._new_blend(previous, predicted, previous.copy(), to_prediction=True)
            return
        self._start_fallback()

    def _start_fallback(self) -> None:
        """S29: blend from the last reference (frozen) to the delayed signal."""
        self._hand_back(Mode.FALLBACK)

    def _hand_back(self, mode: Mode) -> None:
        """S29's blend from the last reference (frozen) to the delayed signal."""
        self.mode = mode
        previous = self._last_reference
        self._new_blend(previous, self.filter.latest.values, previous.copy(),
                        to_prediction=False)

    def _new_blend(self, start: np.ndarray, target: np.ndarray, source: np.ndarray | None,
                   to_prediction: bool) -> None:
        blend = PolicyBlend(start, target, self._cartesian, self.config.blend_min_ticks,
                            self.config.blend_max_ticks, self.config.blend_rescaled)
        weight = np.zeros(len(self.channels)) if source is None else self._last_beta.copy()
        self._blend = _Blend(blend=blend, source=source, to_prediction=to_prediction,
                             source_weight=weight, source_rest=1.0 - weight)

    def _mix_current(self, delayed: np.ndarray, predicted: np.ndarray | None) -> np.ndarray:
        """The reference the current blend gives (for a blend replaced mid-way)."""
        current = self._blend
        source = delayed if current.source is None else current.source
        target = predicted if current.to_prediction and predicted is not None else delayed
        return current.blend.mix(source, target)

    # ------------------------------------------------------------------ output
    def _predict(self, now_ns: int, tau_b_ns: int) -> np.ndarray:
        """Posterior mean at the reference phase and the horizon phases [1 + H, C] (S26)."""
        motion = self._motion
        start = anticipation_time(now_ns, motion.onset_ns, tau_b_ns)
        phi = self._reading(motion).basis.rows(start, 1 + self.config.horizon_ticks)
        return motion.posterior.mean_at(phi)

    def _output(self, now_ns: int, tau_b_ns: int) -> PredictorOutput:
        delayed = self.filter.latest.values
        horizon_ticks = self.config.horizon_ticks
        samples = predicted = None
        if self.mode is PRESCIENT:
            samples = self._predict(now_ns, tau_b_ns)
            predicted = samples[0].copy()
        state = self._blend
        if state is None:
            if predicted is not None:
                beta = self._ones.copy()
            else:
                samples = np.empty((1 + horizon_ticks, len(delayed)))
                samples[:] = delayed
                beta = np.zeros(len(delayed))
        else:                                                               # S27 / S29
            blend = state.blend
            if state.started:
                blend.advance()
            state.started = True
            source = delayed if state.source is None else state.source
            if state.to_prediction and predicted is not None:
                samples = blend.mix_ahead(source, samples, horizon_ticks)
                beta = state.source_weight + blend.beta * state.source_rest
            else:
                samples = blend.mix_ahead(source, delayed, horizon_ticks)
                beta = state.source_weight * blend.source_weight
            if blend.done:
                self._blend = None
        reference, horizon = samples[0], samples[1:]
        self._last_reference = reference
        self._last_beta = beta
        motion = self._motion
        if motion is None:
            task = alpha = None
            distances = {}
        else:
            task = None if motion.task_index is None else self.model.tasks[motion.task_index].name
            alpha = motion.alpha
            distances = self._distances.as_dict()
        return PredictorOutput(  # mode: the plain string (``_value_``: ``.value`` is slower)
            reference=reference, delayed=delayed.copy(), predicted=predicted, horizon=horizon,
            mode=self.mode._value_, task=task, task_distances=distances, alpha=alpha, beta=beta,
            tau_f_ns=self.filter.tau_f_ns, tau_b_ns=tau_b_ns)
