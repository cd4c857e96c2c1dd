"""Log reading: columnar JointState against per-message decoding, and a 1 GB log read by
its indexes (``info`` from the summary, a topic read chunk by chunk).

The large log (about 1 GB in /tmp, removed after; 100 MB with ``--quick``) is a
robot's recording: 64-joint JointState at 100 Hz and 16 KB camera frames at 50 Hz,
interleaved in time. ``info`` and the topic read run each in a fresh process, whose own
peak memory (``ru_maxrss``) and time are measured; the topic read's extra memory is
compared with the arrays it returns (targets of issue 17: ``info`` under 0.5 s and
100 MB, a topic read within 2x its arrays).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from teleoplog.log import LogReader, LogWriter
from teleoplog.log import messages as m
from teleoplog.log import types as t

ROOT = Path(__file__).resolve().parents[1]
JOINTS = [f"joint_{i:02d}" for i in range(64)]
FRAME_BYTES = 16 * 1024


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


def write_robot_log(path: Path, size_bytes: int) -> int:
    """A log of about ``size_bytes``: joint states (100 Hz) and camera frames (50 Hz)."""
    rng = np.random.default_rng(1)
    ticks = size_bytes // (FRAME_BYTES // 2 + 1100)
    t0 = 1_766_000_000_000_000_000
    with LogWriter(path) as writer:
        for i in range(ticks):
            stamp = t0 + i * 10_000_000
            writer.write_joint_state("/robot/joint_states", stamp, JOINTS, rng.normal(size=64),
                                     rng.normal(size=64))
            if i % 2 == 0:
                frame = m.compressed_image(stamp, rng.bytes(FRAME_BYTES), "jpeg", "camera")
                writer.write("/robot/camera", t.COMPRESSED_IMAGE, frame, stamp)
    return ticks


_PROBE = r"""
import json, resource, sys, time
def rss_mb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096 / 2**20
from teleoplog.log import LogReader, types
from teleoplog.log.summary import summarize
what, path = sys.argv[1], sys.argv[2]
if what != "info":
    types.typestore()  # built once per process, whatever is read: not the read's memory
before = rss_mb()
start = time.perf_counter()
if what == "info":
    result = summarize(path)
    extra = {"topics": len(result["topics"])}
elif what == "range":
    reader = LogReader(path)
    first, _ = reader.time_range_ns()
    rows = sum(len(times) for times, _ in reader.batches(
        "/robot/joint_states", first + 100 * 10**9, first + 110 * 10**9 - 1))
    extra = {"rows": rows}
elif what == "mcap":
    from mcap.reader import make_reader
    with open(path, "rb") as stream:
        rows = sum(1 for _ in make_reader(stream).iter_messages(topics=["/robot/joint_states"]))
    extra = {"rows": rows}
else:
    reader = LogReader(path)
    columns = reader.columns("/robot/joint_states")
    arrays = columns.stamps_ns.nbytes + columns.values.nbytes + columns.log_times_ns.nbytes
    extra = {"rows": len(columns.values), "arrays_mb": arrays / 2**20}
seconds = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"seconds": seconds, "peak_mb": peak, "before_mb": before, **extra}))
"""


def _probe(what: str, path: Path) -> dict:
    done = subprocess.run([sys.executable, "-c", _PROBE, what, str(path)], check=True,
                          capture_output=True, text=True,
                          env={"PYTHONPATH": f"{ROOT}:{ROOT / 'cli'}", "PATH": "/usr/bin:/bin"})
    return json.loads(done.stdout.splitlines()[-1])


def _cli_info(path: Path) -> tuple[float, float]:
    """`teleoplog info` as a user runs it: wall time and peak memory of the process."""
    import os

    start = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "teleoplog_cli", "info", str(path)],
                               stdout=subprocess.DEVNULL,
                               env={**os.environ, "PYTHONPATH": f"{ROOT}:{ROOT / 'cli'}"})
    _, _, usage = os.wait4(process.pid, 0)
    return time.perf_counter() - start, usage.ru_maxrss / 1024


def run_large(quick: bool) -> list[dict]:
    size = (100 if quick else 1024) << 20
    with tempfile.TemporaryDirectory(dir="/tmp") as folder:
        path = Path(folder) / "robot.mcap"
        write_robot_log(path, size)
        gb = path.stat().st_size / 1e9
        info = min((_probe("info", path) for _ in range(3)), key=lambda r: r["seconds"])
        read = _probe("read", path)
        peer = _probe("mcap", path)
        window = _probe("range", path)
        cli_seconds, cli_peak = _cli_info(path)
    extra = read["peak_mb"] - read["before_mb"]
    return [
        {"name": f"info (summary) of a {gb:.2f} GB log", "value": info["seconds"], "unit": "s",
         "peer": None, "speedup": None},
        {"name": f"info of a {gb:.2f} GB log, process peak", "value": info["peak_mb"],
         "unit": "MB", "peer": None, "speedup": None},
        {"name": f"teleoplog info CLI, {gb:.2f} GB log", "value": cli_seconds, "unit": "s",
         "peer": f"peak {cli_peak:.0f} MB", "speedup": None},
        {"name": f"topic read, {read['rows']} JointState x64", "value": read["seconds"],
         "unit": "s", "peer": "mcap iter_messages (raw bytes)",
         "speedup": peer["seconds"] / read["seconds"]},
        {"name": f"time-range read, 10 s ({window['rows']} JointState)",
         "value": window["seconds"], "unit": "s", "peer": None, "speedup": None},
        {"name": "topic read: extra memory / arrays", "value": extra / read["arrays_mb"],
         "unit": "x", "peer": f"{extra:.0f} MB for {read['arrays_mb']:.0f} MB", "speedup": None},
    ]


def run(quick: bool) -> list[dict]:
    count = 10_000 if quick else 100_000
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "joints.mcap"
        _write(path, count)
        _columnar(path)  # warm the typestore and imports for both
        ours, values = _best_of(_columnar, path, 3)
        peer, reference = _best_of(_per_message, path, 1 if not quick else 2)
        assert np.array_equal(values, reference)
    rows = [{"name": f"columnar read, {count} JointState x32", "value": count / ours,
             "unit": "msg/s", "peer": "mcap-ros2-support decode", "speedup": peer / ours}]
    return rows + run_large(quick)


if __name__ == "__main__":
    for row in run_large("--quick" in sys.argv):
        print(row)
