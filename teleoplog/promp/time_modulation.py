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

from teleoplog.promp.anticipation import phases_at
from teleoplog.promp.basis import RBFBasis
from teleoplog.promp.bounded_search import minimize_bounded

MAX_FIT_POINTS = 150
"""Observations used in a fit (evenly subsampled beyond this, to bound its cost)."""
CONTINUOUS_SPAN = 1.25
"""The continuous search covers [min S_alpha / 1.25, max S_alpha * 1.25]."""
CONTINUOUS_GRID = 41
"""Grid points of the continuous search, before its bounded 1-D refinement."""
MIN_LOG_ALPHA_SPREAD = 0.02
"""The smallest standard deviation of log alpha in the prior of :func:`likelihood_alpha`."""
REFINE_SPAN = 1.1
REFINE_GRID = 9
"""A re-estimate near a previous alpha searches [alpha / 1.1, alpha * 1.1] on 9 points."""


def _search_grid(candidates: np.ndarray, around: float | None) -> np.ndarray:
    if around is not None:
        return np.geomspace(around / REFINE_SPAN, around * REFINE_SPAN, REFINE_GRID)
    return np.geomspace(float(np.min(candidates)) / CONTINUOUS_SPAN,
                        float(np.max(candidates)) * CONTINUOUS_SPAN, CONTINUOUS_GRID)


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
    phases = phases_at(t_s, np.asarray(alphas, dtype=np.float64), duration_s)  # [A, n]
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
                     inv_scales: np.ndarray, around: float | None = None) -> float:
    """alpha minimising the S18 objective over a continuous range around S_alpha,k (or,
    given ``around``, near a previous estimate)."""
    grid = _search_grid(candidates, around)
    t_fit, y_fit = _subsample(np.asarray(t_s, dtype=np.float64), y)
    errors = alpha_fit_errors(grid, t_fit, y_fit, weight_mean, duration_s, basis, inv_scales)
    best = int(np.argmin(errors))
    lower, upper = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]

    def objective(alpha: float) -> float:
        return float(alpha_fit_errors(np.array([alpha]), t_fit, y_fit, weight_mean,
                                      duration_s, basis, inv_scales)[0])

    alpha, value = minimize_bounded(objective, lower, upper, xatol=1e-4 * grid[best])
    return float(alpha) if value <= errors[best] else float(grid[best])


def covariance_factors(weight_cov: np.ndarray, rtol: float = 1e-12,
                       max_rank: int | None = None) -> np.ndarray:
    """L [C, m, r] with Sigma_c ~ L_c L_c^T (eigenvalues below rtol x the largest dropped,
    at most ``max_rank`` kept).

    Learned from D demonstrations, Sigma_w has rank at most D - 1 (S16), so r is small and
    the likelihood below works in r dimensions; with a shrunk Sigma_w (full rank), keeping
    its D - 1 largest directions (``max_rank``) leaves out only the small isotropic part.
    """
    values, vectors = np.linalg.eigh(weight_cov)
    largest = np.maximum(values.max(axis=1, keepdims=True), 0.0)
    rank = int(max(np.max(np.sum(values > rtol * largest, axis=1)), 1))
    if max_rank is not None:
        rank = max(min(rank, int(max_rank)), 1)
    return vectors[:, :, -rank:] * np.sqrt(np.maximum(values[:, None, -rank:], 0.0))


class MarginalLikelihood:
    """log p(y | alpha) of fixed observations under a task's ProMP of S14, for any alphas.

    Per channel, y ~ N(Phi mu, sigma^2 I + B B^T) with B = Phi L (Sigma = L L^T, rank r).
    With the residual e = y - Phi mu, G = L^T Phi^T Phi L and q = L^T Phi^T e (Woodbury and
    Sylvester): e^T (.)^-1 e = (e^T e - q^T (sigma^2 I + G)^-1 q) / sigma^2 and
    log det (.) = n log sigma^2 + log det (I + G / sigma^2), all in r dimensions.

    What does not depend on alpha (the subsampled observations, the factors' layouts, the
    noise terms) is prepared once, for the many evaluations of a 1-D search.
    """

    def __init__(self, t_s: np.ndarray, y: np.ndarray, weight_mean: np.ndarray,
                 cov_factors: np.ndarray, duration_s: float, basis: RBFBasis,
                 noise_var: np.ndarray) -> None:
        self.t_s, self.y = _subsample(np.asarray(t_s, dtype=np.float64), y)
        self.duration_s = duration_s
        self.basis = basis
        self._mean_t = weight_mean.T                                        # [m, C]
        self._factors = cov_factors                                         # [C, m, r]
        self._factors_t = np.swapaxes(cov_factors, 1, 2)                    # [C, r, m]
        rank = cov_factors.shape[2]
        self._var = noise_var[None, :]                                      # [1, C]
        self._var_blocks = self._var[..., None, None]
        self._eye = np.eye(rank)
        self._noise = self._var_blocks * self._eye                          # sigma^2 I
        n = len(self.t_s)
        self._n_log_var = n * np.log(self._var)
        self._n_log_two_pi = n * np.log(2 * np.pi)

    def __call__(self, alphas: np.ndarray) -> np.ndarray:
        """log p(y | alpha) for each alpha [A]."""
        phases = phases_at(self.t_s, alphas, self.duration_s)                  # [A, n]
        phi = self.basis(phases)                                            # [A, n, m]
        residual = phi @ self._mean_t
        residual = np.subtract(self.y, residual, out=residual)              # [A, n, C]
        phi_t = np.swapaxes(phi, 1, 2)
        gram = phi_t @ phi                                                  # [A, m, m]
        projected = phi_t @ residual                                        # [A, m, C]
        g = self._factors_t[None] @ (gram[:, None] @ self._factors[None])  # [A, C, r, r]
        q = np.einsum("crm,amc->acr", self._factors_t, projected)           # [A, C, r]
        solved = np.linalg.solve(g + self._noise, q[..., None])[..., 0]
        quadratic = (np.einsum("anc,anc->ac", residual, residual)
                     - np.einsum("acr,acr->ac", q, solved)) / self._var
        _, logdet = np.linalg.slogdet(self._eye + g / self._var_blocks)
        logdet = logdet + self._n_log_var
        return -0.5 * (quadratic + logdet + self._n_log_two_pi).sum(axis=1)


def log_marginal_likelihoods(alphas: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                             weight_mean: np.ndarray, cov_factors: np.ndarray,
                             duration_s: float, basis: RBFBasis,
                             noise_var: np.ndarray) -> np.ndarray:
    """log p(y | alpha) of the observations under the ProMP of S14, for each alpha [A]
    (see :class:`MarginalLikelihood`)."""
    likelihood = MarginalLikelihood(t_s, y, weight_mean, cov_factors, duration_s, basis,
                                    noise_var)
    return likelihood(np.asarray(alphas, dtype=np.float64))


def likelihood_alpha(candidates: np.ndarray, t_s: np.ndarray, y: np.ndarray,
                     weight_mean: np.ndarray, cov_factors: np.ndarray, duration_s: float,
                     basis: RBFBasis, noise_var: np.ndarray,
                     around: float | None = None) -> float:
    """alpha maximising the posterior p(alpha | y) (beyond S18): the marginal likelihood of
    the observations times a log-normal prior fitted to S_alpha,k.

    Unlike S18's distance to the prior mean, the likelihood lets the learned covariance
    explain a larger or smaller motion, so a motion's amplitude is not mistaken for its
    speed; the prior keeps alpha near the demonstrated ones while the first observations
    (the slow start of a motion) say little about the speed. ``cov_factors``: from
    :func:`covariance_factors` of the task's Sigma_w; ``around``: as in
    :func:`continuous_alpha`.
    """
    grid = _search_grid(candidates, around)
    likelihood = MarginalLikelihood(t_s, y, weight_mean, cov_factors, duration_s, basis,
                                    noise_var)
    log_candidates = np.log(np.asarray(candidates, dtype=np.float64))
    centre = float(log_candidates.mean())
    spread = max(float(log_candidates.std()), MIN_LOG_ALPHA_SPREAD)

    def log_prior(alpha: np.ndarray) -> np.ndarray:
        return -0.5 * ((np.log(alpha) - centre) / spread) ** 2

    scores = likelihood(grid) + log_prior(grid)
    best = int(np.argmax(scores))
    lower, upper = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]

    def objective(alpha: float) -> float:
        point = np.array([alpha])
        return -float(likelihood(point)[0] + log_prior(point)[0])

    alpha, value = minimize_bounded(objective, lower, upper, xatol=1e-3 * grid[best])
    return float(alpha) if -value >= scores[best] else float(grid[best])
