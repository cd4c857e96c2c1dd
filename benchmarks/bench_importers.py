"""Importer throughput: the checked CSV reader against numpy's loadtxt, and whole imports."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from teleoplog.data.demo_logs import write_dataset
from teleoplog.data.importers.andydata import export_andydata, import_andydata
from teleoplog.data.importers.csv_common import read_numeric_csv, write_numeric_csv
from teleoplog.data.importers.xsens import import_xsens


def _best_of(function, repeats: int) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def run(quick: bool) -> list[dict]:
    rows = 2_000 if quick else 20_000
    out = []
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        table = np.random.default_rng(0).normal(size=(rows, 161))
        write_numeric_csv(root / "segments" / "p1.csv", table)
        ours, values = _best_of(lambda: read_numeric_csv(root / "segments" / "p1.csv", 161), 3)
        peer, reference = _best_of(
            lambda: np.loadtxt(root / "segments" / "p1.csv", delimiter=",", ndmin=2), 3)
        assert np.array_equal(values, reference)
        out.append({"name": f"CSV read, {rows} x 161 (checked)", "value": rows * 161 / ours,
                    "unit": "cell/s", "peer": "numpy.loadtxt", "speedup": peer / ours})
        seconds, written = _best_of(lambda: import_xsens([root / "segments"], root / "xs"), 1)
        out.append({"name": f"import xsens, {rows} samples x 23 segments",
                    "value": rows / seconds, "unit": "sample/s", "peer": None, "speedup": None})
        write_dataset("goals", root / "goals", seed=0)
        export_andydata(root / "goals", root / "csv")
        seconds, written = _best_of(lambda: import_andydata([root / "csv"], root / "imported"), 1)
        out.append({"name": f"import andydata, {len(written)} demonstrations",
                    "value": len(written) / seconds, "unit": "demo/s", "peer": None,
                    "speedup": None})
    return out
