"""The predictor interface sits below the predictors: no import circle between them."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "teleoplog"


def _imports(path: Path) -> set[str]:
    """Every module a file imports, at the top or inside a function."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


def test_promp_and_the_interface_never_import_the_predictors_factory():
    interface = PACKAGE / "predict" / "interface.py"
    below = [*sorted((PACKAGE / "promp").glob("*.py")), interface,
             PACKAGE / "predict" / "blend.py", PACKAGE / "predict" / "baselines.py"]
    assert all(p.is_file() for p in below)
    offenders = [p.name for p in below if "teleoplog.predict.factory" in _imports(p)]
    assert not offenders
    assert "teleoplog.promp.prescient" not in _imports(interface)
