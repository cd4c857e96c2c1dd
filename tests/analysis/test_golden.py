"""Golden-log regression: the committed replays still come out the same."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from click.testing import CliRunner

from teleoplog.analysis.golden import GoldenManifest, check_goldens
from teleoplog_cli.main import cli

GOLDEN = Path(__file__).resolve().parents[2] / "sample_logs" / "golden" / "manifest.json"


EXPECTED_TO_CHANGE: set[str] = set()
"""Cases whose golden output changes with a behaviour change not yet regenerated: until
`teleoplog golden update` these cases must differ (so the set cannot outlive the
regeneration) and the others must match. Empty: the goldens were regenerated on 19 Dec
2026 for the log layout of issue 17 and the default reference low-pass of issue 20."""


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
