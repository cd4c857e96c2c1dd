"""Normalised radial basis functions over the phase v in [0, 1] (S13)."""

from __future__ import annotations

import numpy as np

from teleoplog.errors import ConfigError

DEFAULT_N_BASIS = 25
"""Default number m of basis functions."""
_TINY = 1e-250


class RBFBasis:
    """The m normalised Gaussian bases of S13, centred at c_j = (j - 1) / (m - 1).

    phi_j(v) = exp(-(v - c_j)^2 / (2 h^2)) / sum_l exp(-(v - c_l)^2 / (2 h^2))

    S13 is printed with h = 1, which over v in [0, 1] makes every basis nearly flat; we read
    h as a width parameter. Default h = 1 / (m - 1), the spacing of the centres, so that each
    basis overlaps its neighbours (at a neighbour's centre it is still exp(-1/2) = 0.61 of its
    peak) and the m bases can represent any smooth motion of the phase.
    """

    def __init__(self, n_basis: int = DEFAULT_N_BASIS, width: float | None = None) -> None:
        if int(n_basis) < 2:
            raise ConfigError(f"the number of basis functions must be at least 2, got {n_basis}")
        self.n_basis = int(n_basis)
        self.width = float(width) if width is not None else 1.0 / (self.n_basis - 1)
        if not np.isfinite(self.width) or self.width <= 0:
            raise ConfigError(f"the basis width must be positive, got {width}")
        self.centres = np.linspace(0.0, 1.0, self.n_basis)
        self._half_inv_var = 0.5 / self.width**2
        self._centres_column = self.centres[:, None]
        self._ones = np.ones(self.n_basis)

    def __call__(self, phase: float | np.ndarray) -> np.ndarray:
        """Basis values at ``phase`` (scalar -> [m], array [...] -> [..., m]) (S13)."""
        if isinstance(phase, (float, int, np.floating)):
            exponent = self.centres - float(phase)
            exponent *= exponent
            exponent *= -self._half_inv_var
            values = np.exp(exponent, out=exponent)
            total = values.sum()
            if total > _TINY:
                values *= 1.0 / total
                return values
            return self._stable(np.asarray(phase, dtype=np.float64))
        phase = np.asarray(phase, dtype=np.float64)
        # Computed as [m, n] (the n phases on the long, contiguous axis: numpy's broadcasting
        # is slow along a short inner axis) and returned as its transpose, a [..., m] view.
        exponent = self._centres_column - phase.reshape(1, -1)
        np.square(exponent, out=exponent)
        exponent *= -self._half_inv_var
        values = np.exp(exponent, out=exponent)
        total = self._ones @ values
        if total.size and total.min() > _TINY:
            values *= np.divide(1.0, total, out=total)
            return values.T.reshape(*phase.shape, self.n_basis)
        return self._stable(phase)

    def _stable(self, phase: np.ndarray) -> np.ndarray:
        """Far outside [0, 1] (or with a tiny width) every exponential may underflow:
        subtracting the largest exponent first keeps the normalisation finite."""
        exponent = -self._half_inv_var * np.square(phase[..., None] - self.centres)
        exponent -= exponent.max(axis=-1, keepdims=True)
        values = np.exp(exponent)
        values /= values.sum(axis=-1, keepdims=True)
        return values

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, RBFBasis) and other.n_basis == self.n_basis
                and other.width == self.width)

    def __hash__(self) -> int:
        return hash((self.n_basis, self.width))

    def __repr__(self) -> str:
        return f"RBFBasis(n_basis={self.n_basis}, width={self.width!r})"
