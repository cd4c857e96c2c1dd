"""The replay: determinism, what it writes, compensation, trace-driven delays, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.analysis.metrics import rms_by_channel
from teleoplog.channels import HAND_CHANNELS, REFERENCE_CHANNELS
from teleoplog.errors import ConfigError, LogFormatError, ModelError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import topics as tp
from teleoplog.net.trace import TraceWarning
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog_cli.main import cli

REPLAY_TOPICS = {tp.OPERATOR_REFERENCE, tp.RECEIVED_PACKETS, tp.PREDICTOR_STATE,
                 tp.PREDICTOR_DELAYED, tp.PREDICTOR_PREDICTED, tp.CONTROLLER_REFERENCE,
                 tp.ROBOT_ACHIEVED, tp.OPERATOR_FEEDBACK, tp.ROBOT_JOINT_STATES, tp.TF,
                 tp.ROBOT_STATUS, tp.ROBOT_UNDELAYED, tp.MARKERS_TF, tp.TF_STATIC,
                 tp.ROBOT_DESCRIPTION}


@pytest.fixture(scope="module")
def compensated(tmp_path_factory, sample_model, test_log):
    out = tmp_path_factory.mktemp("replay") / "promp.mcap"
    result, summary = replay_log(test_log, out, sample_model, ReplayConfig(seed=3))
    return out, result, summary


def test_output_holds_every_stream_with_provenance(compensated, test_log):
    out, result, summary = compensated
    reader = LogReader(out)
    assert set(reader.topics()) == REPLAY_TOPICS
    ticks = len(result.ticks.tick_ns)
    for topic in (tp.PREDICTOR_STATE, tp.CONTROLLER_REFERENCE, tp.ROBOT_JOINT_STATES, tp.TF):
        assert reader.topics()[topic].count == ticks
    provenance = reader.metadata_value("provenance", "config")
    assert provenance["seed"] == 3 and provenance["forward_delay"] == "paper:tau_fd=0.75"
    inputs = reader.metadata_value("provenance", "inputs")
    assert inputs[0]["name"] == test_log.name and len(inputs[0]["sha256"]) == 64
    assert "path" not in inputs[0]  # given absolute: this machine's folders are not recorded
    packets = reader.columns(tp.RECEIVED_PACKETS)
    sent = reader.columns(tp.OPERATOR_REFERENCE)
    assert packets.values.shape[1] == len(REFERENCE_CHANNELS)
    assert len(packets.stamps_ns) == len(sent.stamps_ns)  # no loss by default


def test_measured_forward_delay_follows_the_papers_model(compensated):
    _, result, _ = compensated
    delays = result.deliveries.delay_ns / 1e9
    assert abs(delays.mean() - 0.75) < 0.02 and abs(delays.std() - 0.1) < 0.02
    assert result.deliveries.n_reordered > 0  # jitter of 100 ms at 10 ms spacing reorders


def test_compensation_beats_the_delayed_robot(compensated, sample_model, test_log):
    _, _, with_prediction = compensated
    _, without = replay_log(test_log, None, sample_model,
                            ReplayConfig(seed=3, predictor="delayed"))
    assert with_prediction["task"] == "reach_bottle_table"
    hand = ("r_hand_x", "r_hand_y", "r_hand_z")
    # The right hand's error as a whole (with the operators' spread, issue 20, one
    # coordinate of one motion may come out worse: Table S2 compares means over motions).
    assert sum(with_prediction["feedback_rms"][c] for c in hand) \
        < 0.8 * sum(without["feedback_rms"][c] for c in hand)


def test_the_non_delayed_trajectory_is_the_robot_driven_without_network(compensated, test_log):
    out, result, summary = compensated
    from teleoplog.replay.robot_side import make_robot_side

    # The sample log is on the 100 Hz tick grid: one IK step per operator sample.
    config = ReplayConfig()
    robot = make_robot_side("kinematic", True, result.channels, config.robot_model,
                            reference_lowpass_s=config.reference_lowpass_s)
    robot.reset(result.ideal.values[0])
    direct = np.array([robot.step(row, 0.01).achieved for row in result.ideal.values])
    assert np.array_equal(result.undelayed_ns, result.ideal.stamps_ns)
    assert np.array_equal(direct, result.undelayed)
    written = LogReader(out).columns(tp.ROBOT_UNDELAYED)
    assert np.array_equal(written.stamps_ns, result.ideal.stamps_ns)
    assert np.allclose(written.values, result.undelayed)
    # The IK follows the hands to millimetres without delay (and without the reference
    # low-pass, which makes the robot lag by its time constant), the weak postures less well.
    unfiltered = make_robot_side("kinematic", True, result.channels, config.robot_model,
                                 reference_lowpass_s=0.0)
    unfiltered.reset(result.ideal.values[0])
    own = rms_by_channel(np.sqrt(np.mean(
        (np.array([unfiltered.step(row, 0.01).achieved for row in result.ideal.values])
         - result.ideal.values) ** 2, axis=0)), result.channels)
    assert max(own[c] for c in HAND_CHANNELS) < 0.005
    lagging = summary["undelayed_rms"]
    assert max(lagging[c] for c in HAND_CHANNELS) > max(own[c] for c in HAND_CHANNELS)
    assert summary["feedback_rms"] != summary["feedback_rms_vs_operator"]


def test_without_ik_the_non_delayed_trajectory_is_the_operator_stream(sample_model, test_log):
    result, summary = replay_log(test_log, None, sample_model, ReplayConfig(ik=False))
    assert result.undelayed is None
    assert summary["feedback_rms"] == summary["feedback_rms_vs_operator"]
    assert set(summary["undelayed_rms"].values()) == {0.0}


def test_operator_sees_a_constant_backward_delay(compensated):
    _, result, _ = compensated
    shown = result.feedback_ns - result.ticks.tick_ns[result.playout.index]
    assert np.all(shown == 750_000_000)


def test_same_seed_is_byte_identical_and_another_seed_differs(tmp_path, test_log):
    config = {"predictor": "delayed", "ik": False}
    paths = [tmp_path / f"{name}.mcap" for name in ("a", "b", "c")]
    replay_log(test_log, paths[0], None, ReplayConfig(**config, seed=1))
    replay_log(test_log, paths[1], None, ReplayConfig(**config, seed=1))
    replay_log(test_log, paths[2], None, ReplayConfig(**config, seed=2))
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert paths[0].read_bytes() != paths[2].read_bytes()


def test_trace_driven_replay_reuses_recorded_delays(tmp_path, test_log):
    trace = tmp_path / "robot.mcap"
    delays = (300 + 40 * np.sin(np.arange(400) / 7.0)).astype(np.int64) * 1_000_000
    with LogWriter(trace) as writer:
        for seq, delay in enumerate(delays.tolist()):
            send = seq * 10_000_000
            writer.write_packet(tp.RECEIVED_PACKETS, seq, send, send + delay, ("x",), [0.0])
    with pytest.warns(TraceWarning, match="lost"):  # the log's packets beyond the trace
        result, _ = replay_log(test_log, None, None, ReplayConfig(
            predictor="delayed", ik=False, delays_from=str(trace)))
    measured = result.deliveries.delay_ns[np.argsort(result.deliveries.index)]
    assert np.array_equal(measured[:400], delays)
    assert result.deliveries.n_lost == len(result.ideal.stamps_ns) - 400


def test_no_ik_robot_achieves_the_reference(tmp_path, test_log):
    result, _ = replay_log(test_log, None, None, ReplayConfig(predictor="delayed", ik=False))
    assert np.array_equal(result.ticks.achieved, result.ticks.reference)
    assert result.ticks.joint_positions is None


def test_ik_keeps_the_feet_and_tracks_the_hands(compensated):
    _, result, _ = compensated
    ticks = result.ticks
    for sole in ("l_sole", "r_sole"):
        xyz = ticks.frames[sole][0]
        assert np.abs(xyz - xyz[0]).max() < 1e-3
    hands = [REFERENCE_CHANNELS.index(c) for c in HAND_CHANNELS]
    error = ticks.achieved[:, hands] - ticks.reference[:, hands]
    assert np.sqrt(np.mean(error**2)) < 0.01


@pytest.mark.parametrize("options, message", [
    ({"backward_delay_s": -0.1}, "backward delay"),
    ({"jitter_buffer_s": -1.0}, "jitter buffer"),
    ({"predictor": "crystal-ball"}, "unknown predictor"),
    ({"tick_rate_hz": 0.0}, "rates must be positive"),
])
def test_impossible_options(options, message):
    with pytest.raises(ConfigError, match=message):
        ReplayConfig(**options)


def test_bad_delay_model_spec(test_log):
    with pytest.raises(ConfigError):
        replay_log(test_log, None, None, ReplayConfig(predictor="delayed", ik=False,
                                                      forward_delay="normal:mean=-1,std=x"))


def _operator_log(path, values, stamps=None, names=REFERENCE_CHANNELS):
    stamps = np.arange(len(values)) * 10_000_000 if stamps is None else stamps
    with LogWriter(path) as writer:
        for stamp, row in zip(stamps, values, strict=True):
            writer.write_reference(tp.OPERATOR_REFERENCE, int(stamp), names, row)
    return path


def test_bad_operator_streams(tmp_path):
    base = np.tile(np.linspace(0, 1, len(REFERENCE_CHANNELS)), (50, 1))
    nan = base.copy()
    nan[10, 3] = np.nan
    cases = {
        "nan": _operator_log(tmp_path / "nan.mcap", nan),
        "backwards": _operator_log(tmp_path / "back.mcap", base,
                                   np.r_[np.arange(25), np.arange(25)] * 10_000_000),
        "one": _operator_log(tmp_path / "one.mcap", base[:1]),
    }
    for name, path in cases.items():
        with pytest.raises(LogFormatError):
            replay_log(path, None, None, ReplayConfig(predictor="delayed", ik=False))
        assert name


def test_model_channels_must_be_in_the_log(tmp_path, sample_model):
    log = _operator_log(tmp_path / "few.mcap", np.zeros((50, 2)), names=("a", "b"))
    result = CliRunner().invoke(cli, ["replay", str(log), "--model", str(sample_model),
                                      "--out", str(tmp_path / "o.mcap")])
    assert result.exit_code == 2 and "channels" in result.output
    assert not (tmp_path / "o.mcap").exists()


def test_short_log_and_long_delays_do_not_crash(tmp_path, sample_model, test_log):
    reader = LogReader(test_log).columns(tp.OPERATOR_REFERENCE)
    short = _operator_log(tmp_path / "short.mcap", reader.values[:40])
    _, summary = replay_log(short, None, sample_model, ReplayConfig())
    assert summary["ticks"] > 40
    _, far = replay_log(test_log, None, sample_model,
                        ReplayConfig(forward_delay="constant:3.0", backward_delay_s=3.0))
    assert all(np.isfinite(v) for v in far["feedback_rms"].values())


def test_cli_replay_and_json(tmp_path, test_log):
    out = tmp_path / "cli.mcap"
    result = CliRunner().invoke(cli, ["replay", str(test_log), "--predictor", "delayed",
                                      "--no-ik", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.output
    assert out.exists() and '"feedback_rms"' in result.output
    missing = CliRunner().invoke(cli, ["replay", str(test_log), "--out", str(out)])
    assert missing.exit_code == 2 and "--model" in missing.output


def test_a_cached_settle_is_the_settle_itself(test_log):
    from teleoplog.replay import robot_side
    from teleoplog.replay.stream import read_operator_stream

    stream = read_operator_stream(test_log)
    first, model = stream.values[0], ReplayConfig().robot_model
    robot_side._SETTLED.clear()
    uncached = robot_side.KinematicRobot(stream.channels, model)
    settled_q, settled_tick = uncached._settle(first)
    uncached.ik.reset(settled_q)
    cached = robot_side.KinematicRobot(stream.channels, model)
    cached.reset(first)          # fills the cache
    hit = robot_side.KinematicRobot(stream.channels, model)
    tick = hit.reset(first)      # served from it
    assert len(robot_side._SETTLED) == 1
    assert np.array_equal(hit.ik.q, uncached.ik.q)
    assert np.array_equal(tick.achieved, settled_tick.achieved)
    assert np.array_equal(tick.joint_positions, settled_tick.joint_positions)
    tick.achieved[:] = np.nan    # a caller's change does not reach the cache
    assert np.isfinite(hit.reset(first).achieved).all()
    a, b = uncached.step(stream.values[1], 0.01), hit.step(stream.values[1], 0.01)
    assert np.array_equal(a.achieved, b.achieved)
    reordered = robot_side.KinematicRobot(stream.channels[::-1], model)
    reordered.reset(first[::-1])
    assert len(robot_side._SETTLED) == 2


def test_robot_sides_share_the_model_but_not_its_workspace():
    from teleoplog.replay.robot_side import KinematicRobot

    model = ReplayConfig().robot_model
    a, b = KinematicRobot(REFERENCE_CHANNELS, model), KinematicRobot(REFERENCE_CHANNELS, model)
    assert a.robot.model is b.robot.model
    assert a.robot.data is not b.robot.data


def test_the_non_delayed_trajectory_runs_on_the_tick_grid_holding_each_sample(test_log):
    from teleoplog.replay.robot_side import ReferenceRobot
    from teleoplog.replay.stream import OperatorStream, read_operator_stream
    from teleoplog.replay.undelayed import undelayed_trajectory

    stream = read_operator_stream(test_log)
    half = OperatorStream(stream.stamps_ns[::2], stream.values[::2], stream.channels)  # 50 Hz
    stamps, achieved = undelayed_trajectory(half, ReferenceRobot(half.channels), 10_000_000)
    assert np.array_equal(np.diff(stamps), np.full(len(stamps) - 1, 10_000_000))
    assert stamps[0] == half.stamps_ns[0] and stamps[-1] == half.stamps_ns[-1]
    assert np.array_equal(achieved[0::2], half.values)
    assert np.array_equal(achieved[1::2], half.values[:-1])  # held until the next sample


def test_the_non_delayed_trajectory_is_computed_once_per_stream_and_robot(test_log):
    from teleoplog.replay import undelayed
    from teleoplog.replay.robot_side import ReferenceRobot
    from teleoplog.replay.stream import OperatorStream, read_operator_stream

    stream = read_operator_stream(test_log)
    made = []

    def make_robot():
        made.append(1)
        return ReferenceRobot(stream.channels)

    undelayed.clear_cache()
    first = undelayed.cached_undelayed_trajectory(stream, ("reference",), make_robot)
    first[1][:] = np.nan  # the caller's copy: the cached trajectory is untouched
    again = undelayed.cached_undelayed_trajectory(stream, ("reference",), make_robot)
    assert len(made) == 1
    direct = undelayed.undelayed_trajectory(stream, ReferenceRobot(stream.channels))
    assert np.array_equal(again[0], direct[0]) and np.array_equal(again[1], direct[1])
    # Another robot side, another tick, or other content is another trajectory.
    undelayed.cached_undelayed_trajectory(stream, ("other",), make_robot)
    undelayed.cached_undelayed_trajectory(stream, ("reference",), make_robot, 20_000_000)
    moved = OperatorStream(stream.stamps_ns, stream.values + 1e-9, stream.channels)
    undelayed.cached_undelayed_trajectory(moved, ("reference",), make_robot)
    assert len(made) == 4
    undelayed.clear_cache()
    undelayed.cached_undelayed_trajectory(stream, ("reference",), make_robot)
    assert len(made) == 5


def test_the_non_delayed_pass_can_be_skipped(tmp_path, compensated, test_log):
    _, with_pass, summary = compensated
    out = tmp_path / "no_pass.mcap"
    result = CliRunner().invoke(cli, ["replay", str(test_log), "--predictor", "delayed",
                                      "--seed", "3", "--no-undelayed-pass", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "against the operator's stream" in result.output
    assert tp.ROBOT_UNDELAYED not in LogReader(out).topics()
    assert tp.ROBOT_ACHIEVED in LogReader(out).topics()
    skipped, without = replay_log(test_log, None, None,
                                  ReplayConfig(seed=3, predictor="delayed", undelayed_pass=False))
    assert skipped.undelayed is None and without["feedback_reference"] == "operator"
    assert without["feedback_rms"] == without["feedback_rms_vs_operator"]
    assert summary["feedback_reference"] == "undelayed"
    assert with_pass.undelayed is not None


def test_a_model_file_is_read_once_per_version(tmp_path, sample_model):
    import shutil

    from teleoplog.replay.api import load_model

    copy = tmp_path / "model.npz"
    shutil.copy(sample_model, copy)
    first = load_model(copy, "promp")
    assert load_model(copy, "promp") is first
    assert not first.tasks[0].weight_mean.flags.writeable  # shared: read-only
    shutil.copy(sample_model, tmp_path / "other.npz")
    (tmp_path / "other.npz").replace(copy)  # a new version of the file (another inode)
    assert load_model(copy, "promp") is not first
    with pytest.raises(ModelError, match="not found"):
        load_model(tmp_path / "missing.npz", "promp")


def test_reference_lowpass_filters_what_the_robot_side_gets(test_log):
    """--reference-lowpass: the robot side achieves the first-order low-pass of the
    controller's references (y_k = y_(k-1) + a (r_k - y_(k-1)), a = dt / (tau + dt))."""
    tau, dt = 0.1, 0.01
    result, _ = replay_log(test_log, None, None, ReplayConfig(
        predictor="delayed", ik=False, reference_lowpass_s=tau))
    reference, achieved = result.ticks.reference, result.ticks.achieved
    expected = np.empty_like(reference)
    filtered = result.ideal.values[0].copy()  # the robot side starts on the first sample
    for k, row in enumerate(reference):
        filtered = filtered + dt / (tau + dt) * (row - filtered)
        expected[k] = filtered
    np.testing.assert_allclose(achieved, expected, rtol=0, atol=1e-12)
    assert np.abs(achieved - reference).max() > 1e-3  # it does filter
    unfiltered, _ = replay_log(test_log, None, None, ReplayConfig(
        predictor="delayed", ik=False, reference_lowpass_s=0.0))
    np.testing.assert_array_equal(unfiltered.ticks.achieved, unfiltered.ticks.reference)


def test_the_non_delayed_pass_goes_through_the_same_lowpass(test_log):
    """Table S2's non-delayed trajectory is the same robot side without the network: with
    --reference-lowpass its references are low-passed too (and cached apart)."""
    plain, _ = replay_log(test_log, None, None, ReplayConfig(predictor="delayed",
                                                             reference_lowpass_s=0.0))
    smooth, _ = replay_log(test_log, None, None, ReplayConfig(predictor="delayed"))
    assert plain.undelayed is not None and smooth.undelayed is not None
    lag = np.abs(smooth.undelayed - plain.undelayed).max(axis=0)
    assert lag.max() > 1e-3  # the filtered robot lags the unfiltered one
