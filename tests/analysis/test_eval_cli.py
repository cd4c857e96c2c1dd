"""`teleoplog eval` end to end on a subset of the sample Multiple Tasks test set."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from teleoplog.analysis.lstm import LSTM_MISSING
from teleoplog.analysis.plots import plotting_available
from teleoplog_cli.main import cli


@pytest.fixture(scope="module")
def evaluated(trained_models, sample_logs, tmp_path_factory):
    """The evaluation without the LSTM, whether or not PyTorch is installed (the LSTM's
    own tests below need it or its absence)."""
    out = tmp_path_factory.mktemp("eval_out")
    args = ["eval", str(sample_logs / "multiple-tasks" / "test"),
            "--model", str(trained_models["multiple-tasks"]),
            "--train", str(sample_logs / "multiple-tasks" / "train"),
            "--limit", "9", "--no-ik", "--workers", "2", "--sweep", "0.5:1.5:1.0",
            "--sweep-limit", "2", "--out", str(out), "--no-lstm"]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 0, result.output
    return result.stdout, out


def test_prints_both_tables_and_the_predictions_ahead(evaluated):
    text, _ = evaluated
    for title in ("Table S1 (bottle_reaching)", "Table S1 (box_handling)",
                  "Table S2 (bottle_reaching)", "Table S2 (all)", "1s ahead", "2s ahead",
                  "Mann-Whitney", "Wilcoxon signed-rank", "Delay sweep"):
        assert title in text
    assert "r_hand_x" in text and "1/2 motion" in text and "no compensation" in text


def test_json_report_has_the_tables(evaluated, trained_models):
    _, out = evaluated
    report = json.loads((out / "report.json").read_text())
    assert {"table_s1", "table_s2", "ahead", "config"} <= set(report)
    assert report["motions"]["n"] == 9
    s1 = report["table_s1"]["box_handling"]["r_hand_x"]
    assert s1["unit"] == "m" and s1["half"]["n"] > 0 and s1["no_obs"]["mean"] > 0
    s2 = report["table_s2"]["all"]["r_elbow"]
    assert s2["compensation"]["n"] == 9 and s2["unit"] == "rad"
    replays = report["replays"]["all"]
    assert replays["n"] == 9 and 0 <= replays["task_correct"] <= 9
    assert abs(sum(replays["mode_share"].values()) - 1.0) < 1e-9
    assert replays["mode_share"].get("prescient", 0) > 0
    ahead = report["ahead"]["all"]["hands"]["1s"]
    assert set(ahead["methods"]) == {"promp", "constant_velocity", "delayed"}
    assert all(t["p_value"] is None or 0 <= t["p_value"] <= 1 for t in ahead["mann_whitney"])
    assert report["config"]["model"]["path"] == str(trained_models["multiple-tasks"])
    assert report["config"]["eval"]["replay"]["ik"] is False
    assert [row["round_trip_s"] for row in report["sweep"]] == [0.5, 1.5]
    assert LSTM_MISSING not in report["notes"]  # --no-lstm: nothing is missing


def _eval_ahead_only(trained_models, sample_logs, out: Path) -> list[str]:
    """`eval` of the predictions ahead only (2 motions, a 2-epoch LSTM): its arguments."""
    return ["eval", str(sample_logs / "multiple-tasks" / "test"),
            "--model", str(trained_models["multiple-tasks"]),
            "--train", str(sample_logs / "multiple-tasks" / "train"), "--limit", "2",
            "--skip", "s1", "--skip", "s2", "--horizons", "1", "--lstm-epochs", "2",
            "--lstm-seeds", "1", "--out", str(out)]


def _methods_ahead(report: dict) -> list[str]:
    """The methods compared 1 s ahead on the hands (in the first group of motions)."""
    return next(iter(report["ahead"].values()))["hands"]["1s"]["methods"]


@pytest.mark.extra
def test_the_lstm_baseline_joins_the_predictions_ahead(trained_models, sample_logs, tmp_path):
    pytest.importorskip("torch", reason="the LSTM baseline needs the 'lstm' extra (torch)")
    result = CliRunner().invoke(cli, _eval_ahead_only(trained_models, sample_logs, tmp_path))
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "report.json").read_text())
    assert "lstm" in _methods_ahead(report)
    assert LSTM_MISSING not in report["notes"]


def test_without_pytorch_the_lstm_is_left_out_with_a_note(trained_models, sample_logs,
                                                           tmp_path, monkeypatch):
    """The evaluation's own check for PyTorch says no, installed or not (a child process
    with ``sys.modules["torch"] = None`` trips SciPy, which looks torch up there): the
    evaluation runs without the LSTM and says why."""
    monkeypatch.setattr("teleoplog.analysis.evaluation.torch_available", lambda: False)
    result = CliRunner().invoke(cli, _eval_ahead_only(trained_models, sample_logs, tmp_path))
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "report.json").read_text())
    assert LSTM_MISSING in report["notes"]
    assert set(_methods_ahead(report)) == {"promp", "constant_velocity", "delayed"}


def test_markdown_and_csv_reports(evaluated):
    _, out = evaluated
    markdown = (out / "report.md").read_text()
    assert "### Table S1 (box_handling)" in markdown and "| r_hand_x | cm |" in markdown
    assert "Mann-Whitney U (hands" in markdown and "Wilcoxon signed-rank (hands" in markdown
    rows = list(csv.DictReader(io.StringIO((out / "report.csv").read_text())))
    tables = {r["table"] for r in rows}
    assert {"s1", "s2", "ahead", "ahead_test", "ahead_paired_test", "sweep"} <= tables
    report = json.loads((out / "report.json").read_text())
    cell = report["ahead"]["all"]["hands"]["1s"]
    assert len(cell["wilcoxon"]) == len(cell["mann_whitney"]) >= 3  # both kept, side by side
    assert all(t["n"] == cell["methods"]["promp"]["n"] for t in cell["wilcoxon"]
               if "lstm" not in (t["a"], t["b"]))
    assert all(r["mean"] for r in rows if r["table"] == "s2")


@pytest.mark.skipif(not plotting_available(), reason="matplotlib is not installed")
def test_writes_the_boxplots_and_the_sweep_plot(evaluated):
    _, out = evaluated
    for name in ("ahead_1s.png", "ahead_2s.png", "sweep.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_the_table_s2_replays_are_written(evaluated):
    _, out = evaluated
    assert len(list((out / "replays" / "compensated").glob("*.mcap"))) == 9
    assert len(list((out / "replays" / "delayed").glob("*.mcap"))) == 9


def test_json_on_stdout(trained_models, sample_logs):
    result = CliRunner().invoke(cli, [
        "eval", str(sample_logs / "goals" / "test"), "--model", str(trained_models["goals"]),
        "--json", "--skip", "s2", "--skip", "ahead", "--limit", "3"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert set(report["table_s1"]) == {"bottle_reaching"}
    assert report["table_s2"] == {} and report["ahead"] == {}


@pytest.mark.parametrize("extra, message", [
    (["--sweep", "1:0:1"], "bad --sweep"),
    (["--limit", "0"], "--limit"),
    (["--horizons", "x"], "bad --horizons"),
])
def test_user_mistakes_are_one_line(trained_models, sample_logs, extra, message):
    result = CliRunner().invoke(cli, ["eval", str(sample_logs / "goals" / "test"), "--model",
                                      str(trained_models["goals"]), *extra])
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output


def test_a_missing_model_is_one_line(sample_logs, tmp_path):
    result = CliRunner().invoke(cli, ["eval", str(sample_logs / "goals" / "test"), "--model",
                                      str(tmp_path / "none.npz")])
    assert result.exit_code == 2 and "model file not found" in result.output


def test_results_page_is_generated_and_keeps_its_discussion(sample_logs, tmp_path):
    from teleoplog.analysis.lstm import LSTMConfig
    from teleoplog.analysis.results import (
        DISCUSSION_END,
        DISCUSSION_START,
        ResultsConfig,
        generate_results,
    )

    doc = tmp_path / "docs" / "results.md"
    doc.parent.mkdir()
    doc.write_text(f"old page\n{DISCUSSION_START}\nWhy they differ.\n{DISCUSSION_END}\n")
    config = ResultsConfig(sample_logs, tmp_path / "work", workers=2, ik=False,
                           lstm=LSTMConfig(epochs=1, n_seeds=1), sweep_s=(1.0,),
                           sweep_limit=1, limit=3, real_motion=False)
    generate_results(doc, config)
    text = doc.read_text()
    assert "old page" not in text and "Why they differ." in text
    for heading in ("## Table S1", "## Table S2", "## Fig. S7/S8", "## Delay sweep",
                    "## Obstacles", "## Goals", "## Appendix"):
        assert heading in text
    assert "| r. hand x | cm |" in text and "3.76±0.91" in text and "1.02±0.31" in text
    if plotting_available():
        assert (doc.parent / "images" / "results" / "mt_ahead_1s.png").is_file()
        assert "images/results/mt_sweep.png" in text
    for dataset in ("multiple-tasks", "obstacles", "goals"):
        assert json.loads((tmp_path / "work" / dataset / "report.json").read_text())["table_s1"]
