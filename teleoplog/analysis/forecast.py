"""Offline ProMP forecasts: observe a portion of a motion, predict the rest (Table S1, S7/S8).

No network here: the observations are the operator's own samples from the motion onset up
to some time, and the question is how well the conditioned ProMP of the recognised task
predicts what follows. The steps are the predictor's (Appendix IV), through the library's
classes and the predictor's settings (:class:`teleoplog.predict.interface.PredictorConfig`):

1. recognise the task k_hat minimising the S17 distance over the observations
   (:class:`teleoplog.promp.recognition.TaskBank`), unless the task is given;
2. estimate the time modulation alpha on them (S18, or the predictor's continuous or
   likelihood variants, :mod:`teleoplog.promp.time_modulation`);
3. condition the task's ProMPs on them (S19-S22, closed form,
   :class:`teleoplog.promp.conditioning.ChannelwisePosterior` or ``JointPosterior``);
4. read the posterior mean at the query times (S24-S26 with v = alpha t / T_k clamped to
   [0, 1]).

Steps 2-4 are the online predictor's own functions (:mod:`teleoplog.promp.task_posterior`),
not a copy: the evaluated ProMP is the one that runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp.anticipation import phases_at
from teleoplog.promp.conditioning import ChannelwisePosterior, JointPosterior
from teleoplog.promp.model import ProMPModel
from teleoplog.promp.recognition import TaskBank, recognise
from teleoplog.promp.task_model import TaskModel
from teleoplog.promp.task_posterior import (
    condition_task,
    estimate_task_alpha,
    task_covariance_factors,
)
from teleoplog.promp.units import cartesian_mask


@dataclass(frozen=True)
class Forecast:
    """The prediction of one conditioned ProMP at the query times."""

    task_index: int
    task: str
    alpha: float
    values: np.ndarray
    """float64 [n_query, C]."""


class ProMPForecaster:
    """Recognise, time-modulate, condition and predict with a trained model (S17-S26)."""

    def __init__(self, model: ProMPModel, config: PredictorConfig | None = None) -> None:
        self.model = model
        self.config = config = config or PredictorConfig()
        if config.joint_covariance and not model.has_joint_covariance:
            raise ConfigError("joint_covariance needs a model trained with the joint "
                              "covariance (teleoplog train --joint-covariance)")
        self.bank = TaskBank(model, scaled=config.distance_scale == "channel-std")
        self.noise_var = np.where(cartesian_mask(model.channels), config.cartesian_noise_std,
                                  config.posture_noise_std) ** 2
        self._factors: dict[int, np.ndarray] = {}

    def task_index(self, name: str) -> int:
        """The index of a task of the model, by name (a ModelError names the known ones)."""
        return self.model.task_names.index(self.model.task(name).name)

    def distances(self, t_s: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The normalised S17 distance of every task [K] to the observations."""
        return self.bank.distances(np.asarray(t_s, dtype=np.float64), y)

    def prefix_distances(self, t_s: np.ndarray, y: np.ndarray) -> np.ndarray:
        """S17 distances [n, K] over the first 1, 2, ..., n observations (running means)."""
        per_sample = self.bank.residuals(np.asarray(t_s, dtype=np.float64), y).mean(axis=2)
        totals = np.cumsum(per_sample, axis=1)                      # [K, n]
        return (totals / np.arange(1, per_sample.shape[1] + 1)).T

    def recognise(self, t_s: np.ndarray, y: np.ndarray) -> int:
        """k_hat = argmin_k of the S17 distance."""
        return recognise(self.distances(t_s, y))

    def estimate_alpha(self, task_index: int, t_s: np.ndarray, y: np.ndarray) -> float:
        """alpha_hat by the predictor's ``alpha_mode`` (S18 or its variants), by the
        predictor's own code (:func:`teleoplog.promp.task_posterior.estimate_task_alpha`)."""
        task = self.model.tasks[task_index]
        factors = None
        if self.config.alpha_mode == "likelihood":
            factors = self._factors.get(task_index)
            if factors is None:
                factors = self._factors[task_index] = task_covariance_factors(task)
        return estimate_task_alpha(task, self.config.alpha_mode, t_s, y, self.model.basis,
                                   self.bank.inv_scales, self.noise_var, factors)

    def _phi(self, task: TaskModel, alpha: float, t_s: np.ndarray) -> np.ndarray:
        return self.model.basis(phases_at(t_s, alpha, task.mean_duration_s))

    def prior(self, task_index: int, query_s: np.ndarray, alpha: float = 1.0) -> np.ndarray:
        """The task's prior mean at the query times [n, C] (no observation)."""
        task = self.model.tasks[task_index]
        return task.mean_trajectory(self._phi(task, alpha, query_s))

    def condition(self, task_index: int, alpha: float, t_s: np.ndarray,
                  y: np.ndarray) -> ChannelwisePosterior | JointPosterior:
        """The task's ProMPs conditioned on the observations (S19-S22), by the predictor's
        own code (:func:`teleoplog.promp.task_posterior.condition_task`)."""
        return condition_task(self.model.tasks[task_index], alpha, t_s, y, self.model.basis,
                              self.noise_var, self.config.joint_covariance)

    def forecast(self, t_s: np.ndarray, y: np.ndarray, query_s: np.ndarray,
                 task_index: int | None = None, alpha: float | None = None) -> Forecast:
        """Observe (t_s [n] seconds since onset, y [n, C]); predict at query_s [q]."""
        if len(t_s) == 0:
            raise ConfigError("a forecast needs at least one observation")
        if task_index is None:
            task_index = self.recognise(t_s, y)
        if alpha is None:
            alpha = self.estimate_alpha(task_index, t_s, y)
        posterior = self.condition(task_index, alpha, t_s, y)
        task = self.model.tasks[task_index]
        values = posterior.mean_at(self._phi(task, alpha, query_s))
        return Forecast(task_index, task.name, float(alpha), values)
