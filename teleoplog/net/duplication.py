"""Packet duplication: a delivered packet arrives twice with probability p.

The copy arrives ``gap`` after the original (default 0: the same instant, as when a
link layer retransmits a frame whose acknowledgement was lost). A lost packet has no
copy: a packet is either lost, delivered once, or delivered twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.spec import format_seconds, parse_duration_ns, parse_probability, parse_spec


@dataclass(frozen=True)
class Duplication:
    """netem ``duplicate P``: each packet is sent twice with probability p."""

    p: float = 0.0
    gap_ns: int = 0

    def __post_init__(self) -> None:
        if not 0.0 <= self.p <= 1.0:
            raise ConfigError(f"duplicate: p must be in [0, 1], got {self.p:g}")
        if self.gap_ns < 0:
            raise ConfigError("duplicate: gap cannot be negative")

    def duplicated(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """A boolean mask of length ``n``: True where a packet has a copy."""
        return rng.random(n) < self.p

    def to_spec(self) -> str:
        """The spec that rebuilds it (see :meth:`parse`)."""
        return f"duplicate:p={float(self.p)!r},gap={format_seconds(self.gap_ns)}"

    def to_dict(self) -> dict[str, Any]:
        """A plain dict that :meth:`parse` accepts."""
        return {"kind": "duplicate", "p": float(self.p), "gap": format_seconds(self.gap_ns)}

    @classmethod
    def parse(cls, spec: str | float | dict[str, Any] | None) -> Duplication:
        """A probability (``0.01``, ``1%``), ``duplicate:p=..[,gap=..]``, a dict, or None."""
        if spec is None:
            return cls()
        if isinstance(spec, int | float) and not isinstance(spec, bool):
            return cls(parse_probability(spec, "duplicate"))
        if isinstance(spec, str) and ":" not in spec and "=" not in spec:
            if spec.strip().lower() == "none":
                return cls()
            return cls(parse_probability(spec, "duplicate"))
        parsed = parse_spec(spec)
        if parsed.kind not in ("duplicate", "dup"):
            raise ConfigError(f"unknown duplication kind {parsed.kind!r} (expected duplicate)")
        p = parsed.take({"p", "gap"})
        parsed.require(p, "p")
        return cls(parse_probability(p["p"], "duplicate: p"),
                   parse_duration_ns(p.get("gap", 0), "duplicate: gap"))
