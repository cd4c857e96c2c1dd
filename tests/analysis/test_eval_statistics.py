"""Summary statistics and the Mann-Whitney U tests of the evaluation."""

from __future__ import annotations

import json

import numpy as np

from teleoplog.analysis.statistics import mann_whitney, mean_std, pairwise_mann_whitney, summary


def test_summary_quartiles_by_hand_and_nan_left_out():
    stats = summary([1.0, 2.0, np.nan, 3.0, 4.0])
    assert stats["n"] == 4
    assert stats["mean"] == 2.5 and stats["median"] == 2.5
    assert stats["q1"] == 1.75 and stats["q3"] == 3.25
    assert np.isclose(stats["std"], np.sqrt(1.25))


def test_no_finite_value_gives_nulls_not_nan():
    stats = summary([np.nan, np.inf])
    assert stats["n"] == 0 and stats["mean"] is None
    assert json.loads(json.dumps(mean_std([]))) == {"mean": None, "std": None, "n": 0}


def test_mann_whitney_separates_shifted_samples_and_not_equal_ones():
    rng = np.random.default_rng(3)
    low, high = rng.normal(0.0, 1.0, 40), rng.normal(3.0, 1.0, 40)
    shifted = mann_whitney(low, high)
    assert shifted["p_value"] < 1e-6 and shifted["lower"] == "a"
    assert mann_whitney(high, low)["lower"] == "b"
    same = mann_whitney(low, low)
    assert same["p_value"] > 0.99


def test_pairwise_tests_cover_every_pair_and_name_the_better():
    rng = np.random.default_rng(4)
    samples = {name: rng.normal(shift, 0.1, 30)
               for name, shift in (("a", 0.0), ("b", 1.0), ("c", 2.0), ("d", 3.0))}
    tests = pairwise_mann_whitney(samples)
    assert len(tests) == 6
    assert {(t["a"], t["b"]) for t in tests} == {("a", "b"), ("a", "c"), ("a", "d"),
                                                 ("b", "c"), ("b", "d"), ("c", "d")}
    assert all(t["better"] == t["a"] for t in tests)
    assert all(t["p_value"] < 1e-6 for t in tests)


def test_a_sample_without_values_is_not_tested():
    result = mann_whitney([np.nan], [1.0, 2.0])
    assert result["p_value"] is None and result["n_a"] == 0
