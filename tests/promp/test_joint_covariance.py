"""Beyond the paper: the full cross-channel weight covariance, against one ProMP per channel.

(docs/predictor.md reports the comparison: with a handful of demonstrations the joint
posterior is confined to a very low-dimensional subspace and the per-channel default is
usually as good or better.)
"""

import numpy as np
import pytest
from synthetic_promp import CHANNELS, SEGMENTATION, replay, synth_dataset

from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp import (
    ChannelwisePosterior,
    JointPosterior,
    TrainConfig,
    detect_motion,
    train_model,
)

HANDS = [CHANNELS.index(c) for c in ("r_hand_x", "r_hand_y", "r_hand_z",
                                     "l_hand_x", "l_hand_y", "l_hand_z")]


@pytest.fixture(scope="module")
def shared():
    train = synth_dataset(np.random.default_rng(31), per_task=6, shared_variation=True)
    test = synth_dataset(np.random.default_rng(32), per_task=2, shared_variation=True)
    return train_model([m.demo for m in train], TrainConfig(n_basis=12,
                                                             joint_covariance=True,
                                                             segmentation=SEGMENTATION)), test


def test_both_posteriors_learn_from_the_first_half_of_the_motion(shared):
    model, test = shared
    noise = np.where(np.arange(len(CHANNELS)) < 9, 0.002, 0.005) ** 2
    errors = {"prior": [], "channel": [], "joint": []}
    for motion in test:
        task = model.task(motion.demo.task)
        demo = motion.demo
        onset, _ = detect_motion(demo.stamps_ns, demo.values, demo.channels, model.segmentation)
        t_s = (demo.stamps_ns - demo.stamps_ns[onset]) / 1e9
        seen = (t_s >= 0) & (t_s <= motion.duration_ns / 2e9)
        future = (t_s > motion.duration_ns / 2e9) & (t_s <= motion.duration_ns / 1e9)
        alpha = task.mean_duration_ns / motion.duration_ns
        phases = np.clip(alpha * t_s / task.mean_duration_s, 0, 1)
        for kind in errors:
            if kind == "joint":
                posterior = JointPosterior(task.weight_mean, task.joint_weight_cov, noise)
            else:
                posterior = ChannelwisePosterior(task.weight_mean, task.weight_cov, noise)
            if kind != "prior":
                posterior.condition_batch(model.basis(phases[seen]), demo.values[seen])
            predicted = posterior.mean_at(model.basis(phases[future]))
            errors[kind].append(np.abs(predicted - motion.truth[future])[:, HANDS].mean())
    prior = np.mean(errors["prior"])
    assert np.mean(errors["channel"]) < 0.5 * prior
    assert np.mean(errors["joint"]) < 0.5 * prior


def test_the_predictor_runs_with_the_joint_covariance(shared):
    model, test = shared
    predictor = make_predictor("promp", model, PredictorConfig(joint_covariance=True))
    motion = test[0]
    outputs = replay(predictor, motion.demo, 300_000_000, 300_000_000).started().outputs
    modes = [o.mode for o in outputs]
    assert "prescient" in modes and "fallback" not in modes
    assert {o.task for o in outputs if o.task} == {motion.demo.task}
    assert all(np.all(np.isfinite(o.reference)) for o in outputs)
