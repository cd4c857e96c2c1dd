import numpy as np

from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import Observation, PredictorConfig
from teleoplog.timebase import NS_PER_S, TICK_NS

CHANNELS = ("a_x", "a_y")
TAU_F = 300_000_000
TAU_B = 200_000_000


def _linear(t_ns):
    t = t_ns / NS_PER_S
    return np.array([0.1 + 0.5 * t, -0.2 * t])


def _drive(predictor, n_ticks, drop=()):
    outputs = []
    for k in range(n_ticks):
        now = k * TICK_NS
        sent = now - TAU_F
        new = [] if sent < 0 or k in drop else [Observation(sent, now, _linear(sent))]
        outputs.append(predictor.step(now, new, TAU_B))
    return outputs


def test_delayed_outputs_the_latest_observation():
    predictor = make_predictor("delayed", None, channels=CHANNELS)
    outputs = _drive(predictor, 60)
    assert all(o.reference is None for o in outputs[:30])
    last = outputs[-1]
    np.testing.assert_array_equal(last.reference, _linear(59 * TICK_NS - TAU_F))
    assert last.mode == "delayed" and last.tau_f_ns == TAU_F and np.all(last.beta == 0)
    # An older packet does not move the delayed signal; NaN packets are skipped.
    older = predictor.step(60 * TICK_NS, [Observation(5_000_000, 60 * TICK_NS, _linear(0)),
                                          Observation(10**9, 0, np.array([np.nan, 0.0]))],
                           TAU_B)
    np.testing.assert_array_equal(older.reference, last.reference)
    assert predictor.filter.counters.skipped_non_finite == 1
    assert predictor.filter.counters.out_of_order == 1


def test_constant_velocity_extrapolates_a_linear_motion_exactly():
    predictor = make_predictor("constant-velocity", None, channels=CHANNELS,
                               config=PredictorConfig(horizon_ticks=5))
    outputs = _drive(predictor, 80, drop={70, 71, 72})
    for k in (60, 71, 79):  # including ticks without a new packet
        output = outputs[k]
        now = k * TICK_NS
        np.testing.assert_allclose(output.reference, _linear(now + TAU_B), atol=1e-12)
        np.testing.assert_allclose(output.horizon[2], _linear(now + TAU_B + 3 * TICK_NS),
                                   atol=1e-12)
        assert output.mode == "prescient"
    assert outputs[30].mode == "delayed"  # a single observation: no velocity yet


def test_baselines_take_the_model_channels_or_the_reference_channels(trained_model):
    assert make_predictor("delayed", trained_model).channels == trained_model.channels
    assert len(make_predictor("constant-velocity", None).channels) == 20
