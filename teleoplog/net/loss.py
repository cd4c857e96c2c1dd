"""Packet loss: none, independent (Bernoulli), or in bursts (Gilbert-Elliott, 2 states).

Each model returns, for ``n`` consecutive packets, a boolean mask of the lost ones,
drawn from an explicitly passed :class:`numpy.random.Generator`.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.spec import Spec, SpecModel, parse_float, parse_probability


class LossModel(SpecModel):
    """Which of ``n`` consecutive packets the network drops."""

    kind: ClassVar[str]

    @abstractmethod
    def lost(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """A boolean mask of length ``n``, True for a lost packet."""

    @property
    @abstractmethod
    def loss_rate(self) -> float:
        """The long-run fraction of lost packets."""



@dataclass(frozen=True)
class NoLoss(LossModel):
    """Every packet arrives (the paper's setting)."""

    kind: ClassVar[str] = "none"

    def lost(self, n: int, rng: np.random.Generator) -> np.ndarray:  # noqa: D102
        return np.zeros(n, dtype=bool)

    @property
    def loss_rate(self) -> float:  # noqa: D102
        return 0.0

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {}

    @classmethod
    def from_spec(cls, spec: Spec) -> NoLoss:  # noqa: D102
        spec.take(set())
        return cls()


@dataclass(frozen=True)
class BernoulliLoss(LossModel):
    """Each packet is lost independently with probability p (netem ``loss random P``)."""

    p: float
    kind: ClassVar[str] = "bernoulli"

    def __post_init__(self) -> None:
        if not 0.0 <= self.p <= 1.0:
            raise ConfigError(f"bernoulli: p must be in [0, 1], got {self.p:g}")

    def lost(self, n: int, rng: np.random.Generator) -> np.ndarray:  # noqa: D102
        return rng.random(n) < self.p

    @property
    def loss_rate(self) -> float:  # noqa: D102
        return self.p

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"p": repr(float(self.p))}

    @classmethod
    def from_spec(cls, spec: Spec) -> BernoulliLoss:  # noqa: D102
        p = spec.take({"p"}, positional="p")
        spec.require(p, "p")
        return cls(parse_probability(p["p"], "bernoulli: p"))


@dataclass(frozen=True)
class GilbertElliottLoss(LossModel):
    """A 2-state Markov chain, Good and Bad (netem ``loss gemodel p r 1-h 1-k``).

    P(G -> B) = p, P(B -> G) = r; a packet is lost with probability ``bad_loss`` (1-h) in
    state B and ``good_loss`` (1-k) in state G. The chain starts in its stationary law
    pi_B = p / (p + r). Long-run loss rate: pi_B bad_loss + (1 - pi_B) good_loss. With
    bad_loss = 1 and good_loss = 0 (Gilbert's model) the bursts of consecutive losses
    have a geometric length of mean 1/r, and the runs of received packets mean 1/p.
    """

    p: float
    r: float
    bad_loss: float = 1.0
    good_loss: float = 0.0
    kind: ClassVar[str] = "gilbert-elliott"

    def __post_init__(self) -> None:
        for name in ("p", "r", "bad_loss", "good_loss"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ConfigError(f"gilbert-elliott: {name} must be in [0, 1], got {value:g}")

    @property
    def bad_fraction(self) -> float:
        """pi_B, the stationary probability of the Bad state."""
        total = self.p + self.r
        return 0.0 if total == 0 else self.p / total

    @property
    def loss_rate(self) -> float:  # noqa: D102
        pi_bad = self.bad_fraction
        return pi_bad * self.bad_loss + (1.0 - pi_bad) * self.good_loss

    @property
    def mean_burst_length(self) -> float:
        """Mean sojourn in the Bad state, 1/r (in packets): the mean loss burst of Gilbert's
        model (bad_loss = 1, good_loss = 0)."""
        return math.inf if self.r == 0 else 1.0 / self.r

    def states(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """The chain's states for ``n`` packets (True = Bad), drawn sojourn by sojourn.

        Sojourns are geometric: Good lasts Geom(p) packets, Bad Geom(r) (>= 1 each).
        """
        if n == 0:
            return np.zeros(0, dtype=bool)
        bad = bool(rng.random() < self.bad_fraction) if self.p + self.r > 0 else False
        lengths: list[np.ndarray] = []
        covered = 0
        while covered < n:
            pairs = max(16, int(1.2 * n * (self.p * self.r) / max(self.p + self.r, 1e-12)) + 16)
            first, second = (self.r, self.p) if bad else (self.p, self.r)
            block = np.empty(2 * pairs, dtype=np.int64)
            block[0::2] = _geometric(first, pairs, n, rng)
            block[1::2] = _geometric(second, pairs, n, rng)
            lengths.append(block)
            covered += int(np.minimum(block, n).sum())
        runs = np.minimum(np.concatenate(lengths), n)
        run_is_bad = np.zeros(runs.size, dtype=bool)
        run_is_bad[(0 if bad else 1)::2] = True
        return np.repeat(run_is_bad, runs)[:n]

    def lost(self, n: int, rng: np.random.Generator) -> np.ndarray:  # noqa: D102
        bad = self.states(n, rng)
        return rng.random(n) < np.where(bad, self.bad_loss, self.good_loss)

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"p": repr(float(self.p)), "r": repr(float(self.r)),
                "bad_loss": repr(float(self.bad_loss)), "good_loss": repr(float(self.good_loss))}

    @classmethod
    def from_spec(cls, spec: Spec) -> GilbertElliottLoss:
        """``gilbert-elliott:p=..,r=..[,bad_loss=1][,good_loss=0]`` or, for Gilbert's model,
        ``gilbert-elliott:loss=RATE,burst=MEAN_BURST`` (r = 1/burst, p = r rate / (1 - rate))."""
        p = spec.take({"p", "r", "bad_loss", "good_loss", "loss", "burst"})
        if "loss" in p or "burst" in p:
            if {"p", "r", "bad_loss", "good_loss"} & set(p):
                raise ConfigError("gilbert-elliott: give p/r or loss/burst, not both")
            spec.require(p, "loss", "burst")
            rate = parse_probability(p["loss"], "gilbert-elliott: loss")
            burst = parse_float(p["burst"], "gilbert-elliott: burst", low=1.0)
            if rate >= 1.0:
                raise ConfigError("gilbert-elliott: a loss rate of 1 has no bursts; use < 1")
            r = 1.0 / burst
            p_gb = r * rate / (1.0 - rate)
            if p_gb > 1.0:
                raise ConfigError(f"gilbert-elliott: loss={rate:g} with burst={burst:g} is "
                                  "impossible (needs P(G->B) > 1); lengthen the bursts")
            return cls(p_gb, r)
        spec.require(p, "p", "r")
        return cls(parse_probability(p["p"], "gilbert-elliott: p"),
                   parse_probability(p["r"], "gilbert-elliott: r"),
                   parse_probability(p.get("bad_loss", 1.0), "gilbert-elliott: bad_loss"),
                   parse_probability(p.get("good_loss", 0.0), "gilbert-elliott: good_loss"))


def _geometric(leave: float, size: int, cap: int, rng: np.random.Generator) -> np.ndarray:
    """Sojourn lengths (>= 1) when the state is left with probability ``leave`` each packet."""
    if leave <= 0.0:
        return np.full(size, cap, dtype=np.int64)
    return rng.geometric(leave, size).astype(np.int64)
