"""Heavy-tailed jitter as Linux netem draws it: ``distribution pareto | paretonormal``.

netem (``tc qdisc ... netem delay MU SIGMA distribution D``, the tool the paper used
to delay packets, Appendix III-A) does not sample a parametric law: iproute2 ships a
table of 4096 values t_j of a scaled inverse CDF, in units of 1/NETEM_DIST_SCALE
(int16, so |t| < 4), and the kernel returns ``MU + SIGMA * t_j`` for a uniformly drawn
j (``tabledist`` in sch_netem.c). The tables are built as in iproute2's netem/*.c:

- pareto (shape a = 3, scale 1, mean 3/2):  t_j = 4/3 ((1 - j/4096)^(-1/3) - 3/2),
  clipped at 32767/8192; so t >= -2/3 and the right tail is heavy.
- normal:  t_j ~= Phi^-1((4j + 1/2) / 16384) (iproute2 scans x on a 5e-5 grid).
- paretonormal = "0.25 normal + 0.75 pareto", combined *quantile by quantile* (the same
  j in both tables), not as a sum of independent draws:
  t_j = trunc((n_j + 3 p_j) / 4) in table units, n_j and p_j rounded to integers first.

The delays are then clipped at 0 like every model here (``MU`` must exceed
``2/3 SIGMA`` for the Pareto law to stay positive without clipping).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any, ClassVar

import numpy as np
from scipy.special import erf

from teleoplog.errors import ConfigError
from teleoplog.net.delay import DelayModel
from teleoplog.net.spec import Spec, format_seconds, parse_duration_ns

NETEM_DIST_SCALE = 8192
"""Fixed-point scale of netem's distribution tables (include/uapi/linux/pkt_sched.h)."""
NETEM_TABLE_ENTRIES = 4096
"""iproute2's tables have TABLESIZE / 4 = 16384 / 4 entries."""
_INT16_MIN, _INT16_MAX = -32768, 32767
PARETO_SHAPE = 3.0


def _pareto_entries() -> np.ndarray:
    """iproute2 pareto.c / paretovalue(): i = 65536 - 16 j, t = 4/3 ((i/65536)^(-1/a) - 1.5)."""
    i = 65536 - 16 * np.arange(NETEM_TABLE_ENTRIES, dtype=np.float64)
    value = (1.0 / np.power(i / 65536.0, 1.0 / PARETO_SHAPE) - 1.5) * (4.0 / 3.0)
    return np.rint(np.minimum(value * NETEM_DIST_SCALE, _INT16_MAX)).astype(np.int64)


def _normal_quantiles() -> np.ndarray:
    """iproute2 normal.c: scan x = -10, -10 + 5e-5, ... and keep, for each i, the last x with
    rint(16384 Phi(x)) = i; entry j is i = 4 j. (About Phi^-1((4j + 1/2) / 16384).)"""
    steps = np.full(int((10.05 + 10.0) / 0.00005) + 2, 0.00005)
    steps[0] = -10.0
    x = np.cumsum(steps)  # sequential sums, as the C loop's repeated `x += .00005`
    x = x[x < 10.05]
    index = np.rint(16384.0 * (0.5 + 0.5 * erf(x / np.sqrt(2.0)))).astype(np.int64)
    table = np.zeros(16384 + 1)
    table[index] = x  # later (larger) x overwrite earlier ones, as in the C loop
    return table[: 16384 : 4]


def _normal_entries() -> np.ndarray:
    """The normal table before the int16 clip (paretonormal.c combines unclipped values)."""
    return np.rint(_normal_quantiles() * NETEM_DIST_SCALE).astype(np.int64)


@cache
def netem_table(name: str) -> np.ndarray:
    """netem's distribution table ``name`` ('pareto', 'normal', 'paretonormal') as floats t_j."""
    if name == "pareto":
        entries = _pareto_entries()
    elif name == "normal":
        entries = np.clip(_normal_entries(), _INT16_MIN, _INT16_MAX)
    elif name == "paretonormal":
        combined = _normal_entries() + 3 * _pareto_entries()
        entries = np.clip(np.trunc(combined / 4.0), _INT16_MIN, _INT16_MAX).astype(np.int64)
    else:
        raise ValueError(f"no netem table {name!r}")
    table = entries.astype(np.float64) / NETEM_DIST_SCALE
    table.setflags(write=False)
    return table


@dataclass(frozen=True)
class _NetemTableDelay(DelayModel):
    """tau = mu + sigma * t_j, j uniform over netem's table (``tabledist``)."""

    mean_ns: int
    jitter_ns: int
    table_name: ClassVar[str]

    def __post_init__(self) -> None:
        if self.mean_ns < 0:
            raise ConfigError(f"{self.kind}: the mean delay cannot be negative")
        if self.jitter_ns < 0:
            raise ConfigError(f"{self.kind}: jitter cannot be negative")

    @property
    def nominal_ns(self) -> int:  # noqa: D102
        return self.mean_ns

    def _draw_ns(self, n: int, rng: np.random.Generator) -> np.ndarray:
        table = netem_table(self.table_name)
        return self.mean_ns + self.jitter_ns * table[rng.integers(0, table.size, n)]

    def params(self) -> dict[str, Any]:  # noqa: D102
        return {"mean": format_seconds(self.mean_ns), "jitter": format_seconds(self.jitter_ns)}

    @classmethod
    def from_spec(cls, spec: Spec) -> _NetemTableDelay:  # noqa: D102
        p = spec.take({"mean", "jitter"})
        spec.require(p, "mean", "jitter")
        return cls(parse_duration_ns(p["mean"], f"{cls.kind}: mean"),
                   parse_duration_ns(p["jitter"], f"{cls.kind}: jitter"))


@dataclass(frozen=True)
class ParetoDelay(_NetemTableDelay):
    """netem ``delay MEAN JITTER distribution pareto``: a Pareto (a = 3) heavy right tail."""

    kind: ClassVar[str] = "pareto"
    table_name: ClassVar[str] = "pareto"


@dataclass(frozen=True)
class ParetoNormalDelay(_NetemTableDelay):
    """netem ``delay MEAN JITTER distribution paretonormal``: 1/4 normal + 3/4 Pareto quantiles."""

    kind: ClassVar[str] = "pareto-normal"
    table_name: ClassVar[str] = "paretonormal"
