"""The predictor and the network in the recording: mode, task, beta, alpha, tau_f, tau_b."""

from __future__ import annotations

import numpy as np

from teleoplog.timebase import NS_PER_S
from teleoplog.viz import predictor as p
from teleoplog.viz.predictor import MODES, changes


def _states(reader):
    return [m for _, _, m in reader.messages(["/predictor/state"])]


def test_mode_and_task_lanes_change_where_the_log_changes(rrd_ik, reader_ik):
    states = _states(reader_ik)
    origin = states[0].header.stamp.sec * NS_PER_S + states[0].header.stamp.nanosec
    for entity, field in ((p.MODE, "mode"), (p.TASK, "task")):
        labels = [getattr(s, field) for s in states]
        times, values = rrd_ik.temporal(entity, "StateChange:state")
        expected = [labels[0]] + [b for a, b in zip(labels, labels[1:], strict=False) if a != b]
        assert [v[0] for v in values] == expected
        at = [i for i in range(len(labels)) if i == 0 or labels[i] != labels[i - 1]]
        stamps = [states[i].header.stamp.sec * NS_PER_S + states[i].header.stamp.nanosec
                  for i in at]
        np.testing.assert_array_equal(times, np.array(stamps) - origin)
    assert "prescient" in {s.mode for s in states}, "the fixture replay reaches prescient mode"


def test_mode_code_has_one_row_per_tick(rrd_ik, reader_ik):
    states = _states(reader_ik)
    _, codes = rrd_ik.temporal(p.MODE_CODE, "Scalars:scalars")
    assert [MODES[int(c[0])] for c in codes] == [s.mode for s in states]


def test_the_text_log_names_every_mode_change(rrd_ik, reader_ik):
    modes = [s.mode for s in _states(reader_ik)]
    _, texts = rrd_ik.temporal(p.LOG, "TextLog:text")
    logged = [t[0].split(",")[0].removeprefix("mode ") for t in texts]
    collapsed = [logged[0]] + [b for a, b in zip(logged, logged[1:], strict=False) if a != b]
    assert collapsed == [modes[i] for i in changes(modes)]


def test_beta_alpha_and_task_distances_follow_the_state(rrd_ik, reader_ik):
    states = _states(reader_ik)
    _, beta = rrd_ik.temporal(p.BETA, "Scalars:scalars")
    assert len(beta) == len(states)
    np.testing.assert_array_equal(np.array(beta), np.array([s.beta for s in states]))
    assert rrd_ik.static(p.BETA, "SeriesLines:names") == [list(states[0].names)]
    alpha = [s.alpha for s in states if np.isfinite(s.alpha)]
    assert alpha, "alpha is estimated during the replay"
    _, logged = rrd_ik.temporal(p.ALPHA, "Scalars:scalars")
    np.testing.assert_array_equal([a[0] for a in logged], alpha)
    _, distances = rrd_ik.temporal(p.TASK_DISTANCES, "Scalars:scalars")
    finite = [s.task_distances for s in states if np.all(np.isfinite(s.task_distances))]
    np.testing.assert_array_equal(np.array(distances), np.array(finite))


def test_tau_f_per_packet_and_tau_b_per_tick(rrd_ik, reader_ik):
    packets = [m for _, _, m in reader_ik.messages(["/robot/received"])]
    times, tau_f = rrd_ik.temporal(p.TAU_F, "Scalars:scalars")
    assert len(tau_f) == len(packets)
    by_receive = sorted(packets, key=lambda m: m.receive_time_ns)
    np.testing.assert_allclose([t[0] for t in tau_f],
                               [(m.receive_time_ns - m.send_time_ns) / NS_PER_S
                                for m in by_receive], rtol=1e-12)
    states = _states(reader_ik)
    _, tau_b = rrd_ik.temporal(p.TAU_B, "Scalars:scalars")
    np.testing.assert_array_equal([t[0] for t in tau_b], [s.tau_b for s in states])
