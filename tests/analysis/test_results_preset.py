"""`teleoplog results --preset paper` and `demo --preset/--limit`: the settings they run."""

from __future__ import annotations

from pathlib import Path

from teleoplog.analysis.results import ResultsConfig
from teleoplog.demo import _in_turn
from teleoplog.predict.interface import PredictorConfig
from teleoplog.replay.config import ReplayConfig


def test_results_replays_use_the_preset_and_say_its_recognition_window(tmp_path):
    paper = ResultsConfig(tmp_path, tmp_path, preset="paper")
    assert paper.replay == ReplayConfig.preset("paper", ik=True)
    assert ResultsConfig.quick(tmp_path, tmp_path, preset="paper").replay == \
        ReplayConfig.preset("paper", ik=False)
    assert ResultsConfig(tmp_path, tmp_path).replay == ReplayConfig()

    def window_s(config: ResultsConfig) -> float:
        options = config.replay.predictor_options
        return PredictorConfig(**options).recognition_window_ns / 1e9

    assert window_s(paper) == 1.0
    assert window_s(ResultsConfig(tmp_path, tmp_path)) == 0.5


def test_demo_limit_takes_motions_from_each_task_in_turn():
    logs = [Path(f"test/{task}/{i}.mcap") for task in ("a", "b", "c") for i in range(3)]
    assert _in_turn(logs, None) == logs
    assert _in_turn(logs, 4) == [Path("test/a/0.mcap"), Path("test/a/1.mcap"),
                                 Path("test/b/0.mcap"), Path("test/c/0.mcap")]
