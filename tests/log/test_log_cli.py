"""`teleoplog info` and `teleoplog record synth` from the command line."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from mcap.reader import make_reader

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.demo_logs import write_dataset
from teleoplog.log import LogReader, LogWriter
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.timebase import TICK_NS
from teleoplog_cli.main import cli

ROOT = Path(__file__).resolve().parents[2]


def _run(*args: str):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _assert_one_line_error(result) -> None:
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("teleoplog: error: "), result.stderr
    assert "Traceback" not in result.output


@pytest.fixture(scope="module")
def goals(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("goals")
    write_dataset("goals", out, seed=0)
    return out


def test_info_text(goals: Path) -> None:
    log = goals / "train" / "reach_bottle_table" / "0.mcap"
    result = _run("info", log)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    count = LogReader(log).topics()[OPERATOR_REFERENCE].count
    assert lines[0].startswith(f"{log}  (") and lines[0].endswith(" s)")
    assert lines[1].split() == [OPERATOR_REFERENCE, "sensor_msgs/msg/JointState",
                                str(count), "100.0", "Hz"]
    assert lines[2].split() == ["dataset=goals", "task=reach_bottle_table", "split=train",
                                "repetition=0"]
    assert lines[3] == "  made by: teleoplog 0.1.0 record synth, seed 0"


def test_info_text_shows_a_replay_outputs_provenance_and_configuration() -> None:
    log = ROOT / "sample_logs" / "golden" / "bottle_promp_ik.mcap"
    result = _run("info", log)
    assert result.exit_code == 0, result.output
    text = result.stdout
    made_by = LogReader(log).metadata_value("provenance", "config")
    assert "  made by: teleoplog " in text and " replay, seed 0" in text
    assert "  inputs: " in text and "5.mcap (" in text
    assert f"forward_delay={made_by['forward_delay']}" in text and "ik=True" in text
    assert "  replay: " in text and " ticks, task " in text and ", modes: " in text


def test_info_json(goals: Path) -> None:
    log = goals / "test" / "reach_bottle_table" / "3.mcap"
    result = _run("info", "--json", log)
    assert result.exit_code == 0, result.output
    [summary] = json.loads(result.stdout)
    assert {"path", "topics", "duration_s", "metadata"} <= set(summary)
    assert summary["path"] == str(log)
    reader = LogReader(log)
    stamps = reader.columns(OPERATOR_REFERENCE).stamps_ns
    assert summary["topics"] == {OPERATOR_REFERENCE: {
        "type": "sensor_msgs/msg/JointState", "count": len(stamps), "rate_hz": 100.0}}
    assert summary["duration_s"] == pytest.approx((stamps[-1] - stamps[0]) / 1e9)
    demo = summary["metadata"]["demonstration"]
    assert (demo["dataset"], demo["split"], demo["repetition"]) == ("goals", "test", 3)
    assert summary["metadata"]["provenance"]["command"] == "record synth"
    assert summary["complete"] is True


def test_info_on_a_folder_summarises_every_log(goals: Path) -> None:
    result = _run("info", "--json", goals)
    assert result.exit_code == 0
    summaries = json.loads(result.stdout)
    assert len(summaries) == 17
    assert [s["path"] for s in summaries] == sorted(s["path"] for s in summaries)
    text = _run("info", goals / "train").stdout
    assert text.splitlines()[-1].startswith("7 logs, ")


@pytest.mark.parametrize("bad", ["missing", "not-mcap", "cut-in-header", "empty-folder"])
def test_info_bad_inputs_exit_2_with_one_line(tmp_path: Path, goals: Path, bad: str) -> None:
    target = tmp_path / "input.mcap"
    if bad == "not-mcap":
        target.write_text("this is not a log\n")
    elif bad == "cut-in-header":
        target.write_bytes((goals / "train" / "reach_bottle_table" / "0.mcap").read_bytes()[:12])
    elif bad == "empty-folder":
        target = tmp_path / "empty"
        target.mkdir()
    _assert_one_line_error(_run("info", target))


def _unfinished_log(tmp_path: Path) -> Path:
    path = tmp_path / "unfinished.mcap"
    with LogWriter(path, chunk_size=1024) as writer:
        for i in range(300):
            writer.write_reference(OPERATOR_REFERENCE, i * TICK_NS, REFERENCE_CHANNELS,
                                   np.full(len(REFERENCE_CHANNELS), float(i)))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return path


def test_info_on_an_unfinished_log_warns_in_one_line(tmp_path: Path) -> None:
    """A real process: the CLI's own warning hook prints the warning, exit code 0."""
    path = _unfinished_log(tmp_path)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "cli"),
                                         env.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, "-m", "teleoplog_cli", "info", str(path)],
                          capture_output=True, text=True, env=env, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    warning_lines = done.stderr.strip().splitlines()
    assert len(warning_lines) == 1, done.stderr
    assert warning_lines[0].startswith("teleoplog: warning: unfinished.mcap was not finished")
    assert "recovered" in warning_lines[0]
    assert "NOT FINISHED" in done.stdout.splitlines()[0]


def test_record_synth_multiple_tasks(tmp_path: Path) -> None:
    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        result = _run("record", "synth", "--dataset", "multiple-tasks", "--out", out, "--seed", 5)
        assert result.exit_code == 0, result.output
    logs = sorted(p.relative_to(first) for p in first.rglob("*.mcap"))
    assert len(logs) == 95
    assert sum(p.parts[0] == "train" for p in logs) == 54
    assert sum(p.parts[0] == "test" for p in logs) == 41
    assert result.stdout.strip().endswith(f"wrote 95 logs (54 train, 41 test) to {second}")
    assert logs == sorted(p.relative_to(second) for p in second.rglob("*.mcap"))
    for log in logs:
        assert (first / log).read_bytes() == (second / log).read_bytes(), log
    with open(first / logs[0], "rb") as stream:
        assert make_reader(stream).get_summary().statistics.message_count > 100


def test_record_synth_other_seed_other_logs(tmp_path: Path, goals: Path) -> None:
    result = _run("record", "synth", "--dataset", "goals", "--out", tmp_path, "--seed", 1)
    assert result.exit_code == 0, result.output
    logs = sorted(p.relative_to(goals) for p in goals.rglob("*.mcap"))
    assert logs == sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*.mcap"))
    for log in logs:
        ours, theirs = LogReader(tmp_path / log), LogReader(goals / log)
        assert ours.metadata_value("demonstration", "seed") == 1
        assert (tmp_path / log).read_bytes() != (goals / log).read_bytes()
        a, b = ours.columns(OPERATOR_REFERENCE), theirs.columns(OPERATOR_REFERENCE)
        assert a.values.shape != b.values.shape or not np.array_equal(a.values, b.values)


def test_record_synth_unknown_dataset_is_a_usage_error(tmp_path: Path) -> None:
    result = _run("record", "synth", "--dataset", "nope", "--out", tmp_path)
    assert result.exit_code == 2
    assert not any(tmp_path.iterdir())


def test_info_columns_stay_aligned_with_long_topic_names(tmp_path: Path) -> None:
    path = tmp_path / "long.mcap"
    with LogWriter(path) as writer:
        for topic in ("/x", "/operator/camera/third_person/compressed_reference"):
            for i in range(3):
                writer.write_reference(topic, i * TICK_NS, ("a",), np.array([float(i)]))
    result = CliRunner().invoke(cli, ["info", str(path)])
    assert result.exit_code == 0, result.output
    rows = [line for line in result.output.splitlines() if line.startswith("  /")]
    assert len(rows) == 2
    assert len({row.index("sensor_msgs") for row in rows}) == 1  # the type column
