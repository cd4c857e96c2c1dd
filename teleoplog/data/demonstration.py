"""One recorded demonstration of a task: the input of ProMP learning (Appendix IV-B)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from teleoplog.errors import ConfigError


@dataclass(frozen=True)
class Demonstration:
    """A demonstrated whole-body motion on named channels, with the rest before it.

    ``stamps_ns`` are the sample times (int64 ns, strictly increasing); ``values`` are the
    channel values (SI units: m for Cartesian channels, rad for postures) in the order of
    ``channels``; ``task`` names the motion category k. ``source`` optionally names where the
    demonstration came from (a log file); it is recorded in the model file.
    """

    stamps_ns: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    task: str
    source: str = ""
    metadata: dict[str, str] = field(default_factory=dict, compare=False)
    """The log's ``demonstration`` metadata record (dataset, split, repetition...)."""

    def __post_init__(self) -> None:
        stamps = np.asarray(self.stamps_ns, dtype=np.int64)
        values = np.asarray(self.values, dtype=np.float64)
        name = f"demonstration {self.source or '?'} of task {self.task!r}"
        if stamps.ndim != 1 or values.ndim != 2 or values.shape[0] != stamps.shape[0]:
            raise ConfigError(f"{name}: expected stamps[T] and values[T, C], "
                              f"got {stamps.shape} and {values.shape}")
        if values.shape[1] != len(self.channels):
            raise ConfigError(f"{name}: {values.shape[1]} value columns for "
                              f"{len(self.channels)} channels")
        if len(set(self.channels)) != len(self.channels):
            raise ConfigError(f"{name}: duplicate channel names")
        if stamps.shape[0] >= 2 and np.any(np.diff(stamps) <= 0):
            raise ConfigError(f"{name}: time stamps are not strictly increasing")
        if not np.all(np.isfinite(values)):
            raise ConfigError(f"{name}: values contain NaN or infinity")
        object.__setattr__(self, "stamps_ns", stamps)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "channels", tuple(self.channels))

    @property
    def duration_ns(self) -> int:
        """Time between the first and the last sample."""
        return int(self.stamps_ns[-1] - self.stamps_ns[0]) if len(self.stamps_ns) else 0

    def on_channels(self, channels: tuple[str, ...]) -> np.ndarray:
        """The values re-ordered onto ``channels`` (a subset or permutation of ours)."""
        position = {c: i for i, c in enumerate(self.channels)}
        missing = [c for c in channels if c not in position]
        if missing:
            raise ConfigError(f"demonstration {self.source or '?'} of task {self.task!r} "
                              f"lacks channels: {', '.join(missing)}")
        return self.values[:, [position[c] for c in channels]]
