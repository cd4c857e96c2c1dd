"""Fixtures of the evaluation tests: models trained on the sample logs, test motions."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplog.analysis.motions import load_test_motions
from teleoplog.data.demo_logs import load_demonstrations
from teleoplog.promp.model import ProMPModel
from teleoplog.promp.training import TrainConfig, train_model

SAMPLE_LOGS = Path(__file__).resolve().parents[2] / "sample_logs"


@pytest.fixture(scope="session")
def sample_logs() -> Path:
    return SAMPLE_LOGS


@pytest.fixture(scope="session")
def trained_models(tmp_path_factory) -> dict[str, Path]:
    """A model file per sample dataset, trained on its training split (a second each)."""
    folder = tmp_path_factory.mktemp("eval_models")
    paths = {}
    for dataset in ("multiple-tasks", "obstacles", "goals"):
        demos = load_demonstrations([SAMPLE_LOGS / dataset / "train"])
        path = folder / f"{dataset}.npz"
        train_model(demos, TrainConfig()).save(path)
        paths[dataset] = path
    return paths


@pytest.fixture(scope="session")
def multiple_tasks(trained_models):
    """(model, test motions) of the sample Multiple Tasks dataset."""
    model = ProMPModel.load(trained_models["multiple-tasks"])
    motions, _ = load_test_motions([SAMPLE_LOGS / "multiple-tasks" / "test"], model.channels,
                                   model.segmentation)
    return model, motions
