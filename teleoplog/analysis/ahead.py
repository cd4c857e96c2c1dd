"""Fig. S7/S8: the error of the point predicted 1 s and 2 s ahead (S30), per method.

For a test motion (time zero at its onset, D its duration) and a horizon h, predictions
are made at the times t = 0, s, 2 s, ... with t + h <= D (s the stride, 0.1 s: the LSTM's
10 Hz grid) for the point at t + h, by

- ``promp``: the ProMP of the task recognised on all the points since the onset (S17),
  time-modulated (S18) and conditioned on them (S19-S22), read at t + h (Appendix IV-H);
- ``lstm``: the LSTM baseline (:mod:`teleoplog.analysis.lstm`), from the last h of the
  trajectory sub-sampled at 10 Hz;
- ``constant_velocity``: y(t) + h v(t), v the backward difference over the predictor's
  constant-velocity window (100 ms);
- ``delayed``: y(t), the trajectory shifted by h (what the robot does uncompensated).

The error of a trajectory T on a coordinate D is e_T,D = (1/N) sum_i |x_i^pred - x_i^gt|
over its N predicted points (S30). Samples before the onset (the rest) serve as history
for the LSTM and the constant velocity; they are edge-padded where a log starts later.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.grid import (
    PredictionGrid,
    history_windows,
    prediction_grid,
    sample_period_s,
    ticks,
)
from teleoplog.analysis.motions import ALL, EvalMotion
from teleoplog.analysis.statistics import pairwise_mann_whitney, pairwise_wilcoxon, summary
from teleoplog.channels import HAND_CHANNELS, is_cartesian
from teleoplog.errors import ConfigError

if TYPE_CHECKING:
    from teleoplog.analysis.lstm import LSTMBaseline

METHODS = ("promp", "lstm", "constant_velocity", "delayed")
METHOD_LABELS = {"promp": "ProMP", "lstm": "LSTM", "constant_velocity": "constant velocity",
                 "delayed": "delayed"}
DEFAULT_HORIZONS_S = (1.0, 2.0)
DEFAULT_STRIDE_S = 0.1
"""Predictions every 0.1 s: the 10 Hz grid of the LSTM (Appendix IV-H)."""


@dataclass(frozen=True)
class AheadConfig:
    """What Fig. S7/S8 evaluate: horizons, stride, channels (default: the hands' x, y, z)."""

    horizons_s: tuple[float, ...] = DEFAULT_HORIZONS_S
    stride_s: float = DEFAULT_STRIDE_S
    channels: tuple[str, ...] | None = None
    velocity_window_s: float = 0.1

    def __post_init__(self) -> None:
        if not self.horizons_s or any(not 0 < h <= 3600 for h in self.horizons_s):
            raise ConfigError("the prediction horizons must be positive numbers of seconds, "
                              "at most 3600")
        if not self.stride_s > 0 or not self.velocity_window_s > 0:
            raise ConfigError("the stride and velocity window must be positive")

    def channels_of(self, available: Sequence[str]) -> tuple[str, ...]:
        """The evaluated channels among ``available``."""
        wanted = self.channels or tuple(c for c in available if c in HAND_CHANNELS)
        missing = [c for c in wanted if c not in available]
        if missing:
            raise ConfigError(f"channels not in the model: {', '.join(missing)}")
        if not wanted:
            raise ConfigError("no channel to evaluate the predictions ahead on")
        return tuple(wanted)


def delayed_points(motion: EvalMotion, grid: PredictionGrid) -> np.ndarray:
    """y(t): the trajectory shifted by the horizon [N, C]."""
    return motion.values[grid.times]


def constant_velocity_points(motion: EvalMotion, grid: PredictionGrid,
                             window_s: float) -> np.ndarray:
    """y(t) + h v(t), v the backward difference over ``window_s`` [N, C]."""
    period = sample_period_s(motion.stamps_ns)
    back = np.maximum(grid.times - ticks(window_s, period), 0)
    dt = (motion.stamps_ns[grid.times] - motion.stamps_ns[back]).astype(np.float64) / 1e9
    velocity = np.zeros((len(grid.times), motion.values.shape[1]))
    moving = dt > 0
    velocity[moving] = ((motion.values[grid.times[moving]] - motion.values[back[moving]])
                        / dt[moving, None])
    lead_s = (motion.stamps_ns[grid.targets] - motion.stamps_ns[grid.times]) / 1e9
    return motion.values[grid.times] + velocity * lead_s[:, None]


def promp_points(motion: EvalMotion, forecaster: ProMPForecaster,
                 grids: Sequence[PredictionGrid]) -> list[np.ndarray]:
    """The ProMP's predictions [N, C] for each grid, conditioned at each time on every
    sample since the onset (task recognised and alpha estimated on them, Appendix IV-H)."""
    times_s = motion.times_s
    start = motion.onset
    prefix = forecaster.prefix_distances(times_s[start:motion.end + 1],
                                         motion.values[start:motion.end + 1])
    wanted: dict[int, list[tuple[int, int, int]]] = {}
    for g, grid in enumerate(grids):
        for row, (time, target) in enumerate(zip(grid.times, grid.targets, strict=True)):
            wanted.setdefault(int(time), []).append((g, row, int(target)))
    out = [np.empty((len(grid.times), motion.values.shape[1])) for grid in grids]
    for time, requests in sorted(wanted.items()):
        observed = slice(start, time + 1)
        task_index = int(np.argmin(prefix[time - start]))
        query = times_s[[target for _, _, target in requests]]
        forecast = forecaster.forecast(times_s[observed], motion.values[observed], query,
                                       task_index=task_index)
        for (g, row, _), value in zip(requests, forecast.values, strict=True):
            out[g][row] = value
    return out


def s30_errors(predicted: np.ndarray, actual: np.ndarray) -> np.ndarray:
    """e_T,D = mean_i |x_i^pred - x_i^gt| per coordinate (S30) [C]; NaN (left out of the
    statistics) for a motion shorter than the horizon, with nothing to predict."""
    if len(actual) == 0:
        return np.full(actual.shape[-1], np.nan)
    return np.mean(np.abs(predicted - actual), axis=-2)


def horizon_key(horizon_s: float) -> str:
    """The JSON key of a horizon: ``"1s"``, ``"2s"``, ``"0.5s"``."""
    return f"{horizon_s:g}s"


@dataclass
class AheadErrors:
    """The S30 errors of every method at one horizon.

    ``errors[method]`` is [n_motions, C], or [S, n_motions, C] for the LSTM's S seeds
    (each seed's networks are one more sample, as in Fig. S7/S8).
    """

    horizon_s: float
    channels: tuple[str, ...]
    groups: list[str]
    errors: dict[str, np.ndarray] = field(default_factory=dict)

    def samples(self, method: str, channel: int | None,
                motions: Sequence[int] | None = None) -> np.ndarray:
        """The errors of a method on one channel (or all pooled), for some motions."""
        values = self.errors[method]
        if values.ndim == 2:
            values = values[None]
        if motions is not None:
            values = values[:, list(motions)]
        if channel is not None:
            values = values[:, :, channel]
        return values.ravel()

    def paired_samples(self, method: str, channel: int | None,
                       motions: Sequence[int] | None = None) -> np.ndarray:
        """The errors of a method, one per (motion, channel) in a fixed order, for paired
        tests: the LSTM's seeds are averaged per motion (one value per trajectory, like
        every other method), so its seeds are not counted as more trajectories."""
        values = self.errors[method]
        if values.ndim == 3:
            finite = np.isfinite(values)
            counts = finite.sum(axis=0)
            totals = np.where(finite, values, 0.0).sum(axis=0)
            values = np.where(counts > 0, totals / np.maximum(counts, 1), np.nan)
        if motions is not None:
            values = values[list(motions)]
        if channel is not None:
            values = values[:, channel]
        return values.ravel()


def ahead_errors(motions: Sequence[EvalMotion], forecaster: ProMPForecaster,
                 config: AheadConfig, grouping: str = "scenario",
                 lstms: Mapping[float, LSTMBaseline] | None = None,
                 progress: Callable[[int, int], None] | None = None) -> list[AheadErrors]:
    """The S30 error of each motion and coordinate, per horizon and method (Fig. S7/S8)."""
    channels = config.channels_of(forecaster.model.channels)
    columns = [forecaster.model.channels.index(c) for c in channels]
    results = [AheadErrors(h, channels, [m.group(grouping) for m in motions])
               for h in config.horizons_s]
    per_method: dict[str, list[list[np.ndarray]]] = {}
    for index, motion in enumerate(motions):
        grids = [prediction_grid(motion, h, config.stride_s) for h in config.horizons_s]
        truths = [motion.values[g.targets][:, columns] for g in grids]
        points = {
            "promp": [p[:, columns] for p in promp_points(motion, forecaster, grids)],
            "constant_velocity": [constant_velocity_points(motion, g, config.velocity_window_s)
                                  [:, columns] for g in grids],
            "delayed": [delayed_points(motion, g)[:, columns] for g in grids],
        }
        for method, predicted in points.items():
            errors = [s30_errors(p, t) for p, t in zip(predicted, truths, strict=True)]
            per_method.setdefault(method, []).append(errors)
        if lstms:
            errors = []
            for h, grid, truth in zip(config.horizons_s, grids, truths, strict=True):
                baseline = lstms[h]
                step = ticks(1.0 / baseline.config.rate_hz, sample_period_s(motion.stamps_ns))
                lstm_columns = [motion.channels.index(c) for c in baseline.channels]
                histories = history_windows(motion.values[:, lstm_columns], grid.times,
                                            baseline.steps, step)
                if len(grid.times) == 0:
                    errors.append(np.full((baseline.config.n_seeds, len(channels)), np.nan))
                    continue
                predicted = baseline.predict(histories)                        # [S, N, C]
                order = [baseline.channels.index(c) for c in channels]
                errors.append(s30_errors(predicted[:, :, order], truth[None]))
            per_method.setdefault("lstm", []).append(errors)
        if progress:
            progress(index + 1, len(motions))
    for h_index, result in enumerate(results):
        for method in METHODS:
            if method not in per_method:
                continue
            stacked = np.stack([e[h_index] for e in per_method[method]])
            result.errors[method] = (np.moveaxis(stacked, 1, 0) if stacked.ndim == 3
                                     else stacked)
    return results


def ahead_table(results: Sequence[AheadErrors]) -> dict[str, dict[str, Any]]:
    """scenario -> channel (and ``hands``, pooled) -> horizon -> methods' statistics, the
    pairwise Mann-Whitney U tests (``mann_whitney``: the paper's, samples taken as
    independent, every LSTM seed a sample) and the pairwise Wilcoxon signed-rank tests
    (``wilcoxon``: paired by trajectory and coordinate, the LSTM's seeds averaged per
    trajectory), as Fig. S7/S8."""
    if not results:
        return {}
    groups: dict[str, list[int]] = {}
    for index, group in enumerate(results[0].groups):
        groups.setdefault(group, []).append(index)
    if len(groups) > 1:
        groups[ALL] = list(range(len(results[0].groups)))
    table: dict[str, dict[str, Any]] = {}
    channels = results[0].channels
    pooled = "hands" if all(c in HAND_CHANNELS for c in channels) else "pooled"
    for name, motions in groups.items():
        rows: dict[str, Any] = {}
        for label, channel in [(c, i) for i, c in enumerate(channels)] + [(pooled, None)]:
            names = channels if channel is None else (label,)
            unit = ("m" if all(is_cartesian(c) for c in names)
                    else "rad" if not any(is_cartesian(c) for c in names) else "mixed")
            cell = {}
            for result in results:
                methods = [m for m in METHODS if m in result.errors]
                samples = {m: result.samples(m, channel, motions) for m in methods}
                paired = {m: result.paired_samples(m, channel, motions) for m in methods}
                cell[horizon_key(result.horizon_s)] = {
                    "methods": {m: summary(v) for m, v in samples.items()},
                    "mann_whitney": pairwise_mann_whitney(samples),
                    "wilcoxon": pairwise_wilcoxon(paired),
                    "unit": unit}
            rows[label] = cell
        table[name] = rows
    return table
