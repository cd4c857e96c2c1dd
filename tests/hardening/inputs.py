"""Bad inputs of every kind, built from the sample logs (no mocks: real files, real models)."""

from __future__ import annotations

import copy
import json
import os
import pickle
import subprocess
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.demo_logs import DEMONSTRATION, load_demonstrations
from teleoplog.data.importers.xsens import XSENS_SEGMENTS, import_xsens
from teleoplog.files.atomic import leftover_partials
from teleoplog.home import HOME_JOINTS
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.topics import OPERATOR_REFERENCE, OPERATOR_SEGMENTS, ROBOT_JOINT_STATES
from teleoplog.promp.segmentation import SegmentationConfig
from teleoplog.promp.training import TrainConfig, train_model
from tests.retarget.mvn_streams import STANDING

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "sample_logs" / "multiple-tasks"
TEST_LOG = SAMPLES / "test" / "reach_bottle_table" / "0.mcap"
MODEL_TASKS = ("pick_low", "place_table")
"""The hardening model knows only these two tasks: reach_bottle_table is one it never saw."""
CHUNK_BYTES = 4096
"""Small chunks, so that a cut or damaged log still holds whole chunks to recover."""
MS = 1_000_000


def cli_env() -> dict[str, str]:
    """The environment of a `python -m teleoplog_cli` subprocess running this worktree."""
    return {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{ROOT / 'cli'}"}


def run_cli(*args: object, timeout: float = 120, cwd: Path | None = None
            ) -> subprocess.CompletedProcess:
    """The real entry point, in a subprocess: exit code, stdout and stderr as a user sees them."""
    return subprocess.run([sys.executable, "-m", "teleoplog_cli", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=cli_env(),
                          cwd=cwd)


@dataclass(frozen=True)
class Stderr:
    """stderr split into the error line, the warning lines and click's usage preamble."""

    errors: list[str]
    warnings: list[str]
    usage: list[str] = field(default_factory=list)


def split_stderr(text: str) -> Stderr:
    """Which stderr lines are what: ``teleoplog: warning:`` lines come from warnings (a log
    read in part), ``Usage:``/``Try`` from click's usage errors; the rest are errors."""
    lines = [line for line in text.splitlines() if line.strip()]
    warnings = [line for line in lines if line.startswith("teleoplog: warning: ")]
    usage = [line for line in lines if line.startswith(("Usage: ", "Try '"))]
    errors = [line for line in lines if line not in warnings and line not in usage]
    return Stderr(errors, warnings, usage)


def assert_one_error_line(stderr: str) -> str:
    """Exactly one error line, prefixed as the CLI does, and no traceback; returns it."""
    assert "Traceback" not in stderr, stderr
    parts = split_stderr(stderr)
    assert len(parts.errors) == 1, stderr
    line = parts.errors[0]
    assert line.startswith(("teleoplog: error: ", "Error: ")), stderr
    assert len(line.split(": ", 1)[1].strip()) > 5, stderr
    return line


def no_outputs(*paths: Path) -> bool:
    """None of the paths exists as a file, nor any .partial file or log under a folder."""
    for path in paths:
        if path.is_dir():
            if any(path.rglob("*.mcap")) or any(path.rglob("*.partial")):
                return False
        elif path.exists() or leftover_partials(path):
            return False
    return True


# -- operator logs -----------------------------------------------------------------------
def write_reference_log(path: Path, stamps: np.ndarray, values: np.ndarray,
                        names=REFERENCE_CHANNELS, topic: str = OPERATOR_REFERENCE,
                        log_times: np.ndarray | None = None, metadata: dict | None = None,
                        chunk_size: int = CHUNK_BYTES) -> Path:
    with LogWriter(path, chunk_size=chunk_size, metadata=metadata or {}) as writer:
        for i, (stamp, row) in enumerate(zip(np.asarray(stamps).tolist(), values, strict=True)):
            log_time = None if log_times is None else int(log_times[i])
            writer.write_reference(topic, stamp, names, row, log_time)
    return path


def make_bad_logs(folder: Path) -> dict[str, Path]:
    """One operator log per kind of bad input (and a good one), named by the kind."""
    folder.mkdir(parents=True, exist_ok=True)
    reader = LogReader(TEST_LOG)
    columns = reader.columns(OPERATOR_REFERENCE)
    stamps, values = columns.stamps_ns, columns.values
    meta = {DEMONSTRATION: reader.metadata()[DEMONSTRATION]}
    logs: dict[str, Path] = {}

    def log(name: str, stamps=stamps, values=values, **options) -> None:
        options.setdefault("metadata", meta)
        logs[name] = write_reference_log(folder / f"{name}.mcap", stamps, values, **options)

    log("good")
    (folder / "not_mcap.mcap").write_text("time,x\n0,1\n")
    logs["not_mcap"] = folder / "not_mcap.mcap"
    good = logs["good"].read_bytes()
    (folder / "header_cut.mcap").write_bytes(good[:20])
    logs["header_cut"] = folder / "header_cut.mcap"
    (folder / "truncated.mcap").write_bytes(good[: len(good) * 2 // 3])
    logs["truncated"] = folder / "truncated.mcap"
    damaged = bytearray(good)
    middle = chunk_offsets(good)[len(chunk_offsets(good)) // 2]
    damaged[middle + 100] ^= 0x5A  # one byte flipped inside a chunk's compressed records
    (folder / "damaged.mcap").write_bytes(bytes(damaged))
    logs["damaged"] = folder / "damaged.mcap"
    log("empty", stamps[:0], values[:0])
    log("missing_topic", topic="/operator/somewhere_else")
    with LogWriter(folder / "wrong_schema.mcap", metadata=meta) as writer:
        for stamp in stamps[:100].tolist():  # a point is no named vector
            writer.write(OPERATOR_REFERENCE, t.POINT_STAMPED, m.point_stamped(stamp, (0, 0, 0)),
                         stamp)
    logs["wrong_schema"] = folder / "wrong_schema.mcap"
    nan, inf = values.copy(), values.copy()
    nan[200, 3] = np.nan
    inf[300, 5] = -np.inf
    log("nan", values=nan)
    log("inf", values=inf)
    backwards = stamps.copy()
    backwards[150] = backwards[140]
    log("backwards", backwards, log_times=stamps)  # log times in order, header stamps not
    repeated = stamps.copy()
    repeated[150] = repeated[149]
    log("repeated", repeated)
    log("one_sample", stamps[:1], values[:1])
    log("short", stamps[:40], values[:40])  # 0.4 s: shorter than the 1 s recognition window
    log("other_channels", values=values[:, 3:6], names=("a", "b", "c"))  # the right hand's
    log("no_task", metadata={"note": {"what": "no demonstration record"}})
    return logs


def chunk_offsets(data: bytes) -> list[int]:
    """Byte offsets of the chunk records of an MCAP file."""
    import struct

    from mcap.opcode import Opcode

    offsets, at = [], 8
    while at + 9 <= len(data):
        opcode = data[at]
        (length,) = struct.unpack_from("<Q", data, at + 1)
        if opcode == Opcode.CHUNK:
            offsets.append(at)
        if opcode == Opcode.FOOTER:
            break
        at += 9 + length
    return offsets


# -- models ------------------------------------------------------------------------------
def make_models(folder: Path) -> dict[str, Path]:
    """A small real model (two tasks) and broken variants of its file."""
    folder.mkdir(parents=True, exist_ok=True)
    demos = load_demonstrations([SAMPLES / "train" / task for task in MODEL_TASKS])
    good = folder / "model.npz"
    train_model(demos, TrainConfig(segmentation=SegmentationConfig(speed_threshold=0.02))
                ).save(good)
    with np.load(good, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files}
    header = json.loads(str(arrays["header"][()]))
    newer = folder / "newer.npz"
    np.savez(newer, **{**arrays, "header": np.array(json.dumps(
        {**header, "format_version": header["format_version"] + 1}))})
    pickled = folder / "object_array.npz"
    np.savez(pickled, **arrays, extra=np.array([{"run": "os.system"}], dtype=object))
    pickled_header = folder / "object_header.npz"
    np.savez(pickled_header, **{**arrays, "header": np.array([header], dtype=object)})
    not_a_model = folder / "not_a_model.npz"
    not_a_model.write_bytes(b"PK\x03\x04 this is not a zip archive")
    text = folder / "text.npz"
    text.write_text("weights: 1 2 3\n")
    npy = folder / "npy.npz"  # a single .npy array under a model's name
    np.save(npy.with_suffix(".npy"), np.zeros(3))
    npy.with_suffix(".npy").rename(npy)
    pickled_dict = folder / "pickle.npz"
    pickled_dict.write_bytes(pickle.dumps({"header": "teleoplog"}))
    hands_only = folder / "hands_only.npz"  # a real model of the hands' 6 channels
    hands = tuple(c for c in demos[0].channels if "hand" in c)
    train_model([replace(d, values=d.on_channels(hands), channels=hands) for d in demos],
                TrainConfig(segmentation=SegmentationConfig(speed_threshold=0.02))
                ).save(hands_only)
    return {"good": good, "newer": newer, "object_array": pickled,
            "object_header": pickled_header, "not_a_model": not_a_model,
            "text": text, "npy": npy, "pickle": pickled_dict, "hands_only": hands_only}


# -- human (Xsens) and joint logs -----------------------------------------------------------
def write_segment_csv(path: Path, n: int = 60) -> Path:
    """An Xsens pN.csv (161 columns): a standing operator raising the right hand."""
    rows = np.zeros((n, len(XSENS_SEGMENTS), 7))
    for i, name in enumerate(XSENS_SEGMENTS):
        rows[:, i, :3] = STANDING[name]
        rows[:, i, 3] = 180.0 / np.pi  # quaternion w = 1, times 180/pi as MVN exports it
    rows[:, XSENS_SEGMENTS.index("RightHand"), 0] += np.linspace(0.0, 0.2, n)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, rows.reshape(n, -1), delimiter=",")
    return path


def make_human_logs(folder: Path) -> dict[str, Path]:
    """A human (segments) log from the Xsens importer, and broken variants of it."""
    csv = write_segment_csv(folder / "csv" / "p1.csv")
    [good] = import_xsens([csv], folder / "imported", task="raise_hand")
    reader = LogReader(good)
    messages = [(log_time, msg) for _, log_time, msg in reader.messages([OPERATOR_SEGMENTS])]
    logs = {"good": good}

    def variant(name: str, edit) -> None:
        path = folder / f"human_{name}.mcap"
        with LogWriter(path) as writer:
            for i, (log_time, original) in enumerate(messages):
                msg = copy.deepcopy(original)
                edit(i, msg)
                writer.write(OPERATOR_SEGMENTS, t.TF_MESSAGE, msg, log_time)
        logs[name] = path

    def nan(i, msg) -> None:
        if i == 30:
            msg.transforms[10].transform.translation.x = float("nan")

    def backwards(i, msg) -> None:
        if i == 30:
            for tf in msg.transforms:
                tf.header.stamp.sec, tf.header.stamp.nanosec = 0, 5 * MS

    variant("nan", nan)
    variant("backwards", backwards)
    wrong = folder / "human_wrong_schema.mcap"
    write_reference_log(wrong, np.arange(20) * 10 * MS, np.zeros((20, 20)),
                        topic=OPERATOR_SEGMENTS)
    logs["wrong_schema"] = wrong
    return logs


def make_joint_logs(folder: Path) -> dict[str, Path]:
    """JointState logs for `simulate`: the home posture held 0.3 s, and broken variants."""
    folder.mkdir(parents=True, exist_ok=True)
    names = list(HOME_JOINTS)
    home = np.array([HOME_JOINTS[n] for n in names])
    stamps = np.arange(30, dtype=np.int64) * 10 * MS
    logs = {}

    def log(name: str, stamps=stamps, positions=None) -> None:
        positions = np.tile(home, (len(stamps), 1)) if positions is None else positions
        path = folder / f"joints_{name}.mcap"
        with LogWriter(path) as writer:
            for stamp, row in zip(stamps.tolist(), positions, strict=True):
                writer.write_joint_state(ROBOT_JOINT_STATES, stamp, names, row)
        logs[name] = path

    log("good")
    nan = np.tile(home, (len(stamps), 1))
    nan[12, 4] = np.nan
    log("nan", positions=nan)
    backwards = stamps.copy()
    backwards[15] = backwards[10]
    log("backwards", backwards)
    wrong = folder / "joints_wrong_schema.mcap"
    with LogWriter(wrong) as writer:  # the named vector of earlier logs is no JointState
        for stamp in stamps.tolist():
            writer.write(ROBOT_JOINT_STATES, t.REFERENCE_VECTOR,
                         m.reference_vector(stamp, ("a", "b"), np.zeros(2)), stamp)
    logs["wrong_schema"] = wrong
    return logs
