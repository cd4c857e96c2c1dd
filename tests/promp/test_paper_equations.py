"""The paper's S17, S18, S24-S26 and S29, term by term, against hand-computed values.

Each test fails if a constant or a term of its equation changes (tools/mutations.py applies
such changes and names the test that catches each).
"""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_promp import CHANNELS, replay

from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp.conditioning import ChannelwisePosterior
from teleoplog.promp.recognition import RunningDistances, TaskBank, recognise
from teleoplog.promp.time_modulation import discrete_alpha
from teleoplog.promp.units import cartesian_mask
from teleoplog.timebase import NS_PER_S, TICK_NS

R_HAND_X = CHANNELS.index("r_hand_x")


def _prior_mean(model, task_index: int, t_s: np.ndarray, alpha: float = 1.0) -> np.ndarray:
    """Phi_{alpha t} mu_k [n, C], the phase written out: clip(alpha t / T_k, 0, 1)."""
    task = model.tasks[task_index]
    phases = np.clip(alpha * t_s / (task.mean_duration_ns / NS_PER_S), 0.0, 1.0)
    return model.basis(phases) @ task.weight_mean.T


def _observations(model, task_index: int, n: int = 60, alpha: float = 1.0):
    """n tick-grid observations of task k's prior mean (alpha-modulated), plus a fixed
    offset pattern so that no distance is zero."""
    t_ns = np.arange(n, dtype=np.int64) * TICK_NS
    y = _prior_mean(model, task_index, t_ns / NS_PER_S, alpha)
    y += 0.003 * np.sin(np.arange(len(model.channels)))[None, :]
    return t_ns, y


@pytest.mark.parametrize("scaled", [True, False])
def test_s17_distance_is_the_absolute_difference_to_each_task_mean_at_its_mean_duration(
        trained_model, scaled):
    bank = TaskBank(trained_model, scaled=scaled)
    running = RunningDistances(bank)
    t_ns, y = _observations(trained_model, 1)
    for t, values in zip(t_ns.tolist(), y, strict=True):
        running.add(t, values)
    scales = trained_model.channel_scales if scaled else np.ones(len(CHANNELS))
    expected = [np.mean(np.abs(y - _prior_mean(trained_model, k, t_ns / NS_PER_S)) / scales)
                for k in range(len(trained_model.tasks))]
    np.testing.assert_allclose(running.distances, expected, rtol=1e-9)
    np.testing.assert_allclose(bank.distances(t_ns / NS_PER_S, y), expected, rtol=1e-9)
    # S17: k_hat = argmin_k, the task whose mean the observations follow.
    assert recognise(running.distances) == 1 == int(np.argmin(expected))


def test_s17_distance_scale_is_the_default_and_the_paper_preset_drops_it():
    assert PredictorConfig().distance_scale == "channel-std"
    assert PredictorConfig.paper().distance_scale == "none"


@pytest.mark.parametrize("scaled", [True, False])
def test_s18_alpha_is_the_demonstrated_modulation_that_fits_the_first_observations_best(
        trained_model, scaled):
    bank = TaskBank(trained_model, scaled=scaled)
    for k, task in enumerate(trained_model.tasks):
        for alpha in (task.alphas.min(), task.alphas.max()):
            t_ns, y = _observations(trained_model, k, n=250, alpha=alpha)
            t_s = t_ns[::5] / NS_PER_S                 # at most MAX_FIT_POINTS: no subsample
            y = y[::5]
            found = discrete_alpha(task.alphas, t_s, y, task.weight_mean,
                                   task.mean_duration_s, trained_model.basis, bank.inv_scales)
            objective = [np.mean(np.abs(y - _prior_mean(trained_model, k, t_s, a))
                                 * bank.inv_scales) for a in task.alphas]
            assert found == task.alphas[int(np.argmin(objective))]
            assert found == alpha


def test_s17_s18_recognition_window_and_alpha_set_of_the_paper_preset():
    paper = PredictorConfig.paper()
    assert paper.recognition_window_ns == NS_PER_S          # "takes about 1 s"
    assert paper.alpha_mode == "discrete"                    # alpha in S_alpha,k
    assert PredictorConfig().recognition_window_ns == NS_PER_S // 2
    assert PredictorConfig().alpha_mode == "likelihood"


def _single_reading_config(**options) -> PredictorConfig:
    """One recognition, no later re-conditioning: the posterior is S19-S22 on every
    observation received since the onset, read with one alpha."""
    return PredictorConfig(re_recognition=False, rescue_search=False, **options)


@pytest.mark.parametrize(("tau_f_ns", "tau_b_ns"), [(300_000_000, 600_000_000),
                                                    (600_000_000, 200_000_000)])
def test_s24_s26_reference_is_the_posterior_mean_tau_f_plus_tau_b_after_the_last_observation(
        trained_model, test_motions, tau_f_ns, tau_b_ns):
    """S23: observation s conditions at t* = s - t0; S26: the reference at tick t is the
    posterior mean at t* + tau_f(t) + tau_b = (t - t0) + tau_b, the horizon one tick apart."""
    config = _single_reading_config()
    predictor = make_predictor("promp", trained_model, config)
    motion = test_motions[0]
    demo = motion.demo
    seen = []
    replay(predictor, demo, tau_f_ns, tau_b_ns,
           on_tick=lambda now, out: seen.append((now, predictor.onset_ns, out)))
    noise = np.where(cartesian_mask(trained_model.channels), config.cartesian_noise_std,
                     config.posture_noise_std) ** 2
    checked = 0
    for now, onset, out in seen:
        if out.mode != "prescient" or not np.all(out.beta == 1) or checked >= 5 \
                or (now // TICK_NS) % 11:
            continue
        task = trained_model.tasks[trained_model.task_names.index(out.task)]
        received = (demo.stamps_ns + tau_f_ns <= now) & (demo.stamps_ns >= onset)
        t_star = demo.stamps_ns[received] - onset                              # S23
        posterior = ChannelwisePosterior(task.weight_mean, task.weight_cov, noise)
        posterior.condition_batch(trained_model.basis(
            np.clip(out.alpha * t_star / task.mean_duration_ns, 0.0, 1.0)), demo.values[received])
        last = demo.stamps_ns[received].max()
        tau_f = now - last          # the latest observation's delay, plus the time since
        ahead = (last - onset) + tau_f + tau_b_ns + np.arange(51) * TICK_NS    # S26
        expected = posterior.mean_at(trained_model.basis(
            np.clip(out.alpha * ahead / task.mean_duration_ns, 0.0, 1.0)))
        np.testing.assert_allclose(out.predicted, expected[0], rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(out.horizon, expected[1:], rtol=1e-7, atol=1e-9)
        checked += 1
    assert checked == 5


def _replay_with_offset(model, motion, config, offset_of):
    """Replay ``motion``; the observation at the middle of the prescient phase moved on
    r_hand_x to ``offset_of(mean, spread)``; returns the modes."""
    tau = NS_PER_S // 2
    seen = []
    predictor = make_predictor("promp", model, config)
    replay(predictor, motion.demo, tau, tau,
           on_tick=lambda now, out: seen.append((now, predictor.onset_ns, out)))
    prescient = [(now, onset, out) for now, onset, out in seen if out.mode == "prescient"]
    assert prescient and all(out.mode != "fallback" for _, _, out in seen)
    now, onset, out = prescient[len(prescient) // 2]
    i = int(np.searchsorted(motion.demo.stamps_ns, now - tau))
    task = model.tasks[model.task_names.index(out.task)]
    phi = model.basis(np.clip(out.alpha * (motion.demo.stamps_ns[i] - onset)
                              / task.mean_duration_ns, 0.0, 1.0)[None])
    mean = float(phi[0] @ task.weight_mean[R_HAND_X])
    variance = float(phi[0] @ task.weight_cov[R_HAND_X] @ phi[0])
    values = motion.demo.values.copy()
    values[i, R_HAND_X] = offset_of(mean, variance)
    changed = type(motion.demo)(stamps_ns=motion.demo.stamps_ns, values=values,
                                channels=motion.demo.channels, task=motion.demo.task,
                                source=motion.demo.source)
    return [o.mode for o in replay(predictor, changed, tau, tau).outputs]


@pytest.mark.parametrize("bound", ["std", "variance"])
def test_s29_falls_back_when_a_hand_leaves_the_learned_mean_by_the_spread_plus_5_cm(
        trained_model, test_motions, bound):
    """Delta_sigma = the learned std (default) or variance (as printed) + 5 cm: 1 mm inside
    keeps the prediction, 1 mm outside falls back (S29)."""
    # The default's bound is the standard deviation: not passed, so that it is pinned.
    config = _single_reading_config(**({} if bound == "std" else {"fallback_bound": bound}))
    assert config.fallback_bound == bound
    margin = 0.05
    assert config.fallback_margin == margin == PredictorConfig.paper().fallback_margin

    def spread(variance):
        return np.sqrt(variance) if bound == "std" else variance

    motion = test_motions[1]
    inside = _replay_with_offset(trained_model, motion, config,
                                 lambda m, v: m + spread(v) + margin - 0.001)
    outside = _replay_with_offset(trained_model, motion, config,
                                  lambda m, v: m - spread(v) - margin - 0.001)
    assert "fallback" not in inside
    assert "fallback" in outside
    assert PredictorConfig.paper().fallback_bound == "variance"
