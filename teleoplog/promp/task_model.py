"""The learned model of one task k: a ProMP per channel and its time modulation (S16, S18)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from teleoplog.timebase import NS_PER_S


@dataclass(frozen=True)
class TaskModel:
    """The N ProMPs of task k, all over the same phase v in [0, 1] (Appendix IV-B).

    ``weight_mean`` [C, m] and ``weight_cov`` [C, m, m] are mu_w and Sigma_w of each channel
    (S16). ``joint_weight_cov`` [C m, C m] is the optional full covariance across channels
    (channel-major: the block (a, b) is the covariance of channel a's and b's weights); its
    diagonal blocks equal ``weight_cov``. ``alphas`` is S_alpha,k (S18): for demonstration i,
    alpha_i = mean_duration / duration_i, so a phase advances as v = alpha t / mean_duration
    and a faster-than-average motion has alpha > 1. ``durations_ns`` are the motions'
    durations (onset to end), ``sources`` where the demonstrations came from.
    """

    name: str
    channels: tuple[str, ...]
    weight_mean: np.ndarray
    weight_cov: np.ndarray
    alphas: np.ndarray
    durations_ns: np.ndarray
    joint_weight_cov: np.ndarray | None = None
    sources: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        # C-contiguous float64 arrays: the same numbers give the same results (BLAS takes
        # different paths for differently laid out arrays).
        for name in ("weight_mean", "weight_cov", "alphas", "joint_weight_cov"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, np.ascontiguousarray(value, dtype=np.float64))
        object.__setattr__(self, "durations_ns",
                           np.ascontiguousarray(self.durations_ns, dtype=np.int64))

    @property
    def n_demonstrations(self) -> int:
        return int(len(self.alphas))

    @cached_property
    def mean_duration_ns(self) -> int:
        """The mean duration of the demonstrated motions (the phase's time unit)."""
        return int(round(float(np.mean(self.durations_ns))))

    @cached_property
    def mean_duration_s(self) -> float:
        return self.mean_duration_ns / NS_PER_S

    def mean_trajectory(self, phi: np.ndarray) -> np.ndarray:
        """Prior mean Phi mu_w at basis values ``phi`` [..., m] -> [..., C]."""
        return phi @ self.weight_mean.T

    def std_trajectory(self, phi: np.ndarray) -> np.ndarray:
        """Prior standard deviation sqrt(phi^T Sigma_w phi) per channel, [..., m] -> [..., C]."""
        variance = np.einsum("...i,cij,...j->...c", phi, self.weight_cov, phi)
        return np.sqrt(np.maximum(variance, 0.0))
