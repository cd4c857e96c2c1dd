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


@pytest.fixture(scope="session")
def tidy_sample_logs(tmp_path_factory) -> Path:
    """The three sample datasets from the tidy generator (the sample logs before issue 20,
    ``record synth --variability tidy``): motions much tidier than people."""
    from teleoplog.data.demo_logs import write_dataset

    folder = tmp_path_factory.mktemp("tidy_samples")
    for dataset in ("multiple-tasks", "obstacles", "goals"):
        write_dataset(dataset, folder / dataset, 0, variability="tidy")
    return folder


@pytest.fixture(scope="session")
def trained_on(tmp_path_factory):
    """``trained_on(logs, dataset)``: a model file trained on ``logs/dataset/train``."""
    folder = tmp_path_factory.mktemp("models_of")
    made: dict[tuple[Path, str], Path] = {}

    def train(logs: Path, dataset: str) -> Path:
        if (logs, dataset) not in made:
            path = folder / f"{len(made)}_{dataset}.npz"
            train_model(load_demonstrations([logs / dataset / "train"]), TrainConfig()).save(path)
            made[(logs, dataset)] = path
        return made[(logs, dataset)]

    return train
