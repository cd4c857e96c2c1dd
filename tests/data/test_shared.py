"""The shared data are found from the repository, never at one machine's path."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from teleoplog.data import shared

ROOT = Path(__file__).resolve().parents[2]


def test_the_shared_folder_is_beside_the_repository_by_default(monkeypatch):
    monkeypatch.delenv(shared.SHARED_ENV, raising=False)
    assert shared.shared_dir() == ROOT.parent / "shared"
    assert shared.shared_path(shared.XSENS_RECORDINGS) == (
        ROOT.parent / "shared" / "data" / "xsens_putasidebox")


def test_teleoplog_shared_points_elsewhere(monkeypatch, tmp_path):
    monkeypatch.setenv(shared.SHARED_ENV, str(tmp_path))
    assert shared.shared_path("data/x") == tmp_path / "data" / "x"
    assert "TELEOPLOG_SHARED" in shared.missing_reason(tmp_path / "data" / "x")


def test_no_tracked_file_names_an_absolute_machine_path():
    """Docs, tests and benchmarks say ``../shared/`` or ``.venv/bin/``, not one machine's
    folders (``/work/...``, a home directory)."""
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: no list of tracked files")
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    offenders = []
    for name in files:
        if name == "tests/data/test_shared.py" or not name.endswith(
                (".py", ".md", ".toml", ".txt", ".cfg", ".yaml", ".json", "run", ".mcap")):
            continue
        # Logs too: a provenance record names its inputs' paths.
        text = (ROOT / name).read_bytes().decode("latin-1")
        for marker in ("/work/", "/home/", "/root/"):
            if marker in text:
                offenders.append(f"{name}: {marker}")
    assert offenders == []
