"""One task's time modulation and posterior given a motion's observations (S18-S24).

The single code path the online predictor (:mod:`teleoplog.promp.prescient`) and the
offline forecasts of the evaluation (:mod:`teleoplog.analysis.forecast`) both call, so
the ProMP that is evaluated is the one that runs:

- the phases v = alpha t / T_k clamped to [0, 1] (S23-S24, S18's time modulation) are
  :func:`teleoplog.promp.anticipation.phases_at`, as everywhere;
- :func:`task_covariance_factors`: the low-rank factors of Sigma_w the likelihood alpha
  uses, rank at most D - 1 (a covariance learned from D demonstrations, S16);
- :func:`estimate_task_alpha`: alpha_hat by the predictor's ``alpha_mode``;
- :func:`condition_task`: the task's ProMPs conditioned on the observations at once
  (S19-S22, closed form).
"""

from __future__ import annotations

import numpy as np

from teleoplog.promp.anticipation import phases_at
from teleoplog.promp.basis import RBFBasis
from teleoplog.promp.conditioning import ChannelwisePosterior, JointPosterior
from teleoplog.promp.task_model import TaskModel
from teleoplog.promp.time_modulation import (
    continuous_alpha,
    covariance_factors,
    discrete_alpha,
    likelihood_alpha,
)


def task_covariance_factors(task: TaskModel) -> np.ndarray:
    """L [C, m, r], Sigma_w ~ L L^T per channel, keeping at most D - 1 directions (S16)."""
    return covariance_factors(task.weight_cov, max_rank=task.n_demonstrations - 1)


def estimate_task_alpha(task: TaskModel, alpha_mode: str, t_s: np.ndarray, y: np.ndarray,
                        basis: RBFBasis, inv_scales: np.ndarray, noise_var: np.ndarray,
                        factors: np.ndarray | None = None,
                        around: float | None = None) -> float:
    """alpha_hat: S18 over S_alpha,k ("discrete"), S18's objective over a continuous range
    ("continuous"), or the maximum marginal likelihood ("likelihood", with the task's
    :func:`task_covariance_factors`, computed here unless given); ``around``: a previous
    estimate to refine (the continuous and likelihood modes)."""
    t_s = np.asarray(t_s, dtype=np.float64)
    if alpha_mode == "likelihood":
        if factors is None:
            factors = task_covariance_factors(task)
        return likelihood_alpha(task.alphas, t_s, y, task.weight_mean, factors,
                                task.mean_duration_s, basis, noise_var, around=around)
    if alpha_mode == "continuous":
        return continuous_alpha(task.alphas, t_s, y, task.weight_mean, task.mean_duration_s,
                                basis, inv_scales, around=around)
    return discrete_alpha(task.alphas, t_s, y, task.weight_mean, task.mean_duration_s,
                          basis, inv_scales)


def condition_task(task: TaskModel, alpha: float, t_s: np.ndarray, y: np.ndarray,
                   basis: RBFBasis, noise_var: np.ndarray,
                   joint_covariance: bool = False) -> ChannelwisePosterior | JointPosterior:
    """The task's ProMPs (per channel, or jointly with the cross-channel covariance)
    conditioned on the observations y [n, C] at times t [n] (S19-S22)."""
    if joint_covariance:
        posterior = JointPosterior(task.weight_mean, task.joint_weight_cov, noise_var)
    else:
        posterior = ChannelwisePosterior(task.weight_mean, task.weight_cov, noise_var)
    posterior.condition_batch(basis(phases_at(t_s, alpha, task.mean_duration_s)),
                              np.asarray(y, dtype=np.float64))
    return posterior
