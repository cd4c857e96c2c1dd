import numpy as np
import pytest

from teleoplog.promp import ChannelwisePosterior, JointPosterior, RBFBasis


def _prior(rng, c, m, demos=8):
    weights = rng.standard_normal((demos, c * m)) * 0.1
    mean = weights.mean(axis=0)
    joint = np.cov(weights.T, bias=True)
    blocks = joint.reshape(c, m, c, m)[np.arange(c), :, np.arange(c), :]
    return mean.reshape(c, m), blocks, joint


def _textbook_posterior(mean, cov, phi, y, noise_var):
    """S20-S22 with all n observations stacked: the n x n closed form."""
    gram = phi @ cov @ phi.T + noise_var * np.eye(len(phi))
    gain = cov @ phi.T @ np.linalg.inv(gram)
    return mean + gain @ (y - phi @ mean), cov - gain @ phi @ cov


@pytest.mark.parametrize("m", [20, 35])
def test_incremental_rank1_updates_equal_the_batch_posterior(m):
    rng = np.random.default_rng(m)
    c, n = 5, 120
    basis = RBFBasis(m)
    mean, cov, _ = _prior(rng, c, m)
    noise = np.linspace(1e-4, 5e-4, c)
    phases = np.sort(rng.uniform(0, 0.8, n))
    phi = basis(phases)
    y = rng.standard_normal((n, c)) * 0.05
    posterior = ChannelwisePosterior(mean, cov, noise, pending_capacity=7)
    for k in range(n):
        posterior.condition(phi[k], y[k])
    batch = ChannelwisePosterior(mean, cov, noise)
    batch.condition_batch(phi, y)
    for ch in range(c):
        expected_mean, expected_cov = _textbook_posterior(mean[ch], cov[ch], phi, y[:, ch],
                                                          noise[ch])
        np.testing.assert_allclose(posterior.mean[ch], expected_mean, rtol=0, atol=1e-9)
        np.testing.assert_allclose(posterior.cov[ch], expected_cov, rtol=0, atol=1e-9)
        np.testing.assert_allclose(batch.mean[ch], expected_mean, rtol=0, atol=1e-9)
        np.testing.assert_allclose(batch.cov[ch], expected_cov, rtol=0, atol=1e-9)
    assert np.array_equal(posterior.cov, np.swapaxes(posterior.cov, 1, 2))
    assert np.linalg.eigvalsh(posterior.cov).min() > -1e-12


def test_observation_order_does_not_matter():
    rng = np.random.default_rng(5)
    basis = RBFBasis(25)
    mean, cov, _ = _prior(rng, 3, 25)
    phi = basis(rng.uniform(0, 1, 40))
    y = rng.standard_normal((40, 3))
    forward = ChannelwisePosterior(mean, cov, np.full(3, 1e-3))
    backward = ChannelwisePosterior(mean, cov, np.full(3, 1e-3))
    for k in range(40):
        forward.condition(phi[k], y[k])
        backward.condition(phi[39 - k], y[39 - k])
    np.testing.assert_allclose(forward.mean, backward.mean, atol=1e-9)


def test_joint_posterior_matches_the_stacked_closed_form_and_channelwise_on_blocks():
    rng = np.random.default_rng(7)
    c, m, n = 3, 10, 30
    basis = RBFBasis(m)
    mean, blocks, joint = _prior(rng, c, m)
    noise = np.array([1e-4, 2e-4, 3e-4])
    phi = basis(np.sort(rng.uniform(0, 1, n)))
    y = rng.standard_normal((n, c)) * 0.05
    incremental = JointPosterior(mean, joint, noise)
    for k in range(n):
        incremental.condition(phi[k], y[k])
    batch = JointPosterior(mean, joint, noise)
    batch.condition_batch(phi, y)
    big_h = np.concatenate([np.kron(np.eye(c), phi[k][None, :]) for k in range(n)])
    gram = big_h @ joint @ big_h.T + np.diag(np.tile(noise, n))
    gain = joint @ big_h.T @ np.linalg.inv(gram)
    expected_mean = mean.reshape(-1) + gain @ (y.reshape(-1) - big_h @ mean.reshape(-1))
    expected_cov = joint - gain @ big_h @ joint
    for posterior in (incremental, batch):
        np.testing.assert_allclose(posterior.mean.reshape(-1), expected_mean, atol=1e-9)
        np.testing.assert_allclose(posterior.cov, expected_cov, atol=1e-9)
    # With a block-diagonal prior, the joint posterior is the channelwise one.
    block_diagonal = np.zeros_like(joint)
    for ch in range(c):
        block_diagonal[ch * m:(ch + 1) * m, ch * m:(ch + 1) * m] = blocks[ch]
    as_joint = JointPosterior(mean, block_diagonal, noise)
    as_channels = ChannelwisePosterior(mean, blocks, noise)
    for k in range(n):
        as_joint.condition(phi[k], y[k])
        as_channels.condition(phi[k], y[k])
    np.testing.assert_allclose(as_joint.mean, as_channels.mean, atol=1e-9)
    np.testing.assert_allclose(as_joint.std_at(phi[-1]), as_channels.std_at(phi[-1]),
                               atol=1e-9)


def test_conditioning_pulls_the_mean_through_the_observation_and_shrinks_the_variance():
    rng = np.random.default_rng(8)
    basis = RBFBasis(25)
    mean, cov, _ = _prior(rng, 2, 25)
    posterior = ChannelwisePosterior(mean, cov, np.full(2, 1e-8))
    phi = basis(0.4)
    before = posterior.std_at(phi)
    target = posterior.mean_at(phi) + before
    posterior.condition(phi, target)
    np.testing.assert_allclose(posterior.mean_at(phi), target, atol=1e-4)
    assert np.all(posterior.std_at(phi) < 0.01 * before)
    posterior.reset()
    np.testing.assert_array_equal(posterior.mean, mean)
