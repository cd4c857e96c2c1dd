"""The command line starts light: `teleoplog --help` and `teleoplog COMMAND --help`
import click and the commands' option modules only, and `info` none of the heavy stacks
(checked by ``sys.modules`` in a fresh interpreter, not by timing: the figures are in
benchmarks/bench_startup.py)."""

from __future__ import annotations

import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

from teleoplog_cli import commands
from teleoplog_cli.commands.batch import BATCH_MODULES
from teleoplog_cli.main import COMMAND_MODULES, cli

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numpy", "scipy", "mcap", "rerun", "mujoco", "pinocchio", "proxsuite", "torch",
         "matplotlib", "dask", "rosbags")
"""Nothing of these for a help text."""
NEVER_FOR_INFO = ("rerun", "mujoco", "pinocchio", "scipy", "torch")
SAMPLE_LOG = ROOT / "sample_logs" / "multiple-tasks" / "test" / "pick_low" / "0.mcap"


def _imported_after(*args: str) -> tuple[list[str], str]:
    """(the top-level packages of HEAVY imported, stdout) after running the CLI's entry
    point with ``args`` in a fresh interpreter."""
    code = f"""
import contextlib, io, json, sys
from teleoplog_cli.main import cli
out = io.StringIO()
with contextlib.redirect_stdout(out):
    try:
        cli({list(args)!r}, prog_name="teleoplog")
    except SystemExit as stop:
        assert stop.code in (0, None), stop.code
loaded = sorted({{name.split(".")[0] for name in sys.modules}} & set({HEAVY!r}))
print(json.dumps([loaded, out.getvalue()]))
"""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "cli")])}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    loaded, stdout = json.loads(done.stdout.splitlines()[-1])
    return loaded, stdout


def test_importing_the_entry_point_imports_no_heavy_stack():
    loaded, _ = _imported_after("--version")
    assert loaded == []


@pytest.mark.parametrize("args", [("--help",), ("info", "--help"), ("replay", "--help"),
                                  ("batch", "--help"), ("batch", "replay", "--help"),
                                  ("record", "udp", "--help"), ("view", "--help"),
                                  ("simulate", "--help"), ("eval", "--help")])
def test_help_imports_only_click_and_the_options(args):
    loaded, stdout = _imported_after(*args)
    assert loaded == [], f"`teleoplog {' '.join(args)}` imported {loaded}"
    assert "Usage: teleoplog" in stdout


def test_info_imports_none_of_the_robot_or_viewer_stacks():
    loaded, stdout = _imported_after("info", str(SAMPLE_LOG))
    assert not set(loaded) & set(NEVER_FOR_INFO), loaded
    assert "/operator/reference" in stdout


def test_every_command_module_is_in_the_lazy_table():
    """A command module left out of main.COMMAND_MODULES would be silently missing."""
    record_modules = cli.get_command(None, "record").lazy_commands.values()
    listed = set(COMMAND_MODULES.values()) | set(BATCH_MODULES.values()) | set(record_modules)
    for info in pkgutil.iter_modules(commands.__path__):
        assert info.name in listed, f"commands/{info.name}.py is in no table of main.py"


def test_the_lazy_tables_name_the_commands_their_modules_define():
    for name in COMMAND_MODULES:
        assert cli.get_command(None, name).name == name
    batch = cli.get_command(None, "batch")
    assert sorted(batch.list_commands(None)) == ["replay", "retarget", "track"]
    for name in batch.list_commands(None):
        assert batch.get_command(None, name).name == name
    assert sorted(cli.get_command(None, "record").list_commands(None)) == ["synth", "udp"]


def test_version_names_the_key_dependencies():
    _, stdout = _imported_after("--version")
    for name in ("teleoplog 0.1.0", "pin ", "proxsuite ", "mujoco ", "rerun-sdk ", "mcap ",
                 "rosbags "):
        assert name in stdout
