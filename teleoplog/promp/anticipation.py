"""Phases at which the conditioned ProMPs are read (S23-S26).

An observation sent at time s (operator clock) and received at t has tau_f(t) = t - s (S8);
it is conditioned at t* = t - tau_f(t) - t0 = s - t0 (S23), t0 being the motion onset. The
reference for the controller at tick t is the posterior mean at t* + tau_f(t) + tau_b(t),
i.e. at (t - t0) + tau_b (S26): the operator's input tau_b after now. The horizon is the
next H samples, one per tick, for ticks when no new reference can be computed. A time maps
to the phase v = alpha (time) / T_k, clamped to [0, 1]: beyond the learned motion (a delay
longer than what remains, or a slow operator) the ProMP holds its final mean.
"""

from __future__ import annotations

import numpy as np


def phase_of(time_since_onset_ns: int, alpha: float, mean_duration_ns: int) -> float:
    """v = alpha t* / T_k clamped to [0, 1] (S23 with the time modulation of S18)."""
    return min(max(alpha * time_since_onset_ns / mean_duration_ns, 0.0), 1.0)


def phases_at(times: np.ndarray, alpha: float | np.ndarray, mean_duration: float) -> np.ndarray:
    """v = alpha t / T_k clamped to [0, 1] (S23 with S18's time modulation) at times [n]
    since the onset, in the unit of ``mean_duration`` (ns or s): [n]; with alphas [A]:
    [A, n]."""
    return np.clip(np.multiply.outer(alpha, np.asarray(times, dtype=np.float64))
                   / mean_duration, 0.0, 1.0)


def phases_at_rates(rates: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The same phases from precomputed rates alpha / T_k [...]: [..., n]."""
    return np.clip(np.multiply.outer(rates, times), 0.0, 1.0)


def anticipation_time(now_ns: int, onset_ns: int, tau_b_ns: int) -> int:
    """The time since the onset at which tick ``now_ns`` reads its reference, (t - t0) +
    tau_b (S26); the horizon's samples follow one tick apart."""
    return now_ns - onset_ns + tau_b_ns
