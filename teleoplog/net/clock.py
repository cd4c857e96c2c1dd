"""The robot's clock as seen from the operator's: offset, drift and reading noise.

The paper synchronises both clocks with NTP (Appendix III-C; < 1 ms apart on a LAN)
and measures the forward delay as tau_f = clock_robot(t) - timestamp_operator (S8).
A residual synchronisation error enters that measurement directly:

    clock_robot(t) = t + offset + drift_ppm 1e-6 (t - epoch) + noise,  noise ~ N(0, sigma)

where t is the true time (the operator's clock, the replay's time base). A perfect
clock (the default) makes the measured tau_f the true one.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.spec import format_seconds, parse_duration_ns, parse_float, parse_spec


@dataclass(frozen=True)
class ClockError:
    """How far the robot's clock is from the operator's (an NTP error model)."""

    offset_ns: int = 0
    drift_ppm: float = 0.0
    noise_std_ns: int = 0
    epoch_ns: int = 0

    def __post_init__(self) -> None:
        if self.noise_std_ns < 0:
            raise ConfigError("clock: noise cannot be negative")
        if abs(self.drift_ppm) >= 1e6:
            raise ConfigError(f"clock: drift of {self.drift_ppm:g} ppm is not a clock")

    @property
    def is_perfect(self) -> bool:
        """True when the robot's clock reads the true time."""
        return self.offset_ns == 0 and self.drift_ppm == 0.0 and self.noise_std_ns == 0

    def error_ns(self, true_ns: np.ndarray | int) -> np.ndarray:
        """The deterministic error (offset + drift) at true time(s) ``true_ns``, float ns."""
        t = np.asarray(true_ns, dtype=np.float64)
        return self.offset_ns + self.drift_ppm * 1e-6 * (t - self.epoch_ns)

    def read(self, true_ns: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """What the robot's clock shows at the true times ``true_ns`` (int64 ns)."""
        true_ns = np.asarray(true_ns, dtype=np.int64)
        if self.is_perfect:
            return true_ns.copy()
        error = self.error_ns(true_ns)
        if self.noise_std_ns:
            if rng is None:
                raise ConfigError("clock: a noisy clock needs a random generator")
            error = error + self.noise_std_ns * rng.standard_normal(true_ns.shape)
        return true_ns + np.rint(error).astype(np.int64)

    def to_dict(self) -> dict[str, Any]:
        """Plain data, accepted by :meth:`parse`."""
        return {"offset": format_seconds(self.offset_ns), "drift_ppm": self.drift_ppm,
                "noise": format_seconds(self.noise_std_ns), "epoch": format_seconds(self.epoch_ns)}

    @classmethod
    def parse(cls, spec: str | Mapping[str, Any] | None) -> ClockError:
        """``offset=0.5ms,drift_ppm=20,noise=50us[,epoch=..]`` (or ``ntp:...``, a dict, None)."""
        if spec is None:
            return cls()
        if isinstance(spec, str):
            text = spec.strip()
            spec = text if ":" in text.split("=")[0] else f"ntp:{text}"
        elif "kind" not in spec:
            spec = {"kind": "ntp", **spec}
        parsed = parse_spec(spec)
        if parsed.kind not in ("ntp", "clock"):
            raise ConfigError(f"unknown clock kind {parsed.kind!r} (expected ntp)")
        p = parsed.take({"offset", "drift_ppm", "noise", "epoch"})
        return cls(parse_duration_ns(p.get("offset", 0), "clock: offset", allow_negative=True),
                   parse_float(p.get("drift_ppm", 0.0), "clock: drift_ppm"),
                   parse_duration_ns(p.get("noise", 0), "clock: noise"),
                   parse_duration_ns(p.get("epoch", 0), "clock: epoch", allow_negative=True))
