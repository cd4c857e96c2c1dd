"""Overlays in the recording: one row per message of each stream, errors, 3D points, trails."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplog.analysis.metrics import tracking_rms
from teleoplog.timebase import NS_PER_S
from teleoplog.viz import entities as e
from teleoplog.viz.overlays import TRAIL_POINTS, TRAIL_S, trail_indices
from teleoplog.viz.replay_data import REFERENCE_STREAMS


def test_every_stream_and_channel_has_one_row_per_message(rrd_ik, reader_ik):
    ticks = reader_ik.columns("/predictor/state").stamps_ns
    origin = ticks[0]
    assert reader_ik.has_topic("/predictor/predicted"), "the fixture replay predicts"
    for source, topic in REFERENCE_STREAMS.items():
        columns = reader_ik.columns(topic)
        for j, channel in enumerate(columns.names):
            times, values = rrd_ik.temporal(e.plot_path(channel, source), "Scalars:scalars")
            np.testing.assert_array_equal(times, columns.stamps_ns - origin)
            np.testing.assert_array_equal([v[0] for v in values], columns.values[:, j])
        assert rrd_ik.static(e.plot_path(columns.names[0], source), "SeriesLines:names") == [
            [source]]


def test_tick_streams_sit_on_the_tick_timeline(rrd_ik, reader_ik):
    ticks = reader_ik.columns("/predictor/state").stamps_ns
    for source in ("commanded", "achieved"):
        numbers, _ = rrd_ik.temporal(e.plot_path("r_hand_x", source), "Scalars:scalars",
                                     timeline=e.TICK_TIMELINE)
        np.testing.assert_array_equal(numbers, np.arange(len(ticks)))
    # The feedback is displayed tau_b after its tick: its tick number is that of its display time.
    numbers, _ = rrd_ik.temporal(e.plot_path("r_hand_x", "feedback"), "Scalars:scalars",
                                 timeline=e.TICK_TIMELINE)
    feedback = reader_ik.columns("/operator/feedback").stamps_ns
    expected = np.searchsorted(ticks, feedback, side="right") - 1
    np.testing.assert_array_equal(numbers, np.sort(expected))


def test_feedback_errors_give_the_replay_summary_rms(rrd_ik, reader_ik):
    """The logged feedback error is against the operator's stream: its RMS is the replay's
    own feedback RMS against the operator."""
    summary = reader_ik.metadata_value("replay", "feedback_rms_vs_operator")
    ideal = reader_ik.columns("/operator/reference")
    feedback = reader_ik.columns("/operator/feedback")
    expected = tracking_rms(ideal.stamps_ns, ideal.values, feedback.stamps_ns, feedback.values)
    for j, channel in enumerate(ideal.names):
        _, values = rrd_ik.temporal(e.error_path(channel, "feedback"), "Scalars:scalars")
        rms = np.sqrt(np.mean(np.square([v[0] for v in values])))
        np.testing.assert_allclose(rms, expected[j], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(rms, summary[channel], rtol=1e-6, atol=1e-12)


def test_hand_distance_error_is_the_norm_of_the_channel_errors(rrd_ik):
    for source in e.ERROR_SOURCES:
        parts = [np.array([v[0] for v in rrd_ik.temporal(e.error_path(c, source),
                                                          "Scalars:scalars")[1]])
                 for c in ("r_hand_x", "r_hand_y", "r_hand_z")]
        _, distance = rrd_ik.temporal(e.error_path("r_hand_distance", source), "Scalars:scalars")
        np.testing.assert_allclose([d[0] for d in distance], np.linalg.norm(parts, axis=0))


def test_points_are_the_hands_and_the_ground_projected_com(rrd_ik, reader_ik):
    for source, topic in REFERENCE_STREAMS.items():
        columns = reader_ik.columns(topic)
        times, rows = rrd_ik.temporal(f"{e.POINTS}/{source}", "Points3D:positions")
        assert len(rows) == len(columns.stamps_ns)
        k = len(rows) // 2
        r_hand, l_hand, com = (np.array(p) for p in rows[k])
        np.testing.assert_allclose(r_hand, columns.select(["r_hand_x", "r_hand_y",
                                                           "r_hand_z"])[k], atol=1e-6)
        np.testing.assert_allclose(l_hand, columns.select(["l_hand_x", "l_hand_y",
                                                           "l_hand_z"])[k], atol=1e-6)
        np.testing.assert_allclose(com, [*columns.select(["com_x", "com_y"])[k], 0.0], atol=1e-6)
        colors = rrd_ik.static(f"{e.POINTS}/{source}", "Points3D:colors")
        assert len(colors) == 1


def test_trails_end_at_the_current_point(rrd_ik):
    _, points = rrd_ik.temporal(f"{e.POINTS}/ideal", "Points3D:positions")
    _, strips = rrd_ik.temporal(f"{e.TRAILS}/ideal", "LineStrips3D:strips")
    assert len(points) == len(strips)
    for k in (0, 10, len(points) - 1):
        assert len(strips[k]) == len(e.BODY_POINTS)
        for body, strip in enumerate(strips[k]):
            np.testing.assert_allclose(strip[-1], points[k][body], atol=1e-6)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.integers(1, 60_000_000), min_size=1, max_size=300))
def test_trail_indices_stay_in_the_window_and_end_at_the_row(gaps):
    stamps = np.cumsum(np.array(gaps, dtype=np.int64))
    index = trail_indices(stamps)
    assert index.shape == (len(stamps), TRAIL_POINTS)
    np.testing.assert_array_equal(index[:, -1], np.arange(len(stamps)))
    assert np.all(np.diff(index, axis=1) >= 0), "oldest first"
    assert np.all(stamps[:, None] - stamps[index] <= TRAIL_S * NS_PER_S)
    assert np.all(index <= np.arange(len(stamps))[:, None])
