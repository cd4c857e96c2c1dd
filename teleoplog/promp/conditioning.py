"""Conditioning the ProMPs on delayed observations (S19-S22), incrementally.

Each observation y* of a channel at phase v is a scalar measurement of the weights,
y* = phi(v)^T w + noise with variance sigma_y^2 (S19). Its Bayes update (S20-S22) is a
rank-1 Kalman step:

    s = Sigma phi,   d = sigma_y^2 + phi^T s,   L = s / d                      (S22)
    mu <- mu + L (y* - phi^T mu)                                               (S20)
    Sigma <- Sigma - L phi^T Sigma = Sigma - s s^T / d                         (S21)

The covariance downdate s s^T / d is kept as the symmetric product u u^T of u = s / sqrt(d)
(the folded sum is symmetrised); d >= sigma_y^2 > 0 keeps the covariance positive
semi-definite. All channels share the phase of
an observation, so the update is batched over channels (stacked [C, m] means and [C, m, m]
covariances). Conditioning on n observations one by one gives the closed-form batch
posterior; :meth:`ChannelwisePosterior.condition_batch` computes that posterior directly
from the sufficient statistics A = Phi^T Phi and b = Phi^T y, with the push-through identity
Phi^T (sigma^2 I + Phi Sigma Phi^T)^-1 = (sigma^2 I + A Sigma)^-1 Phi^T:

    mu_n = mu + Sigma M^-1 (b - A mu),   Sigma_n = Sigma - Sigma M^-1 A Sigma,
    M = sigma^2 I + A Sigma,

so a re-conditioning (after a change of alpha or of task) costs O(n m^2 + m^3), not O(n^3).
"""

from __future__ import annotations

import numpy as np


class ChannelwisePosterior:
    """Independent per-channel weight posteriors (the paper's one ProMP per channel).

    For speed, the rank-1 covariance downdates are deferred: Sigma = Sigma_base - U^T U with
    the rows u_k = s_k / sqrt(d_k) of the pending updates (at most ``pending_capacity``),
    folded into Sigma_base by one batched matrix product when the buffer is full. Sigma phi
    is then Sigma_base phi - U^T (U phi) (the same number as with eager updates, to
    rounding). Sigma_base [C, m, m], the means [C, m] and the pending rows [capacity, C, m]
    are consecutive rows of one array, so that one matrix-vector product gives
    Sigma_base phi, mu^T phi and U phi of every channel.
    """

    def __init__(self, mean: np.ndarray, cov: np.ndarray, noise_var: np.ndarray,
                 pending_capacity: int = 16) -> None:
        self.prior_mean = np.array(mean, dtype=np.float64)
        self.prior_cov = np.array(cov, dtype=np.float64)
        self.noise_var = np.array(noise_var, dtype=np.float64)
        n_channels, n_basis = self.prior_mean.shape
        capacity = max(int(pending_capacity), 1)
        cov_rows = n_channels * n_basis
        self._rows = np.empty((cov_rows + n_channels * (1 + capacity), n_basis))
        self._base = self._rows[:cov_rows].reshape(n_channels, n_basis, n_basis)
        self.mean = self._rows[cov_rows:cov_rows + n_channels]
        self._pending = self._rows[cov_rows + n_channels:].reshape(capacity, n_channels,
                                                                   n_basis)
        self.reset()

    @property
    def cov(self) -> np.ndarray:
        """The posterior covariances [C, m, m] (folds the pending downdates in)."""
        self._flush()
        return self._base

    def reset(self) -> None:
        """Back to the prior."""
        np.copyto(self.mean, self.prior_mean)
        np.copyto(self._base, self.prior_cov)
        self._n_pending = 0
        self.n_conditioned = 0

    def _flush(self) -> None:
        n = self._n_pending
        if n:
            rows = np.swapaxes(self._pending[:n], 0, 1)                     # [C, n, m]
            # A matrix times its own transpose: BLAS syrk, exactly symmetric.
            self._base -= np.matmul(np.swapaxes(rows, 1, 2), rows)         # U^T U [C, m, m]
            self._n_pending = 0

    def _products(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Sigma phi [C, m], mu^T phi [C]) for every channel."""
        n_channels, n_basis = self.mean.shape
        n = self._n_pending
        cov_rows = n_channels * n_basis
        products = self._rows[:cov_rows + n_channels * (1 + n)] @ phi
        s = products[:cov_rows].reshape(n_channels, n_basis)              # Sigma_base phi
        if n:                                                                # - U^T (U phi)
            u_phi = products[cov_rows + n_channels:].reshape(n, n_channels)
            s -= np.matmul(u_phi.T[:, None, :], np.swapaxes(self._pending[:n], 0, 1))[:, 0]
        return s, products[cov_rows:cov_rows + n_channels]

    def condition(self, phi: np.ndarray, y: np.ndarray) -> None:
        """Rank-1 Bayes update of every channel on one observation y [C] at phi [m]."""
        s, mean_phi = self._products(phi)                      # S22: Sigma phi
        d = s @ phi                                            # phi^T Sigma phi
        d += self.noise_var
        innovation = y - mean_phi
        innovation /= d
        self.mean += s * innovation[:, None]                   # S20
        np.divide(s, np.sqrt(d)[:, None], out=self._pending[self._n_pending])  # S21: u
        self._n_pending += 1                                   # Sigma -= u u^T = s s^T / d
        if self._n_pending == len(self._pending):
            self._flush()
        self.n_conditioned += 1

    def condition_batch(self, phi: np.ndarray, y: np.ndarray) -> None:
        """Closed-form update on n observations at once: phi [n, m], y [n, C]."""
        if len(phi) == 0:
            return
        self._flush()
        a = phi.T @ phi                                        # [m, m]
        b = (phi.T @ y).T                                      # [C, m]
        m = a.shape[0]
        cov = self._base
        a_cov = np.matmul(a, cov)                              # [C, m, m]  A Sigma
        big_m = a_cov + self.noise_var[:, None, None] * np.eye(m)
        rhs = np.concatenate([(b - self.mean @ a.T)[:, :, None], a_cov], axis=2)
        solved = np.linalg.solve(big_m, rhs)                   # M^-1 [b - A mu, A Sigma]
        correction = np.matmul(cov, solved)
        self.mean += correction[:, :, 0]
        new_cov = cov - correction[:, :, 1:]
        np.copyto(self._base, 0.5 * (new_cov + np.swapaxes(new_cov, 1, 2)))
        self.n_conditioned += len(phi)

    def mean_at(self, phi: np.ndarray) -> np.ndarray:
        """Posterior mean trajectory at basis values [..., m] -> [..., C] (S24-S26)."""
        return phi @ self.mean.T

    def std_at(self, phi: np.ndarray) -> np.ndarray:
        """Posterior standard deviation of each channel at phi [m] -> [C]."""
        variance = self._products(phi)[0] @ phi
        return np.sqrt(np.maximum(variance, 0.0))


class JointPosterior:
    """One posterior over all channels' weights with the full cross-channel covariance.

    The weights are stacked channel-major, w = [w_1; ...; w_C] (C m). An observation of all
    C channels at phase v is y* = H w + noise with H = I_C (x) phi^T, conditioned as one
    C-dimensional update (S20-S22 with Sigma_y* = diag(sigma_y^2)).
    """

    def __init__(self, mean: np.ndarray, cov: np.ndarray, noise_var: np.ndarray) -> None:
        mean = np.asarray(mean, dtype=np.float64)
        self.n_channels, self.n_basis = mean.shape
        self.prior_mean = mean.reshape(-1).copy()
        self.prior_cov = np.array(cov, dtype=np.float64)
        self.noise_var = np.array(noise_var, dtype=np.float64)
        self.mean_flat = self.prior_mean.copy()
        self.cov = self.prior_cov.copy()
        self.n_conditioned = 0

    @property
    def mean(self) -> np.ndarray:
        """The weight means as [C, m]."""
        return self.mean_flat.reshape(self.n_channels, self.n_basis)

    def reset(self) -> None:
        np.copyto(self.mean_flat, self.prior_mean)
        np.copyto(self.cov, self.prior_cov)
        self.n_conditioned = 0

    def _cov_h(self, phi: np.ndarray) -> np.ndarray:
        """Sigma H^T [C m, C]."""
        c, m = self.n_channels, self.n_basis
        return (self.cov.reshape(c * m, c, m) @ phi)

    def condition(self, phi: np.ndarray, y: np.ndarray) -> None:
        """Bayes update on one observation of all channels y [C] at phi [m] (S20-S22)."""
        c, m = self.n_channels, self.n_basis
        cov_h = self._cov_h(phi)                                 # [Cm, C]
        s = cov_h.reshape(c, m, c).transpose(2, 0, 1) @ phi      # H Sigma H^T [C, C]
        s = 0.5 * (s + s.T)
        s[np.diag_indices(c)] += self.noise_var
        gain = np.linalg.solve(s, cov_h.T).T                     # L = Sigma H^T S^-1
        innovation = y - self.mean @ phi
        self.mean_flat += gain @ innovation
        self.cov -= gain @ cov_h.T
        self.cov = 0.5 * (self.cov + self.cov.T)
        self.n_conditioned += 1

    def condition_batch(self, phi: np.ndarray, y: np.ndarray) -> None:
        """Closed-form update on n observations of all channels: phi [n, m], y [n, C]."""
        if len(phi) == 0:
            return
        c, m = self.n_channels, self.n_basis
        a = phi.T @ phi
        b = (phi.T @ y).T.reshape(-1)
        cov = self.cov
        # (I_C (x) A) Sigma, block by block.
        a_cov = np.einsum("ij,ajb->aib", a, cov.reshape(c, m, c * m)).reshape(c * m, c * m)
        big_m = a_cov + np.diag(np.repeat(self.noise_var, m))
        a_mean = (self.mean @ a.T).reshape(-1)
        solved = np.linalg.solve(big_m, np.column_stack([b - a_mean, a_cov]))
        correction = cov @ solved
        self.mean_flat = self.mean_flat + correction[:, 0]
        new_cov = cov - correction[:, 1:]
        self.cov = 0.5 * (new_cov + new_cov.T)
        self.n_conditioned += len(phi)

    def mean_at(self, phi: np.ndarray) -> np.ndarray:
        return phi @ self.mean.T

    def std_at(self, phi: np.ndarray) -> np.ndarray:
        c, m = self.n_channels, self.n_basis
        blocks = self.cov.reshape(c, m, c, m)[np.arange(c), :, np.arange(c), :]  # [C, m, m]
        variance = np.matmul(np.matmul(blocks, phi), phi)
        return np.sqrt(np.maximum(variance, 0.0))
