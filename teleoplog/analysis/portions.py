"""Table S1: the prediction error after observing portions of a motion.

For each test motion, with time zero at its onset and D its duration (onset to end):

- ``no_obs``: the prior mean of the right task (selected by hand, at the mean duration,
  alpha = 1) against the whole motion [0, D];
- ``recognition``: observe [0, W] (W the predictor's recognition window, about 1 s),
  recognise the task (S17), estimate alpha (S18), condition (S19-S22), predict (W, D];
- ``quarter`` and ``half``: the same after observing [0, D/4] and [0, D/2].

The error of a channel is the RMS of the prediction against the actual remaining
trajectory (the operator's commands); the table gives its mean +- std over test motions.
No network delay is involved: this is about how much of the motion has been seen.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.motions import EvalMotion
from teleoplog.analysis.tables import TABLE_S1_PORTIONS
from teleoplog.timebase import NS_PER_S


@dataclass(frozen=True)
class PortionError:
    """The prediction error of one motion after observing one portion of it."""

    portion: str
    observed_s: float
    """How much of the motion was observed (s after the onset)."""
    task: str
    """The task whose ProMP predicted (recognised, or the right one for ``no_obs``)."""
    correct: bool
    alpha: float
    rms: np.ndarray
    """float64 [C]: RMS over the remaining samples, per channel."""


def observed_span_s(portion: str, duration_s: float, recognition_window_s: float) -> float:
    """Seconds after the onset observed before predicting, for a portion."""
    return {"no_obs": 0.0, "recognition": recognition_window_s,
            "quarter": duration_s / 4.0, "half": duration_s / 2.0}[portion]


def portion_errors(motion: EvalMotion, forecaster: ProMPForecaster,
                   portions: Sequence[str] = TABLE_S1_PORTIONS) -> list[PortionError]:
    """The Table S1 errors of one motion, one per portion.

    A motion of a task the model does not know has no ``no_obs`` entry (there is no right
    task to follow) and is never recognised correctly.
    """
    t_s, values = motion.segment()
    window_s = forecaster.config.recognition_window_ns / NS_PER_S
    known = motion.task in forecaster.model.task_names
    errors = []
    for portion in portions:
        span = observed_span_s(portion, motion.duration_s, window_s)
        if portion == "no_obs":
            if not known:
                continue
            true_index = forecaster.task_index(motion.task)
            predicted = forecaster.prior(true_index, t_s)
            errors.append(PortionError(portion, 0.0, motion.task, True, 1.0,
                                       _rms(predicted, values)))
            continue
        seen = t_s <= span + 1e-9
        rest = ~seen
        if not rest.any() or not seen.any():
            continue
        forecast = forecaster.forecast(t_s[seen], values[seen], t_s[rest])
        errors.append(PortionError(portion, span, forecast.task, forecast.task == motion.task,
                                   forecast.alpha, _rms(forecast.values, values[rest])))
    return errors


def _rms(predicted: np.ndarray, actual: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean((predicted - actual) ** 2, axis=0))
