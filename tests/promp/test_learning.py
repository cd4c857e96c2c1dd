import numpy as np
import pytest
from synthetic_promp import CHANNELS, SEGMENTATION, TRAINING, synth_motion

from teleoplog.errors import ConfigError
from teleoplog.promp import RBFBasis, TrainConfig, train_model
from teleoplog.promp.learning import per_channel_statistics, ridge_weights


def test_ridge_regression_recovers_weights_of_a_basis_trajectory():
    basis = RBFBasis(20)
    rng = np.random.default_rng(0)
    weights = rng.standard_normal((2, 20))
    phases = np.linspace(0, 1, 300)
    values = basis(phases) @ weights.T
    np.testing.assert_allclose(ridge_weights(phases, values, basis), weights, atol=1e-6)


def test_weight_statistics_are_the_maximum_likelihood_ones():
    rng = np.random.default_rng(1)
    samples = rng.standard_normal((7, 3, 5))
    mean, cov = per_channel_statistics(samples)
    np.testing.assert_allclose(mean, samples.mean(axis=0))
    for c in range(3):
        np.testing.assert_allclose(cov[c], np.cov(samples[:, c].T, bias=True))


def test_training_keeps_durations_and_time_modulation_factors(training_motions, trained_model):
    model = trained_model
    assert model.task_names == ("pick_box", "reach_high", "reach_low")
    assert model.channels == CHANNELS
    for task in model.tasks:
        assert task.weight_mean.shape == (len(CHANNELS), 25)
        assert task.weight_cov.shape == (len(CHANNELS), 25, 25)
        np.testing.assert_allclose(task.alphas, task.mean_duration_ns / task.durations_ns)
        truths = [m.duration_ns for m in training_motions if m.demo.task == task.name]
        # The detected motion (above the speed threshold) is most of the true motion.
        ratio = np.array(task.durations_ns) / np.array(truths)
        assert np.all((ratio > 0.7) & (ratio <= 1.05))
        # The ProMP mean reproduces the demonstrations' final posture.
        finals = np.array([m.truth[-1] for m in training_motions if m.demo.task == task.name])
        end = task.mean_trajectory(model.basis(1.0))
        hand = [CHANNELS.index(c) for c in ("r_hand_x", "r_hand_y", "r_hand_z")]
        np.testing.assert_allclose(end[hand], finals.mean(axis=0)[hand], atol=0.01)


def test_joint_covariance_has_the_per_channel_covariances_on_its_diagonal(training_motions):
    model = train_model([m.demo for m in training_motions],
                        TrainConfig(n_basis=12, joint_covariance=True,
                                    segmentation=SEGMENTATION))
    task = model.tasks[0]
    joint = task.joint_weight_cov.reshape(len(CHANNELS), 12, len(CHANNELS), 12)
    for c in range(len(CHANNELS)):
        np.testing.assert_allclose(joint[c, :, c, :], task.weight_cov[c], atol=1e-15)
    # Channels moved by the same motion are correlated across demonstrations.
    a, b = CHANNELS.index("r_hand_z"), CHANNELS.index("r_elbow")
    assert np.abs(joint[a, :, b, :]).max() > 0


def test_training_errors_are_one_line_config_errors():
    rng = np.random.default_rng(2)
    lonely = synth_motion("reach_high", rng).demo
    with pytest.raises(ConfigError, match="at least 2"):
        train_model([lonely], TRAINING)
    still = synth_motion("reach_high", rng, shape={}).demo
    with pytest.raises(ConfigError, match="no motion detected"):
        train_model([lonely, still], TRAINING)
    with pytest.raises(ConfigError, match="no demonstrations"):
        train_model([])


def test_training_accepts_any_object_with_the_demonstration_fields(training_motions):
    class LogDemonstration:  # the shape of the log layer's demonstrations
        def __init__(self, demo):
            self.stamps_ns, self.values = demo.stamps_ns, demo.values
            self.channels, self.task, self.source = demo.channels, demo.task, demo.source
            self.metadata = {"task": demo.task}

    demos = [m.demo for m in training_motions]
    direct = train_model(demos, TRAINING)
    wrapped = train_model([LogDemonstration(d) for d in demos], TRAINING)
    np.testing.assert_array_equal(direct.tasks[0].weight_mean, wrapped.tasks[0].weight_mean)
    with pytest.raises(ConfigError, match="not a demonstration"):
        train_model([object()])
