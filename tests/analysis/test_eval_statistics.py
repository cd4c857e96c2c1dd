"""Summary statistics, the Mann-Whitney U and the Wilcoxon signed-rank tests of the evaluation."""

from __future__ import annotations

import json

import numpy as np

from teleoplog.analysis.ahead import AheadErrors, ahead_table
from teleoplog.analysis.statistics import (
    mann_whitney,
    mean_std,
    pairwise_mann_whitney,
    pairwise_wilcoxon,
    summary,
    wilcoxon_signed_rank,
)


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


def test_wilcoxon_sees_a_paired_improvement_the_unpaired_test_misses():
    """Trajectories differ far more among themselves than the two methods do on each: the
    paired test finds the consistent 1 mm gain, Mann-Whitney (samples as independent)
    does not."""
    rng = np.random.default_rng(5)
    per_trajectory = rng.uniform(0.01, 0.10, 30)
    better = per_trajectory - 0.001 + rng.normal(0.0, 0.0002, 30)
    paired = wilcoxon_signed_rank(better, per_trajectory)
    assert paired["p_value"] < 1e-5 and paired["lower"] == "a" and paired["n"] == 30
    assert mann_whitney(better, per_trajectory)["p_value"] > 0.5


def test_wilcoxon_drops_incomplete_pairs_and_finds_no_difference_in_equal_samples():
    result = wilcoxon_signed_rank([1.0, np.nan, 3.0, 4.0], [1.5, 2.0, np.inf, 4.5])
    assert result["n"] == 2
    same = wilcoxon_signed_rank([1.0, 2.0], [1.0, 2.0])
    assert same["p_value"] is None and same["lower"] == "tie" and same["n"] == 2
    assert wilcoxon_signed_rank([np.nan], [1.0])["n"] == 0
    tests = pairwise_wilcoxon({"x": [1.0, 2.0, 3.0], "y": [2.0, 3.0, 4.5], "z": [0.0, 1.0, 1.0]})
    assert [(t["a"], t["b"], t["better"]) for t in tests] == [
        ("x", "y", "x"), ("x", "z", "z"), ("y", "z", "z")]


def test_the_lstm_seeds_count_once_per_trajectory_in_the_paired_test():
    """Ten near-identical LSTM seeds make the unpaired test see 10x the trajectories (its p
    shrinks ~25x for the same evidence); the paired test averages them: one value per
    trajectory and coordinate."""
    rng = np.random.default_rng(6)
    n_motions, channels = 8, ("r_hand_x", "r_hand_y")
    promp = rng.uniform(0.01, 0.05, (n_motions, 2))
    lstm = promp[None] + 0.015 + rng.normal(0.0, 0.003, (10, n_motions, 2))
    lstm[3, 0, 1] = np.nan  # a seed without a prediction is left out of the average
    result = AheadErrors(1.0, channels, ["s"] * n_motions, {"promp": promp, "lstm": lstm})
    averaged = result.paired_samples("lstm", None)
    assert averaged.shape == (n_motions * 2,)
    expected = lstm.copy()
    assert np.isclose(averaged[1], np.nanmean(expected[:, 0, 1]))
    cell = ahead_table([result])["s"]["hands"]["1s"]
    unpaired, = cell["mann_whitney"]
    paired, = cell["wilcoxon"]
    assert unpaired["n_b"] == 10 * n_motions * 2 - 1 and paired["n"] == n_motions * 2
    assert paired["better"] == unpaired["better"] == "promp"
    seeds_once = mann_whitney(promp.ravel(), averaged)
    assert seeds_once["n_b"] == n_motions * 2
    assert seeds_once["p_value"] > 10 * unpaired["p_value"]
    assert paired["p_value"] < seeds_once["p_value"]  # pairing: each trajectory vs itself
