"""Figures of merit of a replay: what the operator sees against what the operator does.

Table S2 compares, per channel, the feedback the operator sees (the robot's achieved
state after the backward delay) with the operator's own non-delayed motion at the same
instant: RMS over the time both exist.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def interpolate_rows(stamps_ns: np.ndarray, values: np.ndarray, at_ns: np.ndarray) -> np.ndarray:
    """Linear interpolation of every column of ``values`` at ``at_ns``."""
    x = stamps_ns.astype(np.float64)
    return np.stack([np.interp(at_ns.astype(np.float64), x, values[:, j])
                     for j in range(values.shape[1])], axis=1)


def tracking_rms(
    truth_ns: np.ndarray,
    truth: np.ndarray,
    seen_ns: np.ndarray,
    seen: np.ndarray,
    window_ns: tuple[int, int] | None = None,
) -> np.ndarray:
    """Per-channel RMS of ``seen`` against ``truth`` interpolated at the ``seen`` stamps.

    Only samples inside the truth's time span (and ``window_ns`` if given) count.
    """
    low, high = int(truth_ns[0]), int(truth_ns[-1])
    if window_ns is not None:
        low, high = max(low, window_ns[0]), min(high, window_ns[1])
    inside = (seen_ns >= low) & (seen_ns <= high) & np.all(np.isfinite(seen), axis=1)
    if not inside.any():
        return np.full(truth.shape[1], np.nan)
    expected = interpolate_rows(truth_ns, truth, seen_ns[inside])
    return np.sqrt(np.mean((seen[inside] - expected) ** 2, axis=0))


def rms_by_channel(values: np.ndarray, channels: Sequence[str]) -> dict[str, float]:
    """A per-channel mapping of an RMS vector."""
    return {c: float(v) for c, v in zip(channels, values, strict=True)}
