"""Summary statistics of per-motion errors and the tests of Fig. S7/S8.

- the Mann-Whitney U test (the paper's): two independent samples;
- the Wilcoxon signed-rank test: two paired samples (the same trajectories predicted by
  two methods), which is what Fig. S7/S8 compare. The Mann-Whitney test, treating them as
  independent (and the LSTM's seeds as more trajectories), overstates the evidence.
"""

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


def wilcoxon_signed_rank(a: Sequence[float], b: Sequence[float]) -> dict[str, Any]:
    """Two-sided Wilcoxon signed-rank test of paired samples (a[i] and b[i] are one item).

    Pairs with a non-finite member are left out (``n`` counts the pairs kept). ``lower``
    names the sample whose paired differences are mostly below the other's ("a" when the
    median of a - b is negative, "b" when positive, "tie" at zero). Without a pair, or
    when every difference is zero (no evidence of any difference), p is None.
    """
    from scipy.stats import wilcoxon

    x = np.asarray(a, dtype=np.float64).ravel()
    y = np.asarray(b, dtype=np.float64).ravel()
    if x.shape != y.shape:
        raise ValueError(f"paired samples differ in length: {x.size} and {y.size}")
    kept = np.isfinite(x) & np.isfinite(y)
    difference = x[kept] - y[kept]
    n = int(difference.size)
    if n == 0 or not np.any(difference != 0):
        return {"w": None, "p_value": None, "lower": None if n == 0 else "tie", "n": n}
    result = wilcoxon(x[kept], y[kept], alternative="two-sided")
    median = float(np.median(difference))
    lower = "a" if median < 0 else "b" if median > 0 else "tie"
    return {"w": float(result.statistic), "p_value": float(result.pvalue), "lower": lower,
            "n": n}


def pairwise_wilcoxon(samples: Mapping[str, Sequence[float]]) -> list[dict[str, Any]]:
    """The Wilcoxon signed-rank test between each pair of named paired samples (element i
    of each is the same item), in the mapping's order.

    Each entry: ``a``, ``b`` (names), ``w``, ``p_value``, ``n`` (pairs) and ``better``
    (the name of the sample with the lower paired errors, or None on a tie).
    """
    tests = []
    for name_a, name_b in combinations(list(samples), 2):
        result = wilcoxon_signed_rank(samples[name_a], samples[name_b])
        lower = result.pop("lower")
        better = {"a": name_a, "b": name_b}.get(lower) if lower else None
        tests.append({"a": name_a, "b": name_b, **result, "better": better})
    return tests
