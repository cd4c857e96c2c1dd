"""Where a motion is predicted: the prediction times and their targets, on a log's samples.

Shared by the predictions-ahead evaluation (:mod:`teleoplog.analysis.ahead`, S30) and the
LSTM baseline's training windows (:mod:`teleoplog.analysis.lstm`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplog.analysis.motions import EvalMotion


def sample_period_s(stamps_ns: np.ndarray) -> float:
    """The median sample period of a log, in seconds."""
    return float(np.median(np.diff(stamps_ns))) / 1e9


def ticks(duration_s: float, period_s: float) -> int:
    """A duration as a whole number of samples (at least one)."""
    return max(int(round(duration_s / period_s)), 1)


@dataclass(frozen=True)
class PredictionGrid:
    """Where one motion is predicted at one horizon: log indices of times and targets."""

    times: np.ndarray
    """int [N]: indices (into the whole log) of the prediction times t."""
    targets: np.ndarray
    """int [N]: indices of the predicted points t + h."""
    lead: int
    """h in samples."""
    step: int
    """The stride in samples."""


def prediction_grid(motion: EvalMotion, horizon_s: float, stride_s: float) -> PredictionGrid:
    """Prediction times from the onset every stride with t + h at or before the end."""
    period = sample_period_s(motion.stamps_ns)
    lead, step = ticks(horizon_s, period), ticks(stride_s, period)
    times = np.arange(motion.onset, motion.end - lead + 1, step)
    return PredictionGrid(times, times + lead, lead, step)


def history_windows(values: np.ndarray, times: np.ndarray, length: int, step: int) -> np.ndarray:
    """The ``length`` samples every ``step`` ending at each time: [N, length, C] (edge-padded
    before the first sample)."""
    offsets = (np.arange(length) - (length - 1)) * step
    index = np.clip(times[:, None] + offsets[None, :], 0, len(values) - 1)
    return values[index]
