"""A demonstration: one recorded motion of one task, on named channels."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Demonstration:
    """``values[T, C]`` on ``channels`` at ``stamps_ns`` (int64), labelled with its task."""

    stamps_ns: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    task: str
    source: str = ""
    metadata: dict[str, str] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample."""
        return float(self.stamps_ns[-1] - self.stamps_ns[0]) / 1e9 if len(self.stamps_ns) else 0.0
