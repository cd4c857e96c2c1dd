"""Learning a ProMP's weight distribution from demonstrations (S15, S16)."""

from __future__ import annotations

import numpy as np

from teleoplog.promp.basis import RBFBasis

DEFAULT_RIDGE = 1e-12
"""The ridge factor lambda of S15 (the paper's value)."""
DEFAULT_COVARIANCE_SHRINKAGE = 0.01
"""Share of the mean weight variance added to the diagonal of each Sigma_w (see
:func:`shrink_covariance`)."""


def ridge_weights(phases: np.ndarray, values: np.ndarray, basis: RBFBasis,
                  ridge: float = DEFAULT_RIDGE) -> np.ndarray:
    """Per-channel weights w = (Phi^T Phi + lambda I)^-1 Phi^T xi (S15).

    ``phases``: [T] in [0, 1]; ``values``: [T, C]. Returns [C, m].
    """
    phi = basis(phases)
    gram = phi.T @ phi
    gram[np.diag_indices_from(gram)] += ridge
    return np.linalg.solve(gram, phi.T @ values).T


def weight_mean_and_covariance(weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Maximum-likelihood mean and covariance of weight samples [D, d] (S16, with 1/D)."""
    mean = weights.mean(axis=0)
    centred = weights - mean
    covariance = centred.T @ centred / weights.shape[0]
    return mean, 0.5 * (covariance + covariance.T)


def per_channel_statistics(weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """S16 for each channel separately: weights [D, C, m] -> mean [C, m], cov [C, m, m]."""
    mean = weights.mean(axis=0)
    centred = weights - mean
    covariance = np.einsum("dci,dcj->cij", centred, centred) / weights.shape[0]
    return mean, 0.5 * (covariance + np.swapaxes(covariance, 1, 2))


def shrink_covariance(cov: np.ndarray, share: float) -> np.ndarray:
    """Sigma_w + share (tr Sigma_w / m) I for each channel: cov [C, m, m] -> [C, m, m].

    From D demonstrations S16 gives a covariance of rank at most D - 1: conditioning can
    then only mix the demonstrations, and a motion slightly outside their span is forced
    onto it, which bends the prediction of the rest of the motion. A small isotropic term
    (a regularised covariance, as is usual for ProMPs learned from few demonstrations)
    lets each basis weight move a little on its own.
    """
    if share <= 0.0:
        return cov
    m = cov.shape[-1]
    level = np.einsum("cii->c", cov) / m * share
    return cov + level[:, None, None] * np.eye(m)
