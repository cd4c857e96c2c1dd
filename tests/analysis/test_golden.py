"""Golden-log regression: the committed replays still come out the same."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

from click.testing import CliRunner

from teleoplog.analysis.golden import GoldenManifest, check_goldens
from teleoplog_cli.main import cli

GOLDEN = Path(__file__).resolve().parents[2] / "sample_logs" / "golden" / "manifest.json"


LAYOUT_OF_ISSUE_17 = re.compile(
    r"topic \S+: type teleoplog_msgs/msg/ReferenceVector vs sensor_msgs/msg/JointState"
    r"|topic (/robot_description|/tf_static|/markers/tf) missing from A"
    r"|topic /tf transforms: channel names differ")
"""What the log layout of issue #17 changes in a golden written before it."""

EXPECTED_TO_CHANGE = {"bottle_promp_ik", "pick_delayed_noik", "place_promp_lossy_buffered"}
"""Cases whose golden output changes with a change not yet regenerated: every case with the
log layout of issue 17; bottle_promp_ik in values too (issue 20: the IK robot side's
references are low-passed by default, 0.2 s). The lead regenerates the goldens
(`teleoplog golden update`) and then empties this set; until then these cases must differ
(so the set cannot outlive the regeneration) and the others must match."""

VALUES_CHANGED = {"bottle_promp_ik"}
"""Cases whose values, not only their layout, differ from the committed golden."""


def test_committed_goldens_match_a_fresh_replay():
    reports = check_goldens(GOLDEN)
    cases = GoldenManifest.load(GOLDEN).cases
    assert len(reports) == len(cases) >= 3
    failing = [r.format() for case, r in zip(cases, reports, strict=True)
               if not r.ok and case.name not in EXPECTED_TO_CHANGE]
    assert not failing, "\n".join(failing)
    unchanged = [case.name for case, r in zip(cases, reports, strict=True)
                 if r.ok and case.name in EXPECTED_TO_CHANGE]
    assert not unchanged, f"regenerated? drop {unchanged} from EXPECTED_TO_CHANGE"


def test_goldens_differ_from_a_fresh_replay_by_the_layout_only():
    """Every value within tolerance (named vectors compared across their old and new
    types); the only structural differences are the new layout's."""
    reports = check_goldens(GOLDEN)
    cases = GoldenManifest.load(GOLDEN).cases
    assert len(reports) == len(cases) >= 3
    for case, report in zip(cases, reports, strict=True):
        if case.name not in VALUES_CHANGED:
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
