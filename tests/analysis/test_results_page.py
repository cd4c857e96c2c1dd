"""docs/results.md's prose states the parameters the reports were made with (read from
their configuration, never written beside it), section by section."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import pytest

from teleoplog.analysis.evaluation import EvalConfig, EvalReport
from teleoplog.analysis.lstm import LSTMConfig
from teleoplog.analysis.results import SECTIONS, ResultsConfig, render_results
from teleoplog.predict.interface import PredictorConfig
from teleoplog.replay.config import ReplayConfig
from teleoplog.timebase import NS_PER_S


def page(replay: ReplayConfig, predictor: PredictorConfig, config: ResultsConfig) -> str:
    record = {"eval": EvalConfig(replay=replay).to_dict(), "predictor": asdict(predictor),
              "model": {"path": "absent.npz"}}
    report = EvalReport(config=record, motions=[])
    return render_results({"multiple-tasks": report}, {}, "abc123", config, "(discussion)")


@pytest.mark.parametrize("forward, backward, law, round_trip", [
    ("paper:tau_fd=0.75", 0.75, "tau_f = 750 ms + N(0, 100 ms), S6", "mean round trip 1.5 s"),
    ("paper:tau_fd=0.5", 0.25, "tau_f = 500 ms + N(0, 66.67 ms), S6",
     "mean round trip 0.75 s"),
    ("normal:mean=0.3,std=0.05", 0.3, "tau_f = 300 ms + N(0, 50 ms)", "mean round trip 0.6 s"),
    ("constant:0.2", 0.1, "tau_f = 200 ms, constant", "mean round trip 0.3 s"),
])
def test_the_delays_are_stated_from_the_replay_configuration(forward, backward, law,
                                                              round_trip):
    replay = ReplayConfig(forward_delay=forward, backward_delay_s=backward, ik=False)
    text = page(replay, PredictorConfig(), ResultsConfig(Path("."), Path(".")))
    assert f"forward delay `{forward}` ({law})" in text
    assert round_trip in text
    if forward != "paper:tau_fd=0.75":
        assert "750 ms" not in text and "1.5 s" not in text


def test_the_recognition_window_lstm_rate_and_sweep_ik_come_from_the_configuration():
    predictor = PredictorConfig(recognition_window_ns=NS_PER_S)
    config = ResultsConfig(Path("."), Path("."), ik=True, lstm=LSTMConfig(rate_hz=20.0),
                           sweep_s=(0.5, 1.0))
    text = page(ReplayConfig(ik=True), predictor, config)
    assert "conditioned on the recognition window (1 s, `recognition`" in text
    assert "20 Hz, relative inputs" in text
    assert "motions, whole-body IK on." in text  # the sweep replays with the same IK setting
    text = page(ReplayConfig(ik=False), PredictorConfig(recognition_window_ns=NS_PER_S // 2),
                ResultsConfig(Path("."), Path("."), ik=False))
    assert "recognition window (0.5 s," in text and "whole-body IK off" in text


def test_the_page_is_its_sections_in_order():
    text = page(ReplayConfig(ik=False), PredictorConfig(), ResultsConfig(Path("."), Path(".")))
    headings = [line for line in text.splitlines() if line.startswith("## ")]
    assert headings[:5] == [
        "## Setting",
        "## The sample logs: as varied as the paper's operators",
        "## Table S1: prediction error after observing part of the motion (Multiple Tasks)",
        "## Table S2: feedback error with and without compensation (Multiple Tasks)",
        "## Fig. S7/S8: the point predicted 1 s and 2 s ahead (Multiple Tasks)",
    ]
    assert len(SECTIONS) == 10 and text.startswith("# Results on the sample datasets")
    assert "## Real motion" not in text  # the section is made by generate_results only
    calibration = text[text.index("## The sample logs"):text.index("## Table S1")]
    assert calibration.count("\n| box handling |") == 13
    assert calibration.count("\n| bottle reaching |") == 13


def test_the_real_motion_lines_go_before_the_discussion():
    from teleoplog.analysis.results import REAL_MOTION_TITLE

    record = {"eval": EvalConfig(replay=ReplayConfig(ik=False)).to_dict(),
              "predictor": asdict(PredictorConfig()), "model": {"path": "absent.npz"}}
    report = EvalReport(config=record, motions=[])
    text = render_results({"multiple-tasks": report}, {}, "abc123",
                          ResultsConfig(Path("."), Path(".")), "(discussion)",
                          [REAL_MOTION_TITLE, "", "(tables)"])
    assert text.index(REAL_MOTION_TITLE) < text.index("## Discussion")
    assert "The section \"Real motion\" is the exception" in text
