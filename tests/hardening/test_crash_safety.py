"""Crash safety: outputs appear whole or not at all; a killed recorder keeps its flushed data.

Real subprocess recorders (`python -m teleoplog_cli record udp`) on 127.0.0.1, real
senders (raw sockets, the teleoplog streamer), bounded in time: every wait has a timeout.
"""

from __future__ import annotations

import signal
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from benchmarks.bench_recorder import NAMES, RecorderProcess, kill_mid_stream
from teleoplog.files.atomic import leftover_partials
from teleoplog.log import LogReader
from teleoplog.log.topics import OPERATOR_REFERENCE, RECEIVED_PACKETS
from teleoplog.net.logs import read_packets
from teleoplog.net.streamer import stream_log
from teleoplog.promp.model import ProMPModel
from teleoplog_cli.main import cli
from tests.hardening.inputs import (
    SAMPLES,
    run_cli,
    split_stderr,
    write_reference_log,
    write_segment_csv,
)

FLUSH_S = 0.2


def _operator(n: int) -> tuple[np.ndarray, np.ndarray]:
    stamps = np.arange(n, dtype=np.int64) * 10_000_000
    return stamps, np.outer(np.arange(n), np.ones(len(NAMES))) * 1e-3


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_sigint_and_sigterm_finish_the_file(tmp_path, signum):
    out = tmp_path / "received.mcap"
    recorder = RecorderProcess(out, FLUSH_S)
    try:
        stamps, values = _operator(120)
        report = stream_log(stamps, values, NAMES, recorder.address, speed=10.0)
        recorder.drain()
        stdout, stderr = recorder.stop(signum)
    finally:
        if recorder.process.poll() is None:
            recorder.process.kill()
    assert recorder.process.returncode == 0, stderr
    assert stderr.strip() == "", stderr  # after the "listening" line: nothing
    assert out.exists() and not leftover_partials(out)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a finished file reads without any warning
        reader = LogReader(out)
    assert not reader.recovered
    assert reader.metadata_value("recorder", "recorded") == report.sent == 120
    assert read_packets(out).seq.tolist() == list(range(120))
    assert f"recorded {report.sent} packets" in stdout


def test_sigkill_loses_nothing_flushed_and_the_partial_file_reads(tmp_path):
    """Killed after a quiet flush interval: every packet received is in the .partial file."""
    out = tmp_path / "killed.mcap"
    report = kill_mid_stream(out, FLUSH_S, kill_after_s=0.6, rate_hz=200.0,
                             quiet_s=3 * FLUSH_S)
    assert not report.final_file_exists and report.partial_file_exists
    assert report.sent_before_kill > 50
    assert report.recovered == report.sent_before_kill and report.seqs_are_a_prefix
    (partial,) = leftover_partials(out)
    done = run_cli("info", partial)
    assert done.returncode == 0, done.stderr
    parts = split_stderr(done.stderr)
    assert not parts.errors and len(parts.warnings) == 1, done.stderr
    assert "was not finished" in parts.warnings[0]
    assert f"recovered {report.recovered} messages" in parts.warnings[0]
    assert "NOT FINISHED" in done.stdout


def test_sigkill_mid_stream_loses_only_a_tail(tmp_path):
    """Killed while packets arrive: what is recovered is a prefix (the last chunk is lost)."""
    out = tmp_path / "killed.mcap"
    report = kill_mid_stream(out, FLUSH_S, kill_after_s=0.9, rate_hz=200.0)
    assert not report.final_file_exists
    assert report.seqs_are_a_prefix
    assert 0 < report.recovered <= report.sent_before_kill


# -- every output appears whole, under its final name, or not at all -------------------------
class OutputWatcher:
    """Polls a folder while a command runs; records every size each final-named file had.

    Temporary names (``*.partial``, ``*.tmp``, ``.name.*``) are ignored: a file under its
    final name must never change once it has appeared.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.sizes: dict[Path, set[int]] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._poll, daemon=True)

    def _poll(self) -> None:
        while not self._stop.is_set():
            for path in list(self.folder.rglob("*")):
                if path.name.endswith((".partial", ".tmp")) or path.name.startswith("."):
                    continue
                try:
                    if path.is_file():
                        self.sizes.setdefault(path, set()).add(path.stat().st_size)
                except FileNotFoundError:
                    pass
            time.sleep(0.001)

    def __enter__(self) -> OutputWatcher:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(timeout=5)

    def changed_after_appearing(self) -> dict[str, set[int]]:
        return {str(p): s for p, s in self.sizes.items() if len(s) > 1}


@pytest.fixture(scope="module")
def sources(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("atomic_sources")
    csv = write_segment_csv(root / "xsens" / "p1.csv")
    dataset = root / "andy"
    from teleoplog.data.importers.andydata import export_andydata

    export_andydata(SAMPLES / "train" / "pick_low", dataset, dataset="multiple-tasks")
    columns = LogReader(SAMPLES / "test" / "pick_low" / "0.mcap").columns(OPERATOR_REFERENCE)
    logs = root / "logs"
    for i in range(2):  # 3 s each: enough for the writers to write several chunks
        write_reference_log(logs / f"{i}.mcap", columns.stamps_ns[:300], columns.values[:300])
    return {"csv": csv, "dataset": dataset, "logs": logs}


def _commands(out: Path, sources: dict[str, Path], models: dict[str, Path]):
    model = models["good"]
    human = out / "human" / "train" / "p" / "0.mcap"
    reference = out / "reference.mcap"
    tracked = out / "tracked.mcap"
    return [
        ("record synth", ["record", "synth", "--dataset", "goals", "--out", out / "synth"]),
        ("import andydata", ["import", "andydata", sources["dataset"], "--out", out / "andy"]),
        ("import xsens", ["import", "xsens", sources["csv"], "--out", out / "human",
                          "--task", "p"]),
        ("import rosbag", ["import", "rosbag", human, "--out", out / "bag"]),
        ("train", ["train", SAMPLES / "train" / "pick_low", SAMPLES / "train" / "place_table",
                   "--out", out / "model.npz", "--onset-speed", "0.02"]),
        ("replay", ["replay", sources["logs"] / "0.mcap", "--model", model, "--no-ik",
                    "--out", out / "replay.mcap"]),
        ("batch replay", ["batch", "replay", sources["logs"], "--out", out / "batch",
                          "--model", model, "--no-ik"]),
        ("retarget", ["retarget", human, "--out", reference]),
        ("track", ["track", reference, "--out", tracked, "--settle-ticks", "10"]),
        ("simulate", ["simulate", tracked, "--out", out / "simulated.mcap", "--no-cameras"]),
    ]


def test_every_output_appears_whole_under_its_final_name(tmp_path, sources, models):
    out = tmp_path / "outputs"
    out.mkdir()
    for name, args in _commands(out, sources, models):
        with OutputWatcher(out) as watcher:
            result = CliRunner().invoke(cli, [str(a) for a in args])
        assert result.exit_code == 0, (name, result.output, result.exception)
        assert not watcher.changed_after_appearing(), name
        assert not list(out.rglob("*.partial")), name
    finals = [p for p in out.rglob("*") if p.is_file()]
    logs = [p for p in finals if p.suffix == ".mcap"]
    assert len(logs) > 20
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every final file is finished: no recovery warning
        for path in logs:
            LogReader(path)
    ProMPModel.load(out / "model.npz")


def test_record_udp_output_appears_only_when_finished(tmp_path):
    out = tmp_path / "rec" / "received.mcap"
    out.parent.mkdir()
    with OutputWatcher(out.parent) as watcher:
        recorder = RecorderProcess(out, FLUSH_S)
        try:
            stamps, values = _operator(60)
            stream_log(stamps, values, NAMES, recorder.address, speed=10.0)
            time.sleep(2 * FLUSH_S)  # flushed chunks are in the .partial file, not under out
            assert not out.exists()
            recorder.drain()
            recorder.stop(signal.SIGINT)
        finally:
            if recorder.process.poll() is None:
                recorder.process.kill()
    assert out.exists() and not watcher.changed_after_appearing()
    assert LogReader(out).topics()[RECEIVED_PACKETS].count == 60

