"""The motion's evidence ends: the reference comes back to what the operator did (S29).

A stream that stops mid-motion (the end of a recording cut while the hand still moves, or
an outage) leaves the predictor with no rest to see and a phase below 1: without a rule for
the silence the reference stayed on the posterior mean, centimetres from the operator's
last pose, to the last tick of the replay.
"""

import numpy as np
from synthetic_promp import replay

from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp import Demonstration
from teleoplog.timebase import NS_PER_S, TICK_NS

TAU = NS_PER_S // 2


def _cut(motion, fraction: float) -> Demonstration:
    """The motion's samples up to ``fraction`` of its movement (no rest at the end)."""
    end = motion.motion_start_ns + int(fraction * motion.duration_ns)
    keep = motion.demo.stamps_ns <= end
    demo = motion.demo
    return Demonstration(demo.stamps_ns[keep], demo.values[keep], demo.channels, demo.task)


def test_a_stream_cut_mid_motion_hands_back_to_the_last_observation(trained_model,
                                                                    test_motions):
    config = PredictorConfig()
    predictor = make_predictor("promp", trained_model, config)
    for motion in test_motions[::3]:
        demo = _cut(motion, 0.6)
        result = replay(predictor, demo, TAU, TAU, extra_s=3.0)
        outputs, ticks = result.outputs, result.ticks_ns
        last_arrival = demo.stamps_ns[-1] + TAU
        arrived = ticks >= last_arrival
        at_last_arrival = outputs[int(np.argmax(arrived))]
        # The mechanism: predicted, away from the delayed signal, when the stream stops.
        assert at_last_arrival.mode == "prescient"
        assert np.abs(at_last_arrival.reference - at_last_arrival.delayed).max() > 0.01
        # Within the silence limit and one longest blend, the reference is the operator's
        # last pose again, and stays there.
        back = last_arrival + max(config.horizon_ticks * TICK_NS, config.rest_duration_ns) \
            + (config.blend_max_ticks + 2) * TICK_NS
        for now, output in zip(ticks, outputs, strict=True):
            if now >= back:
                assert output.mode != "prescient"
                np.testing.assert_array_equal(output.reference, demo.values[-1])
                assert np.all(output.beta == 0.0)


def test_a_short_outage_inside_the_horizon_keeps_the_prediction(trained_model, test_motions):
    """Lost packets for less than the horizon are what S26's horizon is for: no hand-back."""
    motion = test_motions[1]
    stamps = motion.demo.stamps_ns
    outage_start = motion.motion_start_ns + motion.duration_ns // 2
    lost = np.flatnonzero((stamps >= outage_start) & (stamps < outage_start + 3 * NS_PER_S // 10))
    predictor = make_predictor("promp", trained_model)
    modes = [o.mode for o in replay(predictor, motion.demo, TAU, TAU,
                                    drop=set(lost.tolist())).outputs]
    assert "prescient" in modes
    assert "fallback" not in modes
