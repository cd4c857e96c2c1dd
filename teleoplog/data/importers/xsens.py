"""Xsens MVN segment poses (CSV) as the human-side stream ``/operator/segments``.

The file (``pN.csv`` of the ProMP library's demos) has no header and 161 columns per
sample: the 23 MVN segments in their standard order, each as position x, y, z (m,
world frame, z up) then the orientation quaternion (w, x, y, z) multiplied by 180/pi.
Each sample becomes one tf2_msgs/TFMessage with a TransformStamped per segment, parent
``world``, child the segment name, the quaternion normalised to unit length. The
sample rate is not in the file: it is an option (100 Hz by default, Appendix III).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.data.demo_logs import demonstration_writer
from teleoplog.data.files import expand_files
from teleoplog.data.importers.csv_common import read_numeric_csv
from teleoplog.data.importers.layout import (
    DEFAULT_RATE_HZ,
    check_rate,
    check_split,
    log_path,
    natural_key,
    number_within_groups,
    sample_stamps_ns,
    task_label,
)
from teleoplog.errors import ImportFormatError
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.topics import OPERATOR_SEGMENTS
from teleoplog.provenance import provenance

XSENS_SEGMENTS: tuple[str, ...] = (
    "Pelvis", "L5", "L3", "T12", "T8", "Neck", "Head",
    "RightShoulder", "RightUpperArm", "RightForeArm", "RightHand",
    "LeftShoulder", "LeftUpperArm", "LeftForeArm", "LeftHand",
    "RightUpperLeg", "RightLowerLeg", "RightFoot", "RightToe",
    "LeftUpperLeg", "LeftLowerLeg", "LeftFoot", "LeftToe",
)
"""The 23 segments of the MVN model, in the order of the file's column blocks."""
VALUES_PER_SEGMENT = 7
"""Position x, y, z then quaternion w, x, y, z."""
SEGMENT_COLUMNS = len(XSENS_SEGMENTS) * VALUES_PER_SEGMENT
WORLD_FRAME = "world"
MIN_QUATERNION_NORM = 1e-9


@dataclass(frozen=True)
class XsensTake:
    """One recording: segment positions (m) and unit quaternions at ``stamps_ns``."""

    source: Path
    stamps_ns: np.ndarray
    positions: np.ndarray
    """``[T, 23, 3]`` in the world frame."""
    quaternions_wxyz: np.ndarray
    """``[T, 23, 4]``, unit norm, scalar first."""

    @property
    def segments(self) -> tuple[str, ...]:
        """Segment names, the second axis of the arrays."""
        return XSENS_SEGMENTS


def read_xsens_segments(path: Path | str, rate_hz: float = DEFAULT_RATE_HZ) -> XsensTake:
    """Parse one segment-pose CSV (161 columns); ImportFormatError on any other layout."""
    check_rate(rate_hz)
    path = Path(path)
    try:
        table = read_numeric_csv(path, SEGMENT_COLUMNS)
    except ImportFormatError as error:
        if path.is_file() and "columns, expected" in str(error):
            raise ImportFormatError(
                f"{error} (23 segments x 7: position xyz, quaternion wxyz); "
                "a 66-column N.csv holds joint angles, not segment poses") from None
        raise
    blocks = table.reshape(len(table), len(XSENS_SEGMENTS), VALUES_PER_SEGMENT)
    # Scaled by the largest component first, so that huge values (1e154 and up) cannot
    # overflow the norm into infinity and normalise to a zero quaternion.
    largest = np.abs(blocks[:, :, 3:]).max(axis=2, keepdims=True)
    quaternions = blocks[:, :, 3:] / np.where(largest > 0, largest, 1.0)
    with np.errstate(over="ignore"):  # an infinite norm only has to pass the minimum
        norms = np.linalg.norm(quaternions, axis=2, keepdims=True) * np.where(largest > 0,
                                                                              largest, 1.0)
    bad = np.argwhere(norms[:, :, 0] < MIN_QUATERNION_NORM)
    if bad.size:
        row, segment = bad[0]
        raise ImportFormatError(f"{path}: row {row + 1}: the {XSENS_SEGMENTS[segment]} "
                                "quaternion is zero")
    unit = quaternions / np.linalg.norm(quaternions, axis=2, keepdims=True)
    return XsensTake(path, sample_stamps_ns(len(table), rate_hz),
                     np.ascontiguousarray(blocks[:, :, :3]), unit)


def segment_message(stamp_ns: int, positions: np.ndarray, quaternions_wxyz: np.ndarray):
    """tf2_msgs/TFMessage of one sample: world -> each segment."""
    return m.tf_message([
        m.transform_stamped(stamp_ns, WORLD_FRAME, name, xyz, (q[1], q[2], q[3], q[0]))
        for name, xyz, q in zip(XSENS_SEGMENTS, positions, quaternions_wxyz, strict=True)
    ])


def segment_files(sources: Sequence[Path | str]) -> list[Path]:
    """The files given, with each folder replaced by its ``p*.csv`` files (natural order)."""
    files = expand_files(sources, "p*.csv", "segment files (pN.csv)", ImportFormatError,
                         sort_key=natural_key)
    if not files:
        raise ImportFormatError("no Xsens files given")
    return files


def import_xsens(
    sources: Sequence[Path | str],
    out_dir: Path | str,
    *,
    rate_hz: float = DEFAULT_RATE_HZ,
    task: str | None = None,
    split: str = "train",
) -> list[Path]:
    """Convert segment-pose CSVs into ``out_dir/<split>/<task>/<n>.mcap`` logs.

    ``task`` defaults to each file's folder name (as a task label); ``n`` numbers the
    files of one task in natural order (p2 before p10). Every file is read and checked
    before the first log is written.
    """
    check_split(split)
    check_rate(rate_hz)
    files = sorted(segment_files(sources), key=lambda p: natural_key(p.resolve()))
    takes = [read_xsens_segments(p, rate_hz) for p in files]
    tasks = [task_label(task) if task else task_label(p.resolve().parent.name) for p in files]
    written = []
    for take, label, repetition in zip(takes, tasks, number_within_groups(tasks), strict=True):
        info = {
            "dataset": "xsens", "task": label, "split": split, "repetition": str(repetition),
            "rate_hz": f"{rate_hz:g}", "source": take.source.name,
            "segments": list(XSENS_SEGMENTS), "frame": WORLD_FRAME,
        }
        made_by = provenance("import xsens", {"rate_hz": rate_hz, "task": label,
                                              "split": split}, inputs=[take.source])
        path = log_path(Path(out_dir), split, label, repetition)
        with demonstration_writer(path, info, made_by) as writer:
            for stamp, xyz, quat in zip(take.stamps_ns.tolist(), take.positions,
                                        take.quaternions_wxyz, strict=True):
                writer.write(OPERATOR_SEGMENTS, t.TF_MESSAGE, segment_message(stamp, xyz, quat),
                             stamp)
        written.append(path)
    return written
