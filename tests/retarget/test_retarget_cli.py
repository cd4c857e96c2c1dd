"""`teleoplog retarget` and `teleoplog track` from the command line."""

from __future__ import annotations

import json

from click.testing import CliRunner
from mvn_streams import human, write_segment_csv

from teleoplog_cli.main import cli


def test_retarget_then_track(tmp_path):
    runner = CliRunner()
    csv = tmp_path / "take" / "p1.csv"
    csv.parent.mkdir()
    write_segment_csv(csv, human(n=30, positions=lambda s: {
        "LeftHand": [0.1 * s, 0.18, 0.95]}))
    result = runner.invoke(cli, ["import", "xsens", str(csv), "--out", str(tmp_path / "h")])
    assert result.exit_code == 0, result.output
    [human_log] = sorted((tmp_path / "h").rglob("*.mcap"))
    result = runner.invoke(cli, ["retarget", str(human_log), "--out", str(tmp_path / "r.mcap")])
    assert result.exit_code == 0, result.output
    assert "30 references" in result.output
    result = runner.invoke(cli, ["track", str(tmp_path / "r.mcap"), "--out",
                                 str(tmp_path / "t.mcap"), "--json", "--settle-ticks", "5"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)
    assert summary["ticks"] == 30 and summary["hand_rms_m"] < 0.01
    assert (tmp_path / "t.mcap").exists()


def test_user_errors_are_one_line(tmp_path):
    runner = CliRunner()
    missing = runner.invoke(cli, ["track", str(tmp_path / "nope.mcap"), "--out",
                                  str(tmp_path / "o.mcap")])
    assert missing.exit_code == 2
    bad_model = runner.invoke(cli, ["retarget", str(tmp_path / "nope.mcap"), "--out",
                                    str(tmp_path / "o.mcap"), "--model", "iCubNope"])
    assert bad_model.exit_code == 2
    for result in (missing, bad_model):
        lines = [line for line in result.output.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("teleoplog: error:"), result.output
