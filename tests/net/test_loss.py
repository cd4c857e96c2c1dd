"""Loss models: Bernoulli rate, Gilbert-Elliott stationary rate and burst lengths."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import BernoulliLoss, GilbertElliottLoss, NoLoss, parse_loss_model


def run_lengths(mask: np.ndarray, value: bool) -> np.ndarray:
    """Lengths of the maximal runs of ``value`` in ``mask``."""
    padded = np.concatenate([[not value], mask, [not value]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    starts, stops = edges[0::2], edges[1::2]
    return stops - starts


def test_run_lengths_helper():
    mask = np.array([1, 1, 0, 1, 0, 0, 1, 1, 1], dtype=bool)
    np.testing.assert_array_equal(run_lengths(mask, True), [2, 1, 3])
    np.testing.assert_array_equal(run_lengths(mask, False), [1, 2])


def test_no_loss():
    assert not NoLoss().lost(1000, np.random.default_rng(0)).any()


@pytest.mark.parametrize("p", [0.001, 0.05, 0.3])
def test_bernoulli_rate(p):
    lost = BernoulliLoss(p).lost(200_000, np.random.default_rng(1))
    sd = np.sqrt(p * (1 - p) / lost.size)
    assert abs(lost.mean() - p) < 5 * sd


def test_bernoulli_losses_are_independent():
    lost = BernoulliLoss(0.2).lost(200_000, np.random.default_rng(1))
    # mean burst of independent losses: 1 / (1 - p)
    assert abs(run_lengths(lost, True).mean() - 1 / 0.8) < 0.02


@pytest.mark.parametrize(("p", "r"), [(0.02, 0.25), (0.005, 0.5), (0.1, 0.1)])
def test_gilbert_rate_and_mean_bursts_match_theory(p, r):
    model = GilbertElliottLoss(p, r)
    lost = model.lost(400_000, np.random.default_rng(2))
    assert abs(lost.mean() - p / (p + r)) < 0.05 * p / (p + r)
    assert model.loss_rate == pytest.approx(p / (p + r))
    assert abs(run_lengths(lost, True).mean() - 1 / r) < 0.05 / r       # bursts: 1/r
    assert abs(run_lengths(lost, False).mean() - 1 / p) < 0.05 / p      # gaps: 1/p
    assert model.mean_burst_length == pytest.approx(1 / r)


def test_gilbert_burst_lengths_are_geometric():
    r = 0.3
    bursts = run_lengths(GilbertElliottLoss(0.03, r).lost(400_000, np.random.default_rng(3)), True)
    for k in (1, 2, 3):
        assert abs(np.mean(bursts == k) - r * (1 - r) ** (k - 1)) < 0.02


def test_gilbert_elliott_with_partial_losses_in_each_state():
    model = GilbertElliottLoss(0.05, 0.2, bad_loss=0.6, good_loss=0.01)
    lost = model.lost(400_000, np.random.default_rng(4))
    pi_bad = 0.05 / 0.25
    expected = pi_bad * 0.6 + (1 - pi_bad) * 0.01
    assert model.loss_rate == pytest.approx(expected)
    assert abs(lost.mean() - expected) < 0.03 * expected


def test_gilbert_states_spend_the_stationary_fraction_in_bad():
    model = GilbertElliottLoss(0.01, 0.04)
    states = model.states(400_000, np.random.default_rng(5))
    assert abs(states.mean() - 0.2) < 0.02


def test_gilbert_loss_burst_parameterisation():
    model = parse_loss_model("gilbert-elliott:loss=5%,burst=4")
    assert isinstance(model, GilbertElliottLoss)
    assert model.loss_rate == pytest.approx(0.05)
    assert model.mean_burst_length == pytest.approx(4)


def test_gilbert_absorbing_states():
    never_bad = GilbertElliottLoss(0.0, 0.5)
    assert not never_bad.lost(1000, np.random.default_rng(0)).any()
    always_bad = GilbertElliottLoss(0.5, 0.0)
    assert always_bad.lost(1000, np.random.default_rng(0)).all()


def test_loss_determinism():
    model = GilbertElliottLoss(0.02, 0.25)
    a = model.lost(10_000, np.random.default_rng(9))
    np.testing.assert_array_equal(a, model.lost(10_000, np.random.default_rng(9)))
    assert not np.array_equal(a, model.lost(10_000, np.random.default_rng(10)))


@pytest.mark.parametrize("spec", [
    "bernoulli:p=1.5", "bernoulli", "gilbert-elliott:p=0.1", "ge:p=0.1,r=-0.2",
    "ge:loss=0.9,burst=1", "ge:loss=0.1,burst=0.5", "ge:p=0.1,r=0.2,loss=0.1,burst=3",
    "carrier-pigeon:p=0.1", "bernoulli:q=0.1",
])
def test_bad_loss_specs(spec):
    with pytest.raises(ConfigError):
        parse_loss_model(spec)


def test_loss_spec_forms():
    assert parse_loss_model(None) == NoLoss()
    assert parse_loss_model("none") == NoLoss()
    assert parse_loss_model("0.01") == BernoulliLoss(0.01)
    assert parse_loss_model("2%") == BernoulliLoss(0.02)
    assert parse_loss_model({"kind": "random", "p": 0.1}) == BernoulliLoss(0.1)
    model = GilbertElliottLoss(0.01, 0.3, 0.9, 0.001)
    assert parse_loss_model(model.to_spec()) == model
    assert parse_loss_model(model.to_dict()) == model
