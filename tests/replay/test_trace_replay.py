"""Trace-driven replay (`--delays-from`): a robot-side log recorded over real UDP on loopback
is laid on the replayed log's packets by sequence number, with its losses; a trace of
another stream is refused; the CLI refuses --delays-from with --forward-delay."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.data.importers.received import import_received
from teleoplog.errors import ConfigError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import topics as tp
from teleoplog.net import ForwardChannel
from teleoplog.net.logs import read_packets
from teleoplog.net.recorder import UdpRecorder
from teleoplog.net.streamer import stream_log
from teleoplog.net.trace import TraceWarning
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog.replay.stream import read_operator_stream
from teleoplog_cli.main import cli

FAST = {"predictor": "delayed", "ik": False}
ROOT = Path(__file__).resolve().parents[2]
TEST_LOGS = ROOT / "sample_logs" / "multiple-tasks" / "test"


def record_over_udp(path, log, loss: str, seed: int, duplicate: str | None = None):
    """Stream ``log`` over loopback through a lossy channel into a recorder: a robot-side log."""
    stream = read_operator_stream(log)
    recorder = UdpRecorder(path)
    thread = threading.Thread(target=recorder.run, kwargs={"handle_signals": False}, daemon=True)
    thread.start()
    channel = ForwardChannel.from_specs("uniform:low=1ms,high=4ms", loss, duplicate)
    report = stream_log(stream.stamps_ns, stream.values, stream.channels, recorder.address,
                        channel=channel, rng=np.random.default_rng(seed), speed=20.0)
    deadline = time.monotonic() + 5.0
    while recorder.stats.recorded < report.sent and time.monotonic() < deadline:
        time.sleep(0.01)
    recorder.stop()
    thread.join(5.0)
    recorder.close()
    assert recorder.stats.recorded == report.sent
    return report


@pytest.fixture(scope="module")
def lossy_trace(tmp_path_factory, test_log):
    path = tmp_path_factory.mktemp("trace") / "robot.mcap"
    report = record_over_udp(path, test_log, "bernoulli:p=0.05", seed=7, duplicate="2%")
    assert report.dropped > 0 and report.duplicated > 0
    return path, report


def by_packet(deliveries):
    """The first delivery's delay of every delivered packet, as {packet: delay}."""
    first = {}
    for k, d, copy in zip(deliveries.index.tolist(), deliveries.delay_ns.tolist(),
                          deliveries.duplicate.tolist(), strict=True):
        if not copy:
            first[k] = d
    return first


def test_recorded_losses_are_replayed_and_delays_follow_sequence_numbers(lossy_trace,
                                                                         test_log):
    path, report = lossy_trace
    table = read_packets(path)
    n = len(read_operator_stream(test_log).stamps_ns)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)  # a lost tail packet is told, not here
        result, _ = replay_log(test_log, None, None, ReplayConfig(**FAST, delays_from=str(path)))
    deliveries = result.deliveries
    recorded = {}
    for seq, tau in zip(table.seq.tolist(), table.tau_f_ns.tolist(), strict=True):
        recorded[seq] = min(tau, recorded.get(seq, tau))
    assert by_packet(deliveries) == recorded            # packet k has seq k's delay
    np.testing.assert_array_equal(np.sort(deliveries.lost), np.sort(report.dropped_seq))
    assert deliveries.n_lost == n - len(recorded)
    # every recorded arrival, duplicates included, is an arrival of the replay
    replayed = sorted(zip(deliveries.index.tolist(), deliveries.delay_ns.tolist(), strict=True))
    assert replayed == sorted(zip(table.seq.tolist(), table.tau_f_ns.tolist(), strict=True))


def test_extra_synthetic_loss_combines_with_the_recorded_one(lossy_trace, test_log):
    path, report = lossy_trace
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)
        result, _ = replay_log(test_log, None, None, ReplayConfig(
            **FAST, delays_from=str(path), forward_loss="bernoulli:p=0.2"))
    lost = set(result.deliveries.lost.tolist())
    assert set(report.dropped_seq.tolist()) < lost     # recorded losses stay lost, and more


def test_trace_of_another_stream_is_refused(lossy_trace):
    path, _ = lossy_trace
    other = TEST_LOGS / "pick_low" / "0.mcap"    # longer: the seqs fit, the values do not
    with pytest.raises(ConfigError, match="another stream"):
        replay_log(other, None, None, ReplayConfig(**FAST, delays_from=str(path)))
    shorter = TEST_LOGS / "pick_mid" / "0.mcap"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)
        with pytest.raises(ConfigError, match="another stream"):
            replay_log(shorter, None, None, ReplayConfig(**FAST, delays_from=str(path)))


def test_log_whose_stream_is_longer_than_its_trace(tmp_path, test_log):
    stream = read_operator_stream(test_log)
    n, kept = len(stream.stamps_ns), 300
    trace = tmp_path / "short.mcap"
    with LogWriter(trace) as writer:
        for seq in range(kept):
            send = 1_000_000_000 + seq * 10_000_000
            writer.write_packet(tp.RECEIVED_PACKETS, seq, send, send + 50_000_000 + seq,
                                stream.channels, stream.values[seq])
    with pytest.warns(TraceWarning, match=f"{kept}-{n - 1} .* are lost"):
        result, _ = replay_log(test_log, None, None, ReplayConfig(**FAST, delays_from=str(trace)))
    np.testing.assert_array_equal(result.deliveries.lost, np.arange(kept, n))
    assert by_packet(result.deliveries) == {k: 50_000_000 + k for k in range(kept)}
    strict = f"trace:log={trace},exhausted=error"
    with pytest.raises(ConfigError, match="no record of packets"):
        replay_log(test_log, None, None, ReplayConfig(**FAST, forward_delay=strict))


def run_cli(*args):
    result = CliRunner().invoke(cli, [str(a) for a in args])
    return result.exit_code, result.stdout, result.stderr


def test_cli_delays_from_excludes_an_explicit_forward_delay(tmp_path, test_log):
    delays = tmp_path / "d.csv"
    delays.write_text("0.1\n0.2\n")
    out = tmp_path / "o.mcap"
    for command in (["replay", test_log, "--out", out],
                    ["batch", "replay", test_log, "--out", tmp_path / "batch"]):
        code, _, stderr = run_cli(*command, "--predictor", "delayed", "--no-ik",
                                  "--delays-from", delays, "--forward-delay", "constant:2")
        assert code == 2
        assert stderr.count("\n") == 1 and "exclude each other" in stderr
    assert not out.exists()


def test_cli_short_csv_warns_once_and_log_trace_records_its_source(tmp_path, test_log):
    """A real process: the CLI's own warning hook prints the warning in one line."""
    n = len(read_operator_stream(test_log).stamps_ns)
    delays = tmp_path / "d.csv"
    delays.write_text("".join(f"{0.05 + 0.001 * k}\n" for k in range(100)))
    out = tmp_path / "o.mcap"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "cli"),
                                         env.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, "-m", "teleoplog_cli", "replay", str(test_log),
                           "--out", str(out), "--predictor", "delayed", "--no-ik",
                           "--delays-from", str(delays), "--loss", "bernoulli:p=0.1"],
                          capture_output=True, text=True, env=env, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("teleoplog: warning: trace"), done.stderr
    assert f"100 delays for {n} packets" in lines[0]
    config = LogReader(out).metadata_value("provenance", "config")
    assert config["delays_from"] == str(delays) and config["forward_loss"] == "bernoulli:p=0.1"


def test_a_live_recording_imports_as_the_operator_stream_it_received(lossy_trace, test_log,
                                                                     tmp_path):
    """`import received`: one sample per packet that arrived (duplicates once), the
    operator's values at its send stamps, the losses as gaps; it then replays."""
    path, report = lossy_trace
    with pytest.warns(UserWarning, match="sent at 2000 Hz, not the 100 Hz"):  # 20x faster
        result = CliRunner().invoke(cli, ["import", "received", str(path), "--out",
                                          str(tmp_path), "--task", "pick"])
    assert result.exit_code == 0, result.output
    [imported] = sorted(tmp_path.rglob("*.mcap"))
    stream = read_operator_stream(imported)
    packets = read_packets(path)
    seqs = np.unique(packets.seq)
    original = read_operator_stream(test_log)
    np.testing.assert_array_equal(stream.values, original.values[seqs])
    assert stream.channels == original.channels
    assert np.all(np.diff(stream.stamps_ns) > 0)
    info = LogReader(imported).metadata()["demonstration"]
    assert int(info["lost"]) == report.dropped and int(info["duplicates"]) == report.duplicated
    assert int(info["samples"]) == len(original.stamps_ns) - report.dropped
    _, summary = replay_log(imported, None, None, ReplayConfig(**FAST))
    assert summary["packets"]["sent"] == len(seqs)


def test_importing_what_is_not_a_live_recording_is_one_error(tmp_path, test_log):
    result = CliRunner().invoke(cli, ["import", "received", str(test_log), "--out",
                                      str(tmp_path / "out")])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "no topic '/robot/received'" in result.output
    assert not (tmp_path / "out").exists()


def test_a_recording_of_two_streams_is_refused_not_merged(tmp_path):
    """A streamer restarted into one recording sends seq 0, 1, ... again with other stamps
    and values: those are not duplicates, and the import refuses the recording."""
    path = tmp_path / "two.mcap"
    with LogWriter(path) as writer:
        for start, offset in ((0, 0.0), (10_000_000_000, 1.0)):
            for seq in range(5):
                send = start + seq * 10_000_000
                writer.write_packet(tp.RECEIVED_PACKETS, seq, send, send + 5_000_000,
                                    ("x", "y"), [seq + offset, 0.0])
    result = CliRunner().invoke(cli, ["import", "received", str(path), "--out",
                                      str(tmp_path / "out")])
    assert result.exit_code == 2 and "holds more than one stream" in result.output
    assert not (tmp_path / "out").exists()


def test_a_trace_of_the_same_stream_that_does_not_line_up_says_why(lossy_trace, test_log,
                                                                   tmp_path):
    """The two ways a recording of this very stream fails the value check get a hint: the
    stream imported from it without its lost packets, and a recording that began late."""
    path, _ = lossy_trace
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the import's rate warning (streamed 20x faster)
        [imported] = import_received([path], tmp_path / "imported")
    with pytest.raises(ConfigError, match="imported without its lost packets"):
        replay_log(imported, None, None, ReplayConfig(**FAST, delays_from=str(path)))
    stream = read_operator_stream(test_log)
    late = tmp_path / "late.mcap"
    with LogWriter(late) as writer:
        for seq in range(253, len(stream.stamps_ns)):
            send = int(stream.stamps_ns[seq])
            writer.write_packet(tp.RECEIVED_PACKETS, seq, send, send + 300_000_000,
                                stream.channels, stream.values[seq])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        [started_late] = import_received([late], tmp_path / "late")
    with pytest.raises(ConfigError, match="starts at seq 253: give --forward-delay "
                                          "trace:log=.*,first_seq=253"):
        replay_log(started_late, None, None, ReplayConfig(**FAST, delays_from=str(late)))


def test_a_recording_of_one_packet_received_twice_is_refused(tmp_path):
    path = tmp_path / "one.mcap"
    with LogWriter(path) as writer:
        for _ in range(2):  # the same packet, duplicated by the network
            writer.write_packet(tp.RECEIVED_PACKETS, 0, 0, 5_000_000, ("x",), [1.0])
    result = CliRunner().invoke(cli, ["import", "received", str(path), "--out",
                                      str(tmp_path / "out")])
    assert result.exit_code == 2 and "1 distinct packets received" in result.output
