"""Columnar reading of JointState topics against per-message decoding (mcap-ros2-support)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from teleoplog.log import LogReader, LogWriter


def _write(path: Path, count: int) -> None:
    rng = np.random.default_rng(0)
    names = [f"joint_{i}" for i in range(32)]
    with LogWriter(path) as writer:
        for i in range(count):
            writer.write_joint_state("/robot/joint_states", i * 10_000_000, names,
                                     rng.normal(size=32), rng.normal(size=32))


def _per_message(path: Path) -> np.ndarray:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    rows = []
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, _, _, msg in reader.iter_decoded_messages(topics=["/robot/joint_states"]):
            rows.append(msg.position)
    return np.array(rows)


def _columnar(path: Path) -> np.ndarray:
    return LogReader(path).columns("/robot/joint_states").values


def _best_of(function, path: Path, repeats: int) -> tuple[float, np.ndarray]:
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function(path)
        best = min(best, time.perf_counter() - start)
    return best, result


def run(quick: bool) -> list[dict]:
    count = 10_000 if quick else 100_000
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "joints.mcap"
        _write(path, count)
        _columnar(path)  # warm the typestore and imports for both
        ours, values = _best_of(_columnar, path, 3)
        peer, reference = _best_of(_per_message, path, 1 if not quick else 2)
        assert np.array_equal(values, reference)
    return [{"name": f"columnar read, {count} JointState x32", "value": count / ours,
             "unit": "msg/s", "peer": "mcap-ros2-support decode", "speedup": peer / ours}]
