"""CI runs the README's own test command first, so it cannot be green while that is red."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands() -> list[str]:
    quick_start = (ROOT / "README.md").read_text().split("## Quick start", 1)[1]
    quick_start = quick_start.split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.*?)\n```", quick_start, flags=re.S)


def test_ci_runs_the_readme_test_command_as_written():
    [test_command] = [c for c in _readme_commands() if "pytest" in c]
    lines = (ROOT / ".ci" / "run").read_text().splitlines()
    assert any(line.startswith(test_command + " ||") or line == test_command
               for line in lines), test_command


def test_ci_then_runs_the_extras_tests_with_the_extras():
    text = (ROOT / ".ci" / "run").read_text()
    step_1 = text.index(next(c for c in _readme_commands() if "pytest" in c))
    assert step_1 < text.index('pip install -q -e ".[dev,cluster,lstm]"') < text.index(
        "pytest -q -rs -m extra")
    assert "ruff check ." in text
    assert "-eq 5" in text  # no test collected is a failure
