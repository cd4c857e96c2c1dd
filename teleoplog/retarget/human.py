"""A human motion stream: Xsens MVN segment positions and orientations over time."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplog.data.importers.xsens import XSENS_SEGMENTS
from teleoplog.errors import ImportFormatError

MVN_SEGMENTS = XSENS_SEGMENTS
"""The 23 segments of the Xsens MVN biomechanical model, in MVN's standard order."""


@dataclass(frozen=True)
class HumanMotion:
    """T samples of the 23 MVN segments in the Xsens world frame (z up, metres).

    ``stamps_ns`` int64[T] strictly increasing; ``positions`` float64[T, 23, 3] (segment
    origins); ``orientations_wxyz`` float64[T, 23, 4] unit quaternions, segment to world.
    """

    stamps_ns: np.ndarray
    segment_names: tuple[str, ...]
    positions: np.ndarray
    orientations_wxyz: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.stamps_ns)
        k = len(self.segment_names)
        if n == 0:
            raise ImportFormatError("human motion has no samples")
        if self.positions.shape != (n, k, 3) or self.orientations_wxyz.shape != (n, k, 4):
            raise ImportFormatError(
                f"human motion arrays {self.positions.shape}/{self.orientations_wxyz.shape} "
                f"do not fit {n} samples of {k} segments"
            )
        if len(set(self.segment_names)) != k:
            raise ImportFormatError("human motion has duplicate segment names")
        if n > 1 and np.any(np.diff(self.stamps_ns) <= 0):
            raise ImportFormatError("human motion stamps are not strictly increasing")

    def __len__(self) -> int:
        return len(self.stamps_ns)

    def segment(self, name: str) -> int:
        """Index of a segment by name; ImportFormatError if the stream lacks it."""
        try:
            return self.segment_names.index(name)
        except ValueError:
            raise ImportFormatError(f"human motion has no segment {name!r}") from None

    def position(self, name: str) -> np.ndarray:
        """Positions (T x 3) of a segment's origin."""
        return self.positions[:, self.segment(name)]

    def orientation(self, name: str) -> np.ndarray:
        """Orientations (T x 4, w x y z) of a segment."""
        return self.orientations_wxyz[:, self.segment(name)]
