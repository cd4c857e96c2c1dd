"""One-way delay models: the deterministic part plus the jitter of S3/S4.

Every model draws ``n`` per-packet delays, in integer nanoseconds, from an explicitly
passed :class:`numpy.random.Generator`. A delay is never negative: a draw below zero is
clipped to 0 (the packet leaves at once; Linux netem does the same with a negative
``time_to_send`` offset). Clipping, not resampling, keeps one draw per packet, so the
same seed always gives the same delay to the same packet. For the paper's model the
mean is 7.5 standard deviations above 0 (S6) and clipping never happens in practice.

A call to :meth:`DelayModel.sample` is one realisation of ``n`` consecutive packets:
models with memory (AR(1) jitter, traces) start afresh at every call.
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.spec import Spec, SpecModel, format_seconds, parse_duration_ns, parse_float

PAPER_JITTER_RATIO = 2.0 / 15.0
"""S6: the paper's jitter, sigma_tau_f = 2/15 tau_f,D."""


def clip_to_delays(raw_ns: np.ndarray) -> np.ndarray:
    """Float nanoseconds to int64 delays, clipped at 0 (no packet arrives before it is sent)."""
    return np.rint(np.maximum(raw_ns, 0.0)).astype(np.int64)


class DelayModel(SpecModel):
    """A distribution (or a trace) of per-packet one-way delays."""

    kind: ClassVar[str]

    @property
    @abstractmethod
    def nominal_ns(self) -> int:
        """The deterministic part tau_D of S3/S4 (the location parameter of the model)."""

    @abstractmethod
    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` raw delays in float ns (may be negative before clipping)."""

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` consecutive packets' delays, int64 ns, all >= 0."""
        if n < 0:
            raise ValueError(f"cannot draw {n} delays")
        if n == 0:
            return np.zeros(0, dtype=np.int64)
        return clip_to_delays(np.asarray(self._draw_ns(n, rng), dtype=np.float64))

    def recorded_losses(self, n: int) -> np.ndarray:
        """Packets a recorded trace says the link lost (a model records none)."""
        return np.zeros(n, dtype=bool)

    def recorded_copies(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Extra arrivals a recorded trace holds, as (packet index, delay) (a model: none)."""
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)



def _check_jitter(kind: str, name: str, value_ns: int) -> None:
    if value_ns < 0:
        raise ConfigError(f"{kind}: {name} cannot be negative")


@dataclass(frozen=True)
class ConstantDelay(DelayModel):
    """tau = tau_D for every packet (S7, S9-S10: the paper's backward delay)."""

    delay_ns: int
    kind: ClassVar[str] = "constant"

    def __post_init__(self) -> None:
        if self.delay_ns < 0:
            raise ConfigError("constant: a delay cannot be negative")

    @property
    def nominal_ns(self) -> int:  # noqa: D102
        return self.delay_ns

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return np.full(n, float(self.delay_ns))

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"delay": format_seconds(self.delay_ns)}

    @classmethod
    def from_spec(cls, spec: Spec) -> ConstantDelay:  # noqa: D102
        p = spec.take({"delay"}, positional="delay")
        spec.require(p, "delay")
        return cls(parse_duration_ns(p["delay"], "constant: delay"))


@dataclass(frozen=True)
class NormalDelay(DelayModel):
    """tau = tau_D + N(0, sigma) (S3 with a normal jitter, S5), clipped at 0."""

    mean_ns: int
    std_ns: int
    kind: ClassVar[str] = "normal"

    def __post_init__(self) -> None:
        if self.mean_ns < 0:
            raise ConfigError(f"{self.kind}: the mean delay cannot be negative")
        _check_jitter(self.kind, "std", self.std_ns)

    @property
    def nominal_ns(self) -> int:  # noqa: D102
        return self.mean_ns

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self.mean_ns + self.std_ns * rng.standard_normal(n)

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"mean": format_seconds(self.mean_ns), "std": format_seconds(self.std_ns)}

    @classmethod
    def from_spec(cls, spec: Spec) -> NormalDelay:  # noqa: D102
        p = spec.take({"mean", "std"})
        spec.require(p, "mean", "std")
        return cls(parse_duration_ns(p["mean"], "normal: mean"),
                   parse_duration_ns(p["std"], "normal: std"))


@dataclass(frozen=True)
class PaperDelay(DelayModel):
    """The paper's forward delay: tau_f = tau_f,D + N(0, 2/15 tau_f,D) (S3, S5, S6)."""

    tau_fd_ns: int
    kind: ClassVar[str] = "paper"

    def __post_init__(self) -> None:
        if self.tau_fd_ns < 0:
            raise ConfigError("paper: tau_fd cannot be negative")

    @property
    def std_ns(self) -> float:
        """S6: sigma_tau_f = 2/15 tau_f,D."""
        return PAPER_JITTER_RATIO * self.tau_fd_ns

    @property
    def nominal_ns(self) -> int:  # noqa: D102
        return self.tau_fd_ns

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self.tau_fd_ns + self.std_ns * rng.standard_normal(n)

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"tau_fd": format_seconds(self.tau_fd_ns)}

    @classmethod
    def from_spec(cls, spec: Spec) -> PaperDelay:  # noqa: D102
        p = spec.take({"tau_fd"}, positional="tau_fd")
        spec.require(p, "tau_fd")
        return cls(parse_duration_ns(p["tau_fd"], "paper: tau_fd"))


@dataclass(frozen=True)
class UniformDelay(DelayModel):
    """tau ~ U[low, high] (netem's default jitter: ``delay MEAN JITTER`` = U[mean +- jitter])."""

    low_ns: int
    high_ns: int
    kind: ClassVar[str] = "uniform"

    def __post_init__(self) -> None:
        if self.low_ns < 0:
            raise ConfigError("uniform: low cannot be negative")
        if self.high_ns < self.low_ns:
            raise ConfigError("uniform: high must be >= low")

    @property
    def nominal_ns(self) -> int:  # noqa: D102
        return (self.low_ns + self.high_ns) // 2

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(float(self.low_ns), float(self.high_ns), n)

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"low": format_seconds(self.low_ns), "high": format_seconds(self.high_ns)}

    @classmethod
    def from_spec(cls, spec: Spec) -> UniformDelay:
        """``uniform:low=..,high=..`` or netem's ``uniform:mean=..,jitter=..``."""
        p = spec.take({"low", "high", "mean", "jitter"})
        if "mean" in p or "jitter" in p:
            if "low" in p or "high" in p:
                raise ConfigError(
                    f"uniform: give low/high or mean/jitter, not both ({spec.text!r})")
            spec.require(p, "mean", "jitter")
            mean = parse_duration_ns(p["mean"], "uniform: mean")
            jitter = parse_duration_ns(p["jitter"], "uniform: jitter")
            if jitter > mean:
                raise ConfigError("uniform: jitter > mean would give negative delays")
            return cls(mean - jitter, mean + jitter)
        spec.require(p, "low", "high")
        return cls(parse_duration_ns(p["low"], "uniform: low"),
                   parse_duration_ns(p["high"], "uniform: high"))


@dataclass(frozen=True)
class CorrelatedNormalDelay(DelayModel):
    """Normal jitter correlated from packet to packet, an AR(1) process.

    x_0 ~ N(0, 1),  x_k = rho x_{k-1} + sqrt(1 - rho^2) e_k,  e_k ~ N(0, 1);
    tau_k = tau_D + sigma x_k (clipped at 0). The marginal law of every tau_k is that of
    :class:`NormalDelay` (mean tau_D, std sigma) and corr(tau_k, tau_{k+j}) = rho^j.
    (netem's ``delay D J C%`` correlates its uniform draws instead, which shrinks the
    jitter; this model keeps sigma exact.)
    """

    mean_ns: int
    std_ns: int
    rho: float
    kind: ClassVar[str] = "correlated-normal"

    def __post_init__(self) -> None:
        if self.mean_ns < 0:
            raise ConfigError(f"{self.kind}: the mean delay cannot be negative")
        _check_jitter(self.kind, "std", self.std_ns)
        if not -1.0 < self.rho < 1.0:
            raise ConfigError(f"{self.kind}: rho must be in (-1, 1), got {self.rho:g}")

    @property
    def nominal_ns(self) -> int:  # noqa: D102
        return self.mean_ns

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        from scipy.signal import lfilter  # imported here: scipy.signal costs every CLI 0.9 s

        innovations = rng.standard_normal(n)
        innovations[1:] *= np.sqrt(1.0 - self.rho**2)
        x = lfilter([1.0], [1.0, -self.rho], innovations)
        return self.mean_ns + self.std_ns * x

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"mean": format_seconds(self.mean_ns), "std": format_seconds(self.std_ns),
                "rho": repr(float(self.rho))}

    @classmethod
    def from_spec(cls, spec: Spec) -> CorrelatedNormalDelay:  # noqa: D102
        p = spec.take({"mean", "std", "rho"})
        spec.require(p, "mean", "std", "rho")
        return cls(parse_duration_ns(p["mean"], f"{cls.kind}: mean"),
                   parse_duration_ns(p["std"], f"{cls.kind}: std"),
                   parse_float(p["rho"], f"{cls.kind}: rho"))
