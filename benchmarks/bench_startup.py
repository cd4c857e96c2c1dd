"""Start-up of the command line: wall time from launch to exit, median of 10 runs after one
warm-up run (the files in the page cache: "cold interpreter, warm cache").

- ``help``: ``teleoplog --help`` (target <= 0.3 s);
- ``replay_help``: ``teleoplog replay --help`` (target <= 0.3 s);
- ``info``: ``teleoplog info`` on a sample log (target <= 0.6 s);
- the peer of each row is the floor: the same interpreter importing click and exiting.

Run: ``.venv/bin/python benchmarks/bench_startup.py [--quick]`` (``--quick``: 3 runs), or
``python benchmarks/run.py startup``. Where the time goes: ``python -X importtime -m
teleoplog_cli --help`` (docs/performance.md).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SAMPLE_LOG = ROOT / "sample_logs" / "multiple-tasks" / "test" / "pick_low" / "0.mcap"
TARGETS_S = {"help": 0.3, "replay_help": 0.3, "info": 0.6}


def _teleoplog() -> list[str]:
    """The console script beside this interpreter (as a user runs it), else ``-m``."""
    script = Path(sys.executable).parent / "teleoplog"
    return [str(script)] if script.exists() else [sys.executable, "-m", "teleoplog_cli"]


def _median_wall_s(command: list[str], runs: int) -> float:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "cli")])}
    subprocess.run(command, capture_output=True, check=True, env=env)  # warm the cache
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(command, capture_output=True, check=True, env=env)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run(quick: bool) -> list[dict]:
    runs = 3 if quick else 10
    floor = _median_wall_s([sys.executable, "-c", "import click"], runs)
    cases = {"help": ["--help"], "replay_help": ["replay", "--help"],
             "info": ["info", str(SAMPLE_LOG)]}
    rows = []
    for name, args in cases.items():
        value = _median_wall_s([*_teleoplog(), *args], runs)
        rows.append({"name": f"{name} (target {TARGETS_S[name]} s)", "value": value,
                     "unit": "s", "peer": "python -c 'import click'",
                     "speedup": floor / value})
    return rows


if __name__ == "__main__":
    for row in run("--quick" in sys.argv):
        print(f"{row['name']:<28} {row['value']:.3f} {row['unit']}  (floor "
              f"{row['value'] * row['speedup']:.3f} s: {row['peer']})")
