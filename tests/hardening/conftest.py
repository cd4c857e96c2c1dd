"""Fixtures of the hardening tests: bad logs, models and human/joint logs, built once."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from tests.hardening import inputs


@pytest.fixture(scope="session")
def bad_logs(tmp_path_factory) -> dict[str, Path]:
    return inputs.make_bad_logs(tmp_path_factory.mktemp("bad_logs"))


@pytest.fixture(scope="session")
def models(tmp_path_factory) -> dict[str, Path]:
    return inputs.make_models(tmp_path_factory.mktemp("models"))


@pytest.fixture(scope="session")
def human_logs(tmp_path_factory) -> dict[str, Path]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return inputs.make_human_logs(tmp_path_factory.mktemp("human"))


@pytest.fixture(scope="session")
def joint_logs(tmp_path_factory) -> dict[str, Path]:
    return inputs.make_joint_logs(tmp_path_factory.mktemp("joints"))
