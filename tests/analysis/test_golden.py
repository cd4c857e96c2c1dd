"""Golden-log regression: the committed replays still come out the same."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from teleoplog.analysis.golden import GoldenManifest, check_goldens
from teleoplog_cli.main import cli

GOLDEN = Path(__file__).resolve().parents[2] / "sample_logs" / "golden" / "manifest.json"


LAYOUT_OF_ISSUE_17 = re.compile(
    r"topic \S+: type teleoplog_msgs/msg/ReferenceVector vs sensor_msgs/msg/JointState"
    r"|topic (/robot_description|/tf_static|/markers/tf) missing from A"
    r"|topic /tf transforms: channel names differ")
"""What the log layout of issue #17 changes in a golden written before it."""


@pytest.mark.xfail(strict=True, reason="the goldens predate the log layout of issue #17 "
                   "(standard types, /tf link tree, /tf_static, /robot_description, "
                   "/markers/tf); regenerate them with `teleoplog golden update` and drop "
                   "this mark")
def test_committed_goldens_match_a_fresh_replay():
    reports = check_goldens(GOLDEN)
    assert len(reports) == len(GoldenManifest.load(GOLDEN).cases) >= 3
    failing = [r.format() for r in reports if not r.ok]
    assert not failing, "\n".join(failing)


def test_goldens_differ_from_a_fresh_replay_by_the_layout_only():
    """Every value within tolerance (named vectors compared across their old and new
    types); the only structural differences are the new layout's."""
    reports = check_goldens(GOLDEN)
    assert len(reports) >= 3
    for report in reports:
        assert all(c.ok for c in report.channels), report.format()
        assert any(c.topic == "/operator/feedback" for c in report.channels)
        unexpected = [s for s in report.structure if not LAYOUT_OF_ISSUE_17.fullmatch(s)]
        assert not unexpected, report.format()


def _copy_with(tmp_path: Path, change_case) -> Path:
    manifest = json.loads(GOLDEN.read_text())
    folder = tmp_path / "golden"
    folder.mkdir()
    for case in manifest["cases"]:
        case["input"] = str((GOLDEN.parent / case["input"]).resolve())
        shutil.copy(GOLDEN.parent / f"{case['name']}.mcap", folder)
    manifest["model"]["train"] = [str((GOLDEN.parent / p).resolve())
                                  for p in manifest["model"]["train"]]
    manifest["cases"] = [c for c in manifest["cases"] if c["name"] == "pick_delayed_noik"]
    change_case(manifest["cases"][0])
    path = folder / "manifest.json"
    path.write_text(json.dumps(manifest))
    return path


def test_a_behaviour_change_fails_the_check(tmp_path):
    def other_delays(case):
        case["config"]["seed"] = 99

    manifest = _copy_with(tmp_path, other_delays)
    result = CliRunner().invoke(cli, ["golden", "check", str(manifest)])
    assert result.exit_code == 1 and "FAIL" in result.output


def test_a_structure_change_fails_the_check(tmp_path):
    def with_ik(case):
        case["config"]["ik"] = True  # adds joint states, TF and status topics

    manifest = _copy_with(tmp_path, with_ik)
    reports = check_goldens(manifest)
    assert any("missing" in s for r in reports for s in r.structure)


def test_bad_manifests_are_one_line_errors(tmp_path):
    bad = tmp_path / "manifest.json"
    bad.write_text("{not json")
    for path in (bad, tmp_path / "absent.json"):
        result = CliRunner().invoke(cli, ["golden", "check", str(path)])
        assert result.exit_code == 2 and "Traceback" not in result.output
