"""Recognising the task being performed from the first delayed observations (S17).

S17 sums, over the N channels and the n_obs first observations, the absolute difference
between the observation and the task's prior mean (modulated to the mean duration). The
channels are in metres and in radians, so we divide each channel's differences by its
scale (the standard deviation of the channel over the training motions, floored at 1 cm or
1 deg; see :func:`teleoplog.promp.training.channel_scales`) and average instead of summing
(this changes no argmin and makes the distance a comparable, unit-free confidence: about
how many "typical channel excursions" the observation is away from the task's mean).
"""

from __future__ import annotations

import numpy as np

from teleoplog.promp.anticipation import phases_at_rates
from teleoplog.promp.basis import RBFBasis
from teleoplog.promp.model import ProMPModel
from teleoplog.promp.time_grid import TimeGridTable
from teleoplog.timebase import NS_PER_S, TICK_NS

MAX_DISTANCE_POINTS = 100
"""Observations compared by :class:`ModulatedDistances` (evenly subsampled)."""


class TaskBank:
    """All tasks' prior means stacked, for vectorised S17 over tasks.

    ``scaled``: each channel's |y - Phi mu| divided by the channel's scale (the default);
    False: S17's plain absolute differences (metres and radians added as printed).
    """

    def __init__(self, model: ProMPModel, scaled: bool = True) -> None:
        self.names = model.task_names
        self.basis: RBFBasis = model.basis
        self.means = np.stack([t.weight_mean for t in model.tasks])        # [K, C, m]
        self.means_t = np.ascontiguousarray(np.swapaxes(self.means, 1, 2))  # [K, m, C]
        self.durations_s = np.array([t.mean_duration_s for t in model.tasks])
        self.inv_scales = 1.0 / model.channel_scales if scaled \
            else np.ones(len(model.channels))
        self.channel_weights = self.inv_scales / len(self.inv_scales)
        """Per-channel weights of the mean normalised residual."""
        self.mean_table = TimeGridTable(
            lambda times_ns: np.swapaxes(self.predicted(times_ns / NS_PER_S), 0, 1),
            saturation_ns=float(self.durations_s.max()) * NS_PER_S + TICK_NS)
        """Every task's prior mean at the tick-grid times since the onset: rows [K, C]."""

    def phases(self, t_s: np.ndarray | float, alphas: np.ndarray | None = None) -> np.ndarray:
        """Phases [K, ...] of times since onset, each task modulated by its alpha (1 = mean)."""
        rate = (alphas if alphas is not None else 1.0) / self.durations_s
        return phases_at_rates(rate, t_s)

    def predicted(self, t_s: np.ndarray, alphas: np.ndarray | None = None) -> np.ndarray:
        """Every task's prior mean Phi_t mu_n,k at times since onset t_s [n]: [K, n, C]."""
        return np.matmul(self.basis(self.phases(t_s, alphas)), self.means_t)

    def residuals(self, t_s: np.ndarray, y: np.ndarray,
                  alphas: np.ndarray | None = None) -> np.ndarray:
        """|y_n(t) - Phi_t mu_n,k| / scale_n for every task, time and channel: [K, n, C]."""
        return np.abs(y - self.predicted(t_s, alphas)) * self.inv_scales

    def distances(self, t_s: np.ndarray, y: np.ndarray,
                  alphas: np.ndarray | None = None) -> np.ndarray:
        """The normalised S17 distance of every task [K] (mean over times and channels)."""
        return self.residuals(t_s, y, alphas).mean(axis=(1, 2))


class ModulatedDistances:
    """Every task's S17 distance with its best time modulation among ``alphas`` [A] (the
    S18 objective minimised, task by task), over the observations of one motion so far.

    S17 compares the tasks at their mean durations, which favours a task whose mean is
    ahead when the operator is fast; once more of the motion has been seen, the comparison
    at each task's own speed tells the tasks apart better.

    At most MAX_DISTANCE_POINTS observations (evenly subsampled) are compared. An
    observation's normalised residual against every task at every alpha depends only on
    that observation, so it is computed when a subsample first includes it and kept: each
    call gives the observations so far of the same motion (the earlier ones unchanged, new
    ones appended), as the predictor's refits do.
    """

    def __init__(self, bank: TaskBank, alphas: np.ndarray) -> None:
        self.bank = bank
        self.alphas = np.asarray(alphas, dtype=np.float64)
        self._rates = self.alphas[None, :] / bank.durations_s[:, None]      # [K, A] alpha/T_k
        self._residuals = np.empty((0, len(bank.names), len(self.alphas)))
        """Mean normalised |y - Phi mu| of each observation, task and alpha [n, K, A]."""
        self._known = np.zeros(0, dtype=bool)

    def __call__(self, t_s: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The distances [K] given the observations so far, t_s [n] (s since the onset) and
        y [n, C]."""
        n = len(t_s)
        if n > MAX_DISTANCE_POINTS:
            keep = np.linspace(0, n - 1, MAX_DISTANCE_POINTS).round().astype(np.intp)
        else:
            keep = np.arange(n)
        if n > len(self._known):
            self._grow(max(n, 2 * len(self._known)))
        new = keep[~self._known[keep]]
        if len(new):
            self._residuals[new] = self._mean_residuals(np.asarray(t_s, dtype=np.float64)[new],
                                                        np.asarray(y, dtype=np.float64)[new])
            self._known[new] = True
        return self._residuals[keep].mean(axis=0).min(axis=1)

    def _grow(self, capacity: int) -> None:
        known = len(self._known)
        residuals = np.empty((capacity,) + self._residuals.shape[1:])
        residuals[:known] = self._residuals
        self._residuals = residuals
        self._known = np.concatenate([self._known, np.zeros(capacity - known, dtype=bool)])

    def _mean_residuals(self, t_s: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Mean normalised |y - Phi mu_k| at phase alpha t / T_k of each observation, task k
        and alpha (S17 at S18's modulated phases): [n, K, A]."""
        bank = self.bank
        n_tasks, n_alphas = self._rates.shape
        phases = phases_at_rates(self._rates, t_s)                              # [K, A, n]
        phi = bank.basis(phases.transpose(0, 2, 1))                             # [K, n, A, m]
        predicted = phi.reshape(n_tasks, -1, bank.basis.n_basis) @ bank.means_t  # [K, n A, C]
        predicted = predicted.reshape(n_tasks, len(t_s), n_alphas, -1)
        predicted -= y[:, None, :]
        residuals = np.abs(predicted, out=predicted) @ bank.channel_weights     # [K, n, A]
        return residuals.transpose(1, 0, 2)


class RunningDistances:
    """S17 distances kept up to date as observations arrive (a running mean per task)."""

    def __init__(self, bank: TaskBank) -> None:
        self.bank = bank
        self.sums = np.zeros(len(bank.names))
        self.count = 0
        self._as_dict: dict[str, float] | None = None

    def reset(self) -> None:
        self.sums[:] = 0.0
        self.count = 0
        self._as_dict = None

    def add_batch(self, t_s: np.ndarray, y: np.ndarray) -> None:
        if len(t_s):
            self.sums += self.bank.residuals(t_s, y).mean(axis=2).sum(axis=1)
            self.count += len(t_s)
            self._as_dict = None

    def add(self, t_ns: int, y: np.ndarray) -> None:
        """One observation y [C] made t_ns after the onset."""
        predicted = self.bank.mean_table.row(t_ns)                          # [K, C]
        self.sums += np.abs(y - predicted) @ self.bank.channel_weights
        self.count += 1
        self._as_dict = None

    @property
    def distances(self) -> np.ndarray:
        return self.sums / max(self.count, 1)

    def as_dict(self) -> dict[str, float]:
        """{task: distance} (a new dict; built once per change of the distances)."""
        if self._as_dict is None:
            self._as_dict = dict(zip(self.bank.names, self.distances.tolist(), strict=True))
        return self._as_dict.copy()


def recognise(distances: np.ndarray) -> int:
    """k_hat = argmin_k of the S17 distances [K] (:meth:`TaskBank.distances`, or the running
    :attr:`RunningDistances.distances` the predictor keeps)."""
    return int(np.argmin(distances))
