"""Estimating the time modulation alpha of the observed motion (S18).

The phase of an observation made t seconds after the onset is v = alpha t / T_k, with T_k
the task's mean duration. S18 picks alpha from the demonstrations' set S_alpha,k as the one
whose modulated prior mean best fits the first observations (sum of absolute differences;
we normalise the channels as in S17). Beyond the paper, :func:`continuous_alpha` searches a
continuous range (a grid over [min S_alpha / 1.25, max S_alpha * 1.25] refined by a bounded
1-D minimisation), and the predictor re-estimates it as more of the motion arrives.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar

from teleoplog.promp.basis import RBFBasis

MAX_FIT_POINTS = 200
"""Observations used in a fit (evenly subsampled beyond this, to bound its cost)."""
CONTINUOUS_SPAN = 1.25
CONTINUOUS_GRID = 41


def _subsample(t_s: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if len(t_s) <= MAX_FIT_POINTS:
        return t_s, y
    keep = np.linspace(0, len(t_s) - 1, MAX_FIT_POINTS).round().astype(np.intp)
    return t_s[keep], y[keep]


def alpha_fit_errors(alphas: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                     weight_mean: np.ndarray, duration_s: float, basis: RBFBasis,
                     inv_scales: np.ndarray) -> np.ndarray:
    """The S18 objective for each candidate alpha [A]: the mean normalised |y - Phi mu|."""
    t_s, y = _subsample(np.asarray(t_s, dtype=np.float64), y)
    phases = np.clip(np.multiply.outer(np.asarray(alphas, dtype=np.float64), t_s) / duration_s,
                     0.0, 1.0)
    predicted = basis(phases) @ weight_mean.T                               # [A, n, C]
    return (np.abs(y - predicted) * inv_scales).mean(axis=(1, 2))


def discrete_alpha(candidates: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                   weight_mean: np.ndarray, duration_s: float, basis: RBFBasis,
                   inv_scales: np.ndarray) -> float:
    """alpha_hat = argmin over S_alpha,k of the fit of the first observations (S18)."""
    errors = alpha_fit_errors(candidates, t_s, y, weight_mean, duration_s, basis, inv_scales)
    return float(np.asarray(candidates)[int(np.argmin(errors))])


def continuous_alpha(candidates: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                     weight_mean: np.ndarray, duration_s: float, basis: RBFBasis,
                     inv_scales: np.ndarray) -> float:
    """alpha minimising the S18 objective over a continuous range around S_alpha,k."""
    low = float(np.min(candidates)) / CONTINUOUS_SPAN
    high = float(np.max(candidates)) * CONTINUOUS_SPAN
    grid = np.geomspace(low, high, CONTINUOUS_GRID)
    t_fit, y_fit = _subsample(np.asarray(t_s, dtype=np.float64), y)
    errors = alpha_fit_errors(grid, t_fit, y_fit, weight_mean, duration_s, basis, inv_scales)
    best = int(np.argmin(errors))
    lower, upper = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]

    def objective(alpha: float) -> float:
        return float(alpha_fit_errors(np.array([alpha]), t_fit, y_fit, weight_mean,
                                      duration_s, basis, inv_scales)[0])

    result = minimize_scalar(objective, bounds=(lower, upper), method="bounded",
                             options={"xatol": 1e-4 * grid[best]})
    return float(result.x) if result.fun <= errors[best] else float(grid[best])


def log_marginal_likelihoods(alphas: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                             weight_mean: np.ndarray, weight_cov: np.ndarray,
                             duration_s: float, basis: RBFBasis,
                             noise_var: np.ndarray) -> np.ndarray:
    """log p(y | alpha) of the observations under the ProMP of S14, for each alpha [A].

    y_n ~ N(Phi mu_n, Phi Sigma_n Phi^T + sigma_n^2 I) per channel; with A = Phi^T Phi,
    r = y - Phi mu and the push-through identities, in O(n m^2 + m^3) per channel:
    r^T (.)^-1 r = (r^T r - (Phi^T r)^T (sigma^2 I + Sigma A)^-1 Sigma Phi^T r) / sigma^2,
    log det (.) = n log sigma^2 + log det (I + Sigma A / sigma^2).
    """
    t_s, y = _subsample(np.asarray(t_s, dtype=np.float64), y)
    n, m = len(t_s), basis.n_basis
    phases = np.clip(np.multiply.outer(np.asarray(alphas, dtype=np.float64), t_s) / duration_s,
                     0.0, 1.0)
    phi = basis(phases)                                                     # [A, n, m]
    residual = y - phi @ weight_mean.T                                      # [A, n, C]
    gram = np.swapaxes(phi, 1, 2) @ phi                                     # [A, m, m]
    projected = np.swapaxes(phi, 1, 2) @ residual                           # [A, m, C]
    var = noise_var[None, :, None, None]
    cov_gram = weight_cov[None] @ gram[:, None]                             # [A, C, m, m]
    system = cov_gram + var * np.eye(m)
    rhs = weight_cov[None] @ np.swapaxes(projected, 1, 2)[..., None]        # [A, C, m, 1]
    solved = np.linalg.solve(system, rhs)[..., 0]                           # [A, C, m]
    quadratic = (np.einsum("anc,anc->ac", residual, residual)
                 - np.einsum("amc,acm->ac", projected, solved)) / noise_var
    _, logdet = np.linalg.slogdet(np.eye(m) + cov_gram / var)
    logdet = logdet + n * np.log(noise_var)
    return -0.5 * (quadratic + logdet + n * np.log(2 * np.pi)).sum(axis=1)


def likelihood_alpha(candidates: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                     weight_mean: np.ndarray, weight_cov: np.ndarray, duration_s: float,
                     basis: RBFBasis, noise_var: np.ndarray) -> float:
    """alpha maximising the marginal likelihood of the observations (beyond S18).

    Unlike S18's distance to the prior mean, the likelihood lets the learned covariance
    explain a larger or smaller motion, so a motion's amplitude is not mistaken for its speed.
    """
    low = float(np.min(candidates)) / CONTINUOUS_SPAN
    high = float(np.max(candidates)) * CONTINUOUS_SPAN
    grid = np.geomspace(low, high, CONTINUOUS_GRID)
    t_fit, y_fit = _subsample(np.asarray(t_s, dtype=np.float64), y)
    scores = log_marginal_likelihoods(grid, t_fit, y_fit, weight_mean, weight_cov, duration_s,
                                      basis, noise_var)
    best = int(np.argmax(scores))
    lower, upper = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]

    def objective(alpha: float) -> float:
        return -float(log_marginal_likelihoods(np.array([alpha]), t_fit, y_fit, weight_mean,
                                               weight_cov, duration_s, basis, noise_var)[0])

    result = minimize_scalar(objective, bounds=(lower, upper), method="bounded",
                             options={"xatol": 1e-4 * grid[best]})
    return float(result.x) if -result.fun >= scores[best] else float(grid[best])
