import numpy as np
import pytest
from synthetic_promp import SEGMENTATION, TRAINING, synth_motion

from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp import detect_motion, train_model
from teleoplog.promp.time_modulation import (
    continuous_alpha,
    covariance_factors,
    discrete_alpha,
    likelihood_alpha,
)

SPEEDS_TRAIN = (0.85, 0.9, 0.95, 1.0, 1.05, 1.1, 1.15)
SPEEDS_TEST = (0.87, 0.93, 1.02, 1.08, 1.13)


@pytest.fixture(scope="module")
def scaled():
    """Demonstrations that differ only by their speed (and noise)."""
    rng = np.random.default_rng(11)
    train = [synth_motion("reach_high", rng, speed_factor=f, goal_spread=0.0).demo
             for f in SPEEDS_TRAIN]
    test = [synth_motion("reach_high", rng, speed_factor=f, goal_spread=0.0).demo
            for f in SPEEDS_TEST]
    return train_model(train, TRAINING), test


def _first_second(model, demo):
    onset, end = detect_motion(demo.stamps_ns, demo.values, demo.channels, SEGMENTATION)
    t_s = (demo.stamps_ns[onset:end + 1] - demo.stamps_ns[onset]) / 1e9
    duration_ns = demo.stamps_ns[end] - demo.stamps_ns[onset]
    keep = t_s <= 1.0
    task = model.tasks[0]
    true_alpha = task.mean_duration_ns / duration_ns
    return t_s[keep], demo.values[onset:end + 1][keep], true_alpha


def _estimate(estimator, model, t_s, y):
    task = model.tasks[0]
    if estimator is likelihood_alpha:
        noise = np.full(len(model.channels), PredictorConfig().cartesian_noise_std ** 2)
        return likelihood_alpha(task.alphas, t_s, y, task.weight_mean,
                                covariance_factors(task.weight_cov), task.mean_duration_s,
                                model.basis, noise)
    return estimator(task.alphas, t_s, y, task.weight_mean, task.mean_duration_s, model.basis,
                     1.0 / model.channel_scales)


def test_alpha_is_recovered_within_five_percent_from_the_first_second(scaled):
    model, test = scaled
    for demo in test:
        t_s, y, true_alpha = _first_second(model, demo)
        for estimator in (continuous_alpha, discrete_alpha, likelihood_alpha):
            alpha = _estimate(estimator, model, t_s, y)
            assert abs(alpha / true_alpha - 1) < 0.05, (estimator.__name__, alpha, true_alpha)


def test_discrete_alpha_is_one_of_the_demonstrated_factors(scaled):
    model, test = scaled
    t_s, y, _ = _first_second(model, test[0])
    assert _estimate(discrete_alpha, model, t_s, y) in set(model.tasks[0].alphas)


def test_continuous_alpha_is_more_accurate_than_the_discrete_set(scaled):
    """Beyond the paper: a continuous alpha is closer to the truth than S_alpha's best."""
    model, test = scaled
    errors = {continuous_alpha: [], discrete_alpha: [], likelihood_alpha: []}
    for demo in test:
        t_s, y, true_alpha = _first_second(model, demo)
        for estimator, found in errors.items():
            found.append(abs(_estimate(estimator, model, t_s, y) / true_alpha - 1))
    assert np.mean(errors[continuous_alpha]) < np.mean(errors[discrete_alpha])
    assert np.mean(errors[likelihood_alpha]) < np.mean(errors[discrete_alpha])


def test_marginal_likelihood_is_the_dense_gaussian_log_density():
    """The r-dimensional Woodbury/Sylvester evaluation equals log N(y; Phi mu, sigma^2 I +
    Phi L L^T Phi^T), channel by channel, at every alpha of a batch and one by one."""
    from scipy.stats import multivariate_normal

    from teleoplog.promp import RBFBasis
    from teleoplog.promp.time_modulation import MarginalLikelihood

    rng = np.random.default_rng(3)
    basis, n_channels, rank, duration_s = RBFBasis(8), 3, 2, 2.0
    mean = rng.normal(size=(n_channels, basis.n_basis))
    factors = rng.normal(size=(n_channels, basis.n_basis, rank)) * 0.3
    noise = np.array([1e-2, 4e-2, 2e-3])
    t_s = np.sort(rng.uniform(0.0, 2.5, 30))
    y = rng.normal(size=(30, n_channels))
    alphas = np.array([0.7, 1.0, 1.3])
    likelihood = MarginalLikelihood(t_s, y, mean, factors, duration_s, basis, noise)
    batch = likelihood(alphas)
    for i, alpha in enumerate(alphas):
        phi = basis(np.clip(alpha * t_s / duration_s, 0.0, 1.0))
        dense = sum(multivariate_normal(phi @ mean[c], noise[c] * np.eye(30)
                                        + phi @ factors[c] @ factors[c].T @ phi.T).logpdf(y[:, c])
                    for c in range(n_channels))
        assert batch[i] == pytest.approx(dense, rel=1e-10)
        assert likelihood(alphas[i:i + 1])[0] == pytest.approx(batch[i], rel=1e-12)
