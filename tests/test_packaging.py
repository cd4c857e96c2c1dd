"""pyproject.toml is honest: everything teleoplog imports is declared, nothing is declared
for the runtime that only the tests use, and the license is an SPDX expression."""

from __future__ import annotations

import ast
import functools
import re
import sys
import tomllib
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
OPTIONAL_IMPORTS = {"torch": "lstm", "dask": "cluster", "pink": "bench"}
"""Imported only when present (the feature says what to install otherwise): their extra
(``pink``: teleoplog.control.pink_s1, the peer IK of the benchmarks)."""
FALLBACK_DISTRIBUTIONS = {"pinocchio": "pin", "pink": "pin-pink"}
"""Packages whose distribution has another name, for when the distributions' RECORDs do
not map them (installed under cmeel.prefix, or not installed)."""


def _distribution(requirement: str) -> str:
    return re.split(r"[\s<>=!~\[;]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def _imported_packages() -> set[str]:
    """Top-level names of the third-party modules that teleoplog and its CLI import
    (statements, and ``importlib.import_module("name")`` with a literal name)."""
    names = set()
    for path in [*(ROOT / "teleoplog").rglob("*.py"), *(ROOT / "cli").rglob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
            elif (isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module"
                  and node.args and isinstance(node.args[0], ast.Constant)):
                names.add(str(node.args[0].value).split(".")[0])
    return names - set(sys.stdlib_module_names) - {"teleoplog", "teleoplog_cli"}


@functools.cache
def _installed_packages() -> dict[str, list[str]]:
    return metadata.packages_distributions()


def _distributions_of(package: str) -> set[str]:
    fallback = [FALLBACK_DISTRIBUTIONS.get(package, package)]
    installed = _installed_packages().get(package, fallback)
    return {name.lower().replace("_", "-") for name in installed}


def test_every_import_is_declared_and_every_dependency_is_used():
    runtime = {_distribution(r) for r in PYPROJECT["project"]["dependencies"]}
    extras = PYPROJECT["project"]["optional-dependencies"]
    imported = _imported_packages()
    undeclared = []
    used = set()
    for package in sorted(imported):
        distributions = _distributions_of(package)
        if package in OPTIONAL_IMPORTS:
            extra = {_distribution(r) for r in extras[OPTIONAL_IMPORTS[package]]}
            assert distributions & extra, (package, OPTIONAL_IMPORTS[package])
        elif distributions & runtime:
            used |= distributions & runtime
        else:
            undeclared.append(package)
    assert undeclared == [], f"imported but not declared: {undeclared}"
    assert runtime - used == set(), f"declared but never imported: {sorted(runtime - used)}"


def test_test_only_packages_are_dev_dependencies():
    runtime = {_distribution(r) for r in PYPROJECT["project"]["dependencies"]}
    dev = {_distribution(r) for r in PYPROJECT["project"]["optional-dependencies"]["dev"]}
    assert "mcap-ros2-support" in dev and "mcap-ros2-support" not in runtime


def test_the_license_is_an_spdx_expression_and_the_build_backend_knows_it():
    assert PYPROJECT["project"]["license"] == "BSD-3-Clause"
    [setuptools] = PYPROJECT["build-system"]["requires"]
    assert int(re.search(r">=(\d+)", setuptools).group(1)) >= 77  # PEP 639 support


def test_exact_pins_say_why():
    """An exact pin (==) is there for a reason the line above it gives."""
    lines = (ROOT / "pyproject.toml").read_text().splitlines()
    for number, line in enumerate(lines):
        if "==" in line and line.strip().startswith('"'):
            assert lines[number - 1].strip().startswith("#"), line
