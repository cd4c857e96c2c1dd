import numpy as np
import pytest
from synthetic_promp import SEGMENTATION, synth_motion

from teleoplog.promp import detect_motion
from teleoplog.promp.segmentation import StampOrderedSpeeds, backward_speeds


def test_onset_and_end_are_found_near_the_true_motion_bounds():
    rng = np.random.default_rng(3)
    for task in ("reach_high", "pick_box"):
        motion = synth_motion(task, rng)
        demo = motion.demo
        onset, end = detect_motion(demo.stamps_ns, demo.values, demo.channels, SEGMENTATION)
        start_error = (demo.stamps_ns[onset] - motion.motion_start_ns) / 1e9
        end_error = (demo.stamps_ns[end] - motion.motion_start_ns - motion.duration_ns) / 1e9
        # Minimum-jerk starts and ends slowly: the threshold is crossed a little inside.
        assert 0.0 < start_error < 0.45
        assert -0.45 < end_error < 0.15


def test_a_resting_recording_has_no_motion():
    rng = np.random.default_rng(4)
    motion = synth_motion("reach_high", rng, shape={})
    demo = motion.demo
    assert detect_motion(demo.stamps_ns, demo.values, demo.channels, SEGMENTATION) is None


def test_backward_speed_of_a_uniform_motion_is_its_speed():
    stamps = np.arange(50, dtype=np.int64) * 10_000_000
    values = np.zeros((50, 3))
    values[:, 0] = 0.3 * stamps / 1e9
    values[:, 1] = 0.4 * stamps / 1e9
    speeds = backward_speeds(stamps, values, [np.arange(3)], 100_000_000)
    assert np.all(speeds[:10] == 0.0)
    np.testing.assert_allclose(speeds[10:], 0.5)


def test_speeds_in_stamp_order_from_out_of_order_arrivals_are_the_training_speeds():
    """Observations inserted in a jittered arrival order (std 10 ticks) end with the speeds
    backward_speeds gives on the whole stream, and every speed an insert reports is the one
    at that stamp from the observations held then."""
    rng = np.random.default_rng(5)
    motion = synth_motion("pick_box", rng)
    demo = motion.demo
    groups = SEGMENTATION.groups(demo.channels)
    window = SEGMENTATION.velocity_window_ns
    expected = backward_speeds(demo.stamps_ns, demo.values, groups, window)
    arrival = demo.stamps_ns + rng.normal(0.0, 0.1e9, len(demo.stamps_ns))
    buffer = StampOrderedSpeeds(groups, window)
    held = []
    for k in np.argsort(arrival, kind="stable"):
        reported = buffer.add(int(demo.stamps_ns[k]), demo.values[k])
        held.append(k)
        stamps = np.sort(demo.stamps_ns[held])
        values = demo.values[np.searchsorted(demo.stamps_ns, stamps)]
        now = dict(zip(stamps.tolist(), backward_speeds(stamps, values, groups, window),
                       strict=True))
        assert reported and reported[0][0] == int(demo.stamps_ns[k])
        for stamp, speed in reported:
            assert speed == pytest.approx(now[stamp], rel=1e-12)
    assert buffer.stamps == demo.stamps_ns[-len(buffer.stamps):].tolist()
    assert len(buffer.stamps) < len(demo.stamps_ns)       # the older ones were let go
    np.testing.assert_allclose(buffer.speeds, expected[-len(buffer.stamps):], rtol=1e-12)
