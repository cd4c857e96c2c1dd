import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from teleoplog.predict.blend import PolicyBlend, blend_durations, sigmoid_beta


def test_durations_are_the_difference_in_mm_or_tenths_of_degrees_clamped():
    difference = np.array([0.05, 0.0004, 0.5, math.radians(2.0), math.radians(0.05)])
    cartesian = np.array([True, True, True, False, False])
    np.testing.assert_array_equal(blend_durations(difference, cartesian, 10, 100),
                                  [50, 10, 100, 20, 10])


def test_beta_runs_exactly_from_zero_to_one_along_the_sigmoid():
    durations = np.array([40, 80])
    assert np.all(sigmoid_beta(0, durations) == 0.0)
    assert np.all(sigmoid_beta(80, durations) == 1.0)
    np.testing.assert_allclose(sigmoid_beta(20, durations)[0], 0.5)
    np.testing.assert_allclose(sigmoid_beta(40, durations)[1], 0.5)
    # Between the ends it is the S28 sigmoid, affinely rescaled.
    raw = 1 / (1 + math.exp(-12 * (10 / 40 - 0.5)))
    start = 1 / (1 + math.exp(6))
    np.testing.assert_allclose(sigmoid_beta(10, durations)[0], (raw - start) / (1 - 2 * start))


signals = arrays(np.float64, (60, 3), elements=st.floats(-1, 1))


@settings(max_examples=60, deadline=None)
@given(source=signals, target=signals, cartesian=st.lists(st.booleans(), min_size=3,
                                                          max_size=3),
       min_ticks=st.integers(1, 20), extra=st.integers(0, 200))
def test_blend_keeps_beta_in_range_and_the_output_continuous(source, target, cartesian,
                                                              min_ticks, extra):
    # Slowly varying signals: cumulative sums of small steps.
    source = np.cumsum(source * 1e-3, axis=0)
    target = np.cumsum(target * 1e-3, axis=0) + 0.2 * target[0]
    blend = PolicyBlend(source[0], target[0], np.array(cartesian), min_ticks,
                        min_ticks + extra)
    outputs, betas = [], []
    for i in range(len(source)):
        if i:
            blend.advance()
        betas.append(blend.beta.copy())
        outputs.append(blend.mix(source[i], target[i]))
    betas, outputs = np.array(betas), np.array(outputs)
    assert np.all((betas >= 0) & (betas <= 1))
    assert np.all(np.diff(betas, axis=0) >= 0)
    np.testing.assert_array_equal(outputs[0], source[0])
    # Per tick, the output moves by at most the signals' steps plus the blend's own step,
    # whose slope is at most 3 / Delta y (S28's sigmoid: 12 / 4) of the gap.
    gap = np.abs(target - source)
    max_beta_step = 3.0 / (1 - 2 / (1 + math.exp(6))) / blend.durations
    bound = (np.abs(np.diff(source, axis=0)) + np.abs(np.diff(target, axis=0))
             + max_beta_step * gap[1:] + 1e-12)
    assert np.all(np.abs(np.diff(outputs, axis=0)) <= bound)
    done = np.arange(len(source)) >= blend.durations.max()
    if done.any():
        np.testing.assert_array_equal(outputs[done], target[done])
