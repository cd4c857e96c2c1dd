"""Delay models: the paper's statistics (S6), the shapes, never negative, determinism."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplog.errors import ConfigError
from teleoplog.net import (
    PAPER_JITTER_RATIO,
    ConstantDelay,
    CorrelatedNormalDelay,
    NormalDelay,
    PaperDelay,
    ParetoDelay,
    ParetoNormalDelay,
    UniformDelay,
    parse_delay_model,
)

N = 100_000
MS = 1_000_000


@pytest.mark.parametrize("tau_fd_ms", [100, 250, 750, 1000])
def test_paper_model_mean_and_std_within_2_percent(tau_fd_ms):
    model = PaperDelay(tau_fd_ms * MS)
    delays = model.sample(N, np.random.default_rng(7)).astype(float)
    assert abs(delays.mean() - tau_fd_ms * MS) < 0.02 * tau_fd_ms * MS
    sigma = 2.0 / 15.0 * tau_fd_ms * MS  # S6
    assert abs(delays.std() - sigma) < 0.02 * sigma
    assert model.std_ns == pytest.approx(PAPER_JITTER_RATIO * tau_fd_ms * MS)


def test_paper_spec_is_the_normal_model_of_s6():
    paper = parse_delay_model("paper:tau_fd=0.75")
    normal = parse_delay_model("normal:mean=0.75,std=0.1")
    a = paper.sample(1000, np.random.default_rng(3))
    b = normal.sample(1000, np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)


def test_normal_is_clipped_at_zero_not_resampled():
    model = NormalDelay(1 * MS, 10 * MS)
    delays = model.sample(N, np.random.default_rng(0))
    assert delays.min() == 0
    fraction_zero = np.mean(delays == 0)
    # P(N(1, 10) < 0) = Phi(-0.1) ~ 0.46: the clipped mass sits at 0
    assert 0.43 < fraction_zero < 0.49
    assert delays.size == N


def test_constant_delay():
    delays = ConstantDelay(42 * MS).sample(100, np.random.default_rng(0))
    assert np.all(delays == 42 * MS)
    assert delays.dtype == np.int64


def test_uniform_bounds_and_moments():
    model = parse_delay_model("uniform:mean=100ms,jitter=20ms")
    assert isinstance(model, UniformDelay)
    delays = model.sample(N, np.random.default_rng(1)).astype(float)
    assert delays.min() >= 80 * MS and delays.max() <= 120 * MS
    assert abs(delays.mean() - 100 * MS) < 0.005 * 100 * MS
    assert abs(delays.std() - 40 * MS / np.sqrt(12)) < 0.02 * 40 * MS / np.sqrt(12)


def test_correlated_jitter_autocorrelation_and_marginal():
    rho = 0.8
    model = CorrelatedNormalDelay(500 * MS, 20 * MS, rho)
    delays = model.sample(N, np.random.default_rng(2)).astype(float)
    x = delays - delays.mean()
    lag1 = np.dot(x[:-1], x[1:]) / np.dot(x, x)
    lag3 = np.dot(x[:-3], x[3:]) / np.dot(x, x)
    assert abs(lag1 - rho) < 0.02
    assert abs(lag3 - rho**3) < 0.03
    assert abs(delays.std() - 20 * MS) < 0.05 * 20 * MS
    assert abs(delays.mean() - 500 * MS) < 0.01 * 500 * MS


def test_uncorrelated_normal_has_no_autocorrelation():
    delays = NormalDelay(500 * MS, 20 * MS).sample(N, np.random.default_rng(2)).astype(float)
    x = delays - delays.mean()
    assert abs(np.dot(x[:-1], x[1:]) / np.dot(x, x)) < 0.02


MODELS = [
    PaperDelay(100 * MS), NormalDelay(50 * MS, 5 * MS), UniformDelay(10 * MS, 30 * MS),
    ParetoDelay(100 * MS, 30 * MS), ParetoNormalDelay(100 * MS, 30 * MS),
    CorrelatedNormalDelay(100 * MS, 10 * MS, 0.9),
]


@pytest.mark.parametrize("model", MODELS, ids=lambda m: m.kind)
def test_same_seed_same_delays_different_seed_differs(model):
    a = model.sample(1000, np.random.default_rng(11))
    b = model.sample(1000, np.random.default_rng(11))
    c = model.sample(1000, np.random.default_rng(12))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


delay_models = st.one_of(
    st.builds(NormalDelay, st.integers(0, 10**10), st.integers(0, 10**10)),
    st.builds(PaperDelay, st.integers(0, 10**10)),
    st.builds(ParetoDelay, st.integers(0, 10**10), st.integers(0, 10**10)),
    st.builds(ParetoNormalDelay, st.integers(0, 10**10), st.integers(0, 10**10)),
    st.builds(CorrelatedNormalDelay, st.integers(0, 10**10), st.integers(0, 10**10),
              st.floats(-0.99, 0.99)),
    st.integers(0, 10**10).flatmap(
        lambda low: st.builds(UniformDelay, st.just(low), st.integers(low, low + 10**10))),
    st.builds(ConstantDelay, st.integers(0, 10**10)),
)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(model=delay_models, seed=st.integers(0, 2**32 - 1), n=st.integers(0, 500))
def test_delays_are_never_negative(model, seed, n):
    delays = model.sample(n, np.random.default_rng(seed))
    assert delays.shape == (n,)
    assert delays.dtype == np.int64
    assert np.all(delays >= 0)


@pytest.mark.parametrize("build", [
    lambda: NormalDelay(-1, 0), lambda: NormalDelay(0, -1), lambda: ConstantDelay(-5),
    lambda: UniformDelay(10, 5), lambda: CorrelatedNormalDelay(0, 0, 1.0),
    lambda: ParetoDelay(0, -1),
])
def test_impossible_parameters_raise_config_error(build):
    with pytest.raises(ConfigError):
        build()
