"""Rates of the robot side: receive at 100 Hz, send to the controller at 50 Hz.

Appendix III-A: the compensation receives the (delayed) operator data at 100 Hz and
transmits to the robot controller at 50 Hz. :class:`RateDivider` says which ticks of
a fast loop are also ticks of a slower one, for any pair of rates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.timebase import NS_PER_S, TICK_RATE_HZ

RECEIVE_RATE_HZ = TICK_RATE_HZ
"""Appendix III-A: the robot side receives the operator's stream at 100 Hz."""
CONTROLLER_RATE_HZ = 50
"""Appendix III-A: the compensation sends to the robot controller at 50 Hz."""


@dataclass(frozen=True)
class RateDivider:
    """Tick k of a loop at ``input_hz`` is due at ``output_hz`` when floor(k out/in) steps.

    Tick 0 is always due; with an integer ratio every (in/out)-th tick is (100 -> 50 Hz:
    ticks 0, 2, 4, ...); otherwise due ticks are spread as evenly as the ticks allow.
    """

    input_hz: float = RECEIVE_RATE_HZ
    output_hz: float = CONTROLLER_RATE_HZ

    def __post_init__(self) -> None:
        if not self.input_hz > 0 or not self.output_hz > 0:
            raise ConfigError("rates must be positive")
        if self.output_hz > self.input_hz:
            raise ConfigError(f"cannot run at {self.output_hz:g} Hz inside a "
                              f"{self.input_hz:g} Hz loop")

    def _bucket(self, tick: np.ndarray) -> np.ndarray:
        return np.floor(tick * (self.output_hz / self.input_hz) + 1e-9).astype(np.int64)

    def is_due(self, tick: int) -> bool:
        """True when input tick ``tick`` (>= 0) is also an output tick."""
        if tick < 0:
            raise ValueError("ticks start at 0")
        if tick == 0:
            return True
        buckets = self._bucket(np.array([tick - 1, tick]))
        return bool(buckets[1] != buckets[0])

    def due_mask(self, n_ticks: int) -> np.ndarray:
        """A boolean mask over the first ``n_ticks`` input ticks."""
        buckets = self._bucket(np.arange(-1, n_ticks))
        mask = np.diff(buckets) != 0
        if n_ticks:
            mask[0] = True
        return mask


def tick_times_ns(start_ns: int, n_ticks: int, rate_hz: float = TICK_RATE_HZ) -> np.ndarray:
    """The times of ``n_ticks`` ticks at ``rate_hz`` from ``start_ns`` (int64, rounded)."""
    if not rate_hz > 0:
        raise ConfigError("rate must be positive")
    return start_ns + np.rint(np.arange(n_ticks) * (NS_PER_S / rate_hz)).astype(np.int64)
