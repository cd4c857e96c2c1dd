"""Fixtures of the ProMP tests (the generator is in synthetic_promp.py)."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_promp import TRAINING, SyntheticMotion, synth_dataset


@pytest.fixture(scope="session")
def training_motions() -> list[SyntheticMotion]:
    return synth_dataset(np.random.default_rng(1234), per_task=6)


@pytest.fixture(scope="session")
def test_motions() -> list[SyntheticMotion]:
    return synth_dataset(np.random.default_rng(98765), per_task=3)


@pytest.fixture(scope="session")
def trained_model(training_motions):
    from teleoplog.promp import train_model

    return train_model([m.demo for m in training_motions], TRAINING)


@pytest.fixture(scope="session")
def long_training_motions() -> list[SyntheticMotion]:
    """6-second motions, as in the paper's datasets (Appendix II)."""
    return synth_dataset(np.random.default_rng(555), per_task=6, duration_s=6.0)


@pytest.fixture(scope="session")
def long_test_motions() -> list[SyntheticMotion]:
    return synth_dataset(np.random.default_rng(556), per_task=3, duration_s=6.0)


@pytest.fixture(scope="session")
def long_model(long_training_motions):
    from teleoplog.promp import train_model

    return train_model([m.demo for m in long_training_motions], TRAINING)
