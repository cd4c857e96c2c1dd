"""Shared fixtures: a model trained on the sample Multiple Tasks training set."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplog.data.demo_logs import load_demonstrations
from teleoplog.promp.training import TrainConfig, train_model

SAMPLES = Path(__file__).resolve().parents[2] / "sample_logs" / "multiple-tasks"


@pytest.fixture(scope="session")
def sample_model(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("model") / "model.npz"
    train_model(load_demonstrations([SAMPLES / "train"]), TrainConfig()).save(path)
    return path


@pytest.fixture(scope="session")
def test_log() -> Path:
    return SAMPLES / "test" / "reach_bottle_table" / "0.mcap"
