"""Recognition (S17), conditioning (S19-S23) and anticipation (S26) on held-out motions."""

import numpy as np
from synthetic_promp import CHANNELS

from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp import ChannelwisePosterior, detect_motion
from teleoplog.promp.recognition import TaskBank, recognise
from teleoplog.promp.time_modulation import covariance_factors, likelihood_alpha
from teleoplog.promp.units import cartesian_mask

HANDS = [CHANNELS.index(c) for c in ("r_hand_x", "r_hand_y", "r_hand_z",
                                     "l_hand_x", "l_hand_y", "l_hand_z")]


def _motion_samples(model, motion):
    demo = motion.demo
    onset, _ = detect_motion(demo.stamps_ns, demo.values, demo.channels, model.segmentation)
    t_s = (demo.stamps_ns[onset:] - demo.stamps_ns[onset]) / 1e9
    truth_t = (demo.stamps_ns - demo.stamps_ns[onset]) / 1e9
    return t_s, demo.values[onset:], truth_t, motion.truth


def test_tasks_are_recognised_from_the_first_second(long_model, long_test_motions):
    bank = TaskBank(long_model)
    for motion in long_test_motions:
        t_s, y, _, _ = _motion_samples(long_model, motion)
        first = t_s <= 1.0
        distances = bank.distances(t_s[first], y[first])
        k = recognise(distances)
        assert long_model.task_names[k] == motion.demo.task
        assert distances[k] < 0.8 * np.delete(distances, k).min()


def test_prediction_error_shrinks_as_more_of_the_motion_is_observed(long_model,
                                                                    long_test_motions):
    """Error on the second half of the motion after conditioning on: nothing, the first
    second (recognition), the first quarter, the first half."""
    config = PredictorConfig()
    noise = np.where(cartesian_mask(long_model.channels), config.cartesian_noise_std,
                     config.posture_noise_std) ** 2
    bank = TaskBank(long_model)
    errors = {"none": [], "recognition": [], "quarter": [], "half": []}
    for motion in long_test_motions:
        t_s, y, truth_t, truth = _motion_samples(long_model, motion)
        first = t_s <= 1.0
        k = recognise(bank.distances(t_s[first], y[first]))
        task = long_model.tasks[k]
        duration = motion.duration_ns / 1e9
        future = (truth_t >= duration / 2) & (truth_t <= duration * 0.95)
        for case, horizon in (("none", 0.0), ("recognition", 1.0),
                              ("quarter", duration / 4), ("half", duration / 2)):
            seen = t_s <= horizon
            alpha = 1.0 if case == "none" else likelihood_alpha(
                task.alphas, t_s[seen], y[seen], task.weight_mean,
                covariance_factors(task.weight_cov), task.mean_duration_s, long_model.basis,
                noise)
            posterior = ChannelwisePosterior(task.weight_mean, task.weight_cov, noise)
            if seen.any() and case != "none":
                phases = np.clip(alpha * t_s[seen] / task.mean_duration_s, 0, 1)
                posterior.condition_batch(long_model.basis(phases), y[seen])
            phases = np.clip(alpha * truth_t[future] / task.mean_duration_s, 0, 1)
            predicted = posterior.mean_at(long_model.basis(phases))
            errors[case].append(np.abs(predicted - truth[future])[:, HANDS].mean())
    means = {case: float(np.mean(found)) for case, found in errors.items()}
    assert means["none"] > means["recognition"] > means["quarter"] > means["half"], means
