"""Summary statistics of per-motion errors and the Mann-Whitney U tests of Fig. S7/S8."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations
from typing import Any

import numpy as np


def summary(values: Sequence[float] | np.ndarray) -> dict[str, float | int]:
    """Mean, standard deviation, median, quartiles and count of the finite ``values``.

    The standard deviation is the population one (ddof = 0), as in ``table_s2``. With no
    finite value every statistic is None (JSON null, never NaN).
    """
    array = np.asarray(values, dtype=np.float64).ravel()
    array = array[np.isfinite(array)]
    if array.size == 0:
        return {"mean": None, "std": None, "median": None, "q1": None, "q3": None, "n": 0}
    q1, median, q3 = np.percentile(array, [25.0, 50.0, 75.0])
    return {"mean": float(array.mean()), "std": float(array.std()), "median": float(median),
            "q1": float(q1), "q3": float(q3), "n": int(array.size)}


def mean_std(values: Sequence[float] | np.ndarray) -> dict[str, float | int]:
    """Mean, standard deviation and count (the cells of Tables S1 and S2)."""
    full = summary(values)
    return {"mean": full["mean"], "std": full["std"], "n": full["n"]}


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> dict[str, Any]:
    """Two-sided Mann-Whitney U test of two samples (Fig. S7/S8): U, p and the lower one.

    ``lower`` names the sample with the lower median ("a", "b" or "tie"); the test is
    skipped (p None) when a sample has no finite value.
    """
    from scipy.stats import mannwhitneyu

    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if x.size == 0 or y.size == 0:
        return {"u": None, "p_value": None, "lower": None, "n_a": int(x.size),
                "n_b": int(y.size)}
    result = mannwhitneyu(x, y, alternative="two-sided")
    mx, my = float(np.median(x)), float(np.median(y))
    lower = "a" if mx < my else "b" if my < mx else "tie"
    return {"u": float(result.statistic), "p_value": float(result.pvalue), "lower": lower,
            "n_a": int(x.size), "n_b": int(y.size)}


def pairwise_mann_whitney(samples: Mapping[str, Sequence[float]]) -> list[dict[str, Any]]:
    """The Mann-Whitney test between each pair of named samples, in the mapping's order.

    Each entry: ``a``, ``b`` (names), ``u``, ``p_value`` and ``better`` (the name of the
    sample with the lower median error, or None on a tie).
    """
    tests = []
    for name_a, name_b in combinations(list(samples), 2):
        result = mann_whitney(samples[name_a], samples[name_b])
        lower = result.pop("lower")
        better = {"a": name_a, "b": name_b}.get(lower) if lower else None
        tests.append({"a": name_a, "b": name_b, **result, "better": better})
    return tests
