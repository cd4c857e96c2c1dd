"""The prescient predictor driven tick by tick, as by the replay loop."""

import numpy as np
import pytest
from synthetic_promp import CHANNELS, UNSEEN_TASK, replay, synth_motion

from teleoplog.errors import ConfigError
from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import MODES, Observation, PredictorConfig
from teleoplog.promp import detect_motion
from teleoplog.promp.recognition import TaskBank
from teleoplog.timebase import NS_PER_S, TICK_NS

TAU = NS_PER_S // 2
HANDS = [CHANNELS.index(c) for c in ("r_hand_x", "r_hand_y", "r_hand_z",
                                     "l_hand_x", "l_hand_y", "l_hand_z")]


def _future_truth(motion, ticks, tau_b):
    index = np.minimum(np.searchsorted(motion.demo.stamps_ns, ticks + tau_b),
                       len(motion.truth) - 1)
    return motion.truth[index]


def test_held_out_motions_are_recognised_after_the_window_and_predicted(trained_model,
                                                                       test_motions):
    predictor = make_predictor("promp", trained_model)
    window = PredictorConfig().recognition_window_ns
    promp_errors, delayed_errors = [], []
    for motion in test_motions:
        result = replay(predictor, motion.demo, TAU, TAU).started()
        outputs = result.outputs
        modes = [o.mode for o in outputs]
        assert set(modes) <= set(MODES)
        assert {o.task for o in outputs if o.task} == {motion.demo.task}
        first = modes.index("prescient")
        # Recognition needs the window's motion after the onset, which arrives tau_f later.
        assert result.ticks_ns[first] - motion.motion_start_ns >= window + TAU
        assert outputs[first].task_distances[motion.demo.task] == \
            min(outputs[first].task_distances.values())
        assert "fallback" not in modes
        assert modes[-1] == "idle"
        truth = _future_truth(motion, result.ticks_ns, TAU)
        prescient = np.array([m == "prescient" for m in modes])
        reference = np.array([o.reference for o in outputs])
        delayed = np.array([o.delayed for o in outputs])
        promp_errors.append(np.abs(reference - truth)[prescient][:, HANDS].mean())
        delayed_errors.append(np.abs(delayed - truth)[prescient][:, HANDS].mean())
    assert np.mean(promp_errors) < 0.75 * np.mean(delayed_errors)


def test_an_untrained_task_falls_back_to_the_delayed_signal(trained_model):
    rng = np.random.default_rng(21)
    predictor = make_predictor("promp", trained_model)
    motion = synth_motion("wave_left", rng, shape=UNSEEN_TASK)
    outputs = replay(predictor, motion.demo, TAU, TAU).started().outputs
    modes = [o.mode for o in outputs]
    assert "fallback" in modes
    last_fallback = len(modes) - 1 - modes[::-1].index("fallback")
    # At the end of the fallback blend, the reference is the delayed signal again.
    np.testing.assert_array_equal(outputs[last_fallback].reference,
                                  outputs[last_fallback].delayed)
    assert np.all(outputs[last_fallback].beta == 0.0)


def test_beta_stays_in_range_and_the_reference_is_continuous(trained_model, test_motions):
    predictor = make_predictor("promp", trained_model)
    for motion in test_motions[::2] + [synth_motion("x", np.random.default_rng(5),
                                                    shape=UNSEEN_TASK)]:
        outputs = replay(predictor, motion.demo, TAU, TAU).started().outputs
        beta = np.array([o.beta for o in outputs])
        assert np.all((beta >= 0) & (beta <= 1))
        reference = np.array([o.reference for o in outputs])
        delayed = np.array([o.delayed for o in outputs])
        jumps = np.abs(np.diff(reference, axis=0))[:, HANDS].max()
        delayed_jumps = np.abs(np.diff(delayed, axis=0))[:, HANDS].max()
        # No step larger than a few delayed-signal steps (a 10 cm switch would be 100 mm).
        assert jumps < 3 * delayed_jumps + 0.002


def test_reference_is_none_only_before_the_first_observation(trained_model, test_motions):
    predictor = make_predictor("promp", trained_model)
    first = predictor.step(0, [], TAU)
    assert first.reference is None and first.mode == "idle" and first.horizon is None
    demo = test_motions[0].demo
    output = predictor.step(TAU, [Observation(0, TAU, demo.values[0])], TAU)
    np.testing.assert_array_equal(output.reference, demo.values[0])
    assert output.horizon.shape == (PredictorConfig().horizon_ticks, len(CHANNELS))
    assert output.tau_f_ns == TAU
    later = predictor.step(TAU + TICK_NS, [], TAU)
    np.testing.assert_array_equal(later.reference, demo.values[0])


def test_nan_duplicate_and_out_of_order_observations(trained_model, test_motions):
    demo = test_motions[0].demo
    predictor = make_predictor("promp", trained_model)
    good = [Observation(int(demo.stamps_ns[k]), int(demo.stamps_ns[k]) + TAU, demo.values[k])
            for k in range(3)]
    bad = np.array(demo.values[3])
    bad[4] = np.nan
    output = predictor.step(int(demo.stamps_ns[3]) + TAU,
                            [good[0], good[2], good[1], good[2],
                             Observation(int(demo.stamps_ns[3]), 0, bad)], TAU)
    np.testing.assert_array_equal(output.delayed, demo.values[2])
    assert predictor.counters.skipped_non_finite == 1
    assert predictor.counters.duplicates == 1
    assert predictor.counters.out_of_order == 1
    assert np.all(np.isfinite(output.reference))


def test_lost_packets_and_delays_longer_than_the_motion(trained_model, test_motions):
    motion = test_motions[1]
    rng = np.random.default_rng(2)
    drop = set(rng.choice(len(motion.demo.stamps_ns), size=len(motion.demo.stamps_ns) // 5,
                          replace=False).tolist())
    predictor = make_predictor("promp", trained_model)
    outputs = replay(predictor, motion.demo, TAU, 20 * NS_PER_S, drop=drop).outputs
    prescient = [o for o in outputs if o.mode == "prescient"]
    assert all(np.all(np.isfinite(o.reference)) for o in outputs if o.reference is not None)
    # tau_b far beyond the motion: the prediction holds the final mean (phase 1); once the
    # blends are over the reference is that prediction, and so is the whole horizon.
    last = prescient[-1]
    np.testing.assert_array_equal(last.reference, last.predicted)
    np.testing.assert_allclose(last.horizon, np.tile(last.predicted, (len(last.horizon), 1)),
                               rtol=1e-12, atol=1e-15)


def test_joint_covariance_needs_a_joint_model(trained_model):
    with pytest.raises(ConfigError, match="joint"):
        make_predictor("promp", trained_model, PredictorConfig(joint_covariance=True))


def test_bad_configurations_are_config_errors():
    with pytest.raises(ConfigError):
        PredictorConfig(alpha_mode="guess")
    with pytest.raises(ConfigError):
        PredictorConfig(blend_min_ticks=0)
    with pytest.raises(ConfigError, match="model"):
        make_predictor("promp", None)
    with pytest.raises(ConfigError, match="unknown predictor"):
        make_predictor("psychic", None)


def test_consecutive_motions_are_each_recognised(trained_model, test_motions):
    """Two motions in one stream: back to idle after the first, the second recognised."""
    first, second = test_motions[0], test_motions[5]
    offset = first.demo.stamps_ns[-1] + 10_000_000 - second.demo.stamps_ns[0]
    from teleoplog.promp import Demonstration

    both = Demonstration(np.concatenate([first.demo.stamps_ns, second.demo.stamps_ns + offset]),
                         np.concatenate([first.demo.values, second.demo.values]),
                         first.demo.channels, "both")
    outputs = replay(make_predictor("promp", trained_model), both, TAU, TAU).started().outputs
    tasks = [o.task for o in outputs]
    recognised = [t for i, t in enumerate(tasks) if t and (i == 0 or tasks[i - 1] != t)]
    assert recognised == [first.demo.task, second.demo.task]
    assert [o.mode for o in outputs].count("fallback") == 0


def test_the_online_onset_under_reordering_is_the_training_onset(trained_model, test_motions):
    """Under the paper's forward jitter (tau_f ~ N(750 ms, 100 ms), packets 10 ms apart:
    most observations arrive out of order) the onset t0 from which S23 measures t* is the
    one training's segmentation finds on the whole motion: the speeds are taken in
    send-stamp order (S8), from every observation received. S17 is then taken on every
    observation received from t0 on, those received before the onset was found included."""
    predictor = make_predictor("promp", trained_model)
    bank = TaskBank(trained_model)
    rng = np.random.default_rng(8)
    for motion in test_motions[::2]:
        demo = motion.demo
        onset, _ = detect_motion(demo.stamps_ns, demo.values, demo.channels,
                                 trained_model.segmentation)
        at_recognition = []

        def record(now_ns, output, seen=at_recognition):
            if output.mode == "prescient" and not seen:
                seen.append((now_ns, predictor.onset_ns, output.task_distances))

        result = replay(predictor, demo, 750 * NS_PER_S // 1000, TAU,
                        jitter=(rng, NS_PER_S // 10), on_tick=record)
        assert predictor.counters.out_of_order > len(demo.stamps_ns) // 2
        assert at_recognition, "the motion was not recognised"
        now_ns, onset_ns, distances = at_recognition[0]
        assert abs(onset_ns - int(demo.stamps_ns[onset])) <= 2 * TICK_NS
        seen = (result.receive_ns <= now_ns) & (demo.stamps_ns >= onset_ns)
        expected = bank.distances((demo.stamps_ns[seen] - onset_ns) / NS_PER_S,
                                  demo.values[seen])
        np.testing.assert_allclose([distances[name] for name in bank.names], expected,
                                   rtol=1e-9)
