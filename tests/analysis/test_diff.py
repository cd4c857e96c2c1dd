"""`teleoplog diff`: structure checks, tolerances, exit codes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.analysis.diff import ToleranceRules, diff_logs
from teleoplog.errors import ConfigError
from teleoplog.log import LogWriter
from teleoplog_cli.main import cli

NAMES = ("a", "b")


def _log(path, offset=0.0, count=50, names=NAMES, extra_topic=False, undefined=()):
    """A log of two channels on /x; channel a is NaN at the rows ``undefined``."""
    with LogWriter(path) as writer:
        for i in range(count):
            values = np.array([np.sin(i / 10), np.cos(i / 10)]) + offset
            if i in undefined:
                values[0] = np.nan
            writer.write_reference("/x", i * 10_000_000, names, values)
            if extra_topic:
                writer.write_reference("/y", i * 10_000_000, names, values)
    return path


def test_identical_logs_are_the_same(tmp_path):
    a, b = _log(tmp_path / "a.mcap"), _log(tmp_path / "b.mcap")
    report = diff_logs(a, b)
    assert report.ok and len(report.channels) == 2


def test_value_change_beyond_tolerance_fails_and_within_passes(tmp_path):
    a, b = _log(tmp_path / "a.mcap"), _log(tmp_path / "b.mcap", offset=1e-4)
    assert not diff_logs(a, b).ok
    assert diff_logs(a, b, tolerances=ToleranceRules.parse(["1e-3"])).ok
    per_channel = ToleranceRules.parse(["1e-3", "/x:b=1e-6"])
    report = diff_logs(a, b, tolerances=per_channel)
    assert [c.channel for c in report.channels if not c.ok] == ["b"]
    assert diff_logs(a, b, tolerances=ToleranceRules.parse(["0"], rtol=1e-3)).ok


@pytest.mark.parametrize("change", ["count", "names", "topic"])
def test_structure_changes_fail(tmp_path, change):
    a = _log(tmp_path / "a.mcap")
    b = {"count": lambda p: _log(p, count=49),
         "names": lambda p: _log(p, names=("a", "c")),
         "topic": lambda p: _log(p, extra_topic=True)}[change](tmp_path / "b.mcap")
    report = diff_logs(a, b, tolerances=ToleranceRules.parse(["1"]))
    assert report.structure and not report.ok


def test_bad_tolerance_is_a_config_error():
    with pytest.raises(ConfigError):
        ToleranceRules.parse(["x=abc"])
    with pytest.raises(ConfigError):
        ToleranceRules.parse(["-1"])


def test_cli_exit_codes(tmp_path):
    a, b = _log(tmp_path / "a.mcap"), _log(tmp_path / "b.mcap", offset=0.5)
    runner = CliRunner()
    assert runner.invoke(cli, ["diff", str(a), str(a)]).exit_code == 0
    different = runner.invoke(cli, ["diff", str(a), str(b), "--json"])
    assert different.exit_code == 1
    assert json.loads(different.output)["ok"] is False
    missing = runner.invoke(cli, ["diff", str(a), str(tmp_path / "none.mcap")])
    assert missing.exit_code == 2 and "Traceback" not in missing.output
    not_mcap = tmp_path / "text.mcap"
    not_mcap.write_text("hello")
    result = runner.invoke(cli, ["diff", str(a), str(not_mcap)])
    assert result.exit_code == 2 and "not an MCAP file" in result.output


def test_a_value_undefined_in_one_log_only_is_counted_and_json_stays_strict(tmp_path):
    """NaN on one side is a difference of its own (counted, not an infinite RMS); a NaN
    at the same row in both logs is the same; --json output is strict JSON."""
    a = _log(tmp_path / "a.mcap", undefined=range(5))
    b = _log(tmp_path / "b.mcap", offset=1e-4, undefined=range(3))
    report = diff_logs(a, b, tolerances=ToleranceRules.parse(["1e-3"]))
    by_channel = {c.channel: c for c in report.channels}
    assert by_channel["a"].one_sided == 2 and not by_channel["a"].ok
    assert 0 < by_channel["a"].max <= 1.0001e-4 and by_channel["b"].ok
    assert "NaN in only one log at 2 rows" in report.format()
    assert diff_logs(a, a).ok
    result = CliRunner().invoke(cli, ["diff", str(a), str(b), "--json"])
    assert result.exit_code == 1
    document = json.loads(result.output, parse_constant=lambda name: pytest.fail(name))
    assert {c["channel"]: c["one_sided"] for c in document["channels"]} == {"a": 2, "b": 0}


def test_strict_json_turns_non_finite_floats_into_null():
    from teleoplog import strict_json

    text = strict_json.dumps({"x": [np.float64("inf"), 1.5, (float("nan"),)], "n": 3})
    assert json.loads(text) == {"x": [None, 1.5, [None]], "n": 3}


def test_an_old_layout_and_a_new_layout_replay_compare_by_value(tmp_path):
    """The same replay written by main (ReferenceVector) and now (JointState): the named
    vectors are compared value by value, the type change is reported as structure."""
    from teleoplog.analysis.diff import diff_logs
    from teleoplog.data.demo_logs import write_demonstration
    from teleoplog.data.synth import dataset_specs, synthesize
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    root = Path(__file__).resolve().parents[2]
    old = root / "tests" / "data" / "old_format" / "replay_noik.mcap"
    new = tmp_path / "new.mcap"
    # The fixture replays test/pick_low/1 as the sample logs were then: the tidy generator.
    spec = next(s for s in dataset_specs("multiple-tasks")
                if (s.split, s.task, s.repetition) == ("test", "pick_low", 1))
    source = write_demonstration(tmp_path / "pick_low_1.mcap",
                                 synthesize(spec, 0, variability="tidy"), 0, "tidy")
    replay_log(source, new, None, ReplayConfig(predictor="delayed", ik=False, seed=1))
    report = diff_logs(old, new)
    compared = {c.topic for c in report.channels}
    assert {"/operator/reference", "/operator/feedback", "/controller/reference"} <= compared
    assert all(c.ok for c in report.channels), report.format()
    assert any("ReferenceVector vs sensor_msgs/msg/JointState" in s for s in report.structure)
