"""The paper's public dataset (AndyData-lab-prescientTeleopICub, Zenodo 5913573), both ways.

The dataset cannot be fetched here, so its column layout is an explicit assumption
(docs/importers.md), which :func:`write_andydata_layout` writes and
:func:`read_andydata` reads back::

    <root>/datasetMultipleTasks|datasetObstacles|datasetGoals/<Task>/
        N.csv    the 11 postural channels (POSTURE_CHANNELS order), rad (deg with --degrees)
        pN.csv   7 columns: waist z, right hand x y z, left hand x y z, m
        cN.csv   centre-of-mass ground projection x, y (a third column, z, is ignored), m

one row per sample at 100 Hz, no header, no time column. Together the three files are
the 20 channels of the whole-body reference (Appendix II). A task folder may instead
hold ``train/`` and ``test/`` subfolders with those files; their split then wins over
the ``split`` and ``test_last`` options.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.data.demo_logs import DEMONSTRATION, find_logs, write_reference_demonstration
from teleoplog.data.importers.csv_common import read_numeric_csv, write_numeric_csv
from teleoplog.data.importers.layout import (
    DEFAULT_RATE_HZ,
    SPLITS,
    check_rate,
    check_split,
    log_path,
    number_within_groups,
    sample_stamps_ns,
    task_label,
)
from teleoplog.errors import ConfigError, ImportFormatError, LogFormatError
from teleoplog.log import LogReader
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.provenance import provenance
from teleoplog.timebase import NS_PER_S

DATASET_FOLDERS: dict[str, str] = {
    "datasetMultipleTasks": "multiple-tasks",
    "datasetObstacles": "obstacles",
    "datasetGoals": "goals",
}
"""Folder of each of the paper's three datasets (Table I) -> teleoplog's dataset name."""
FOLDER_OF_DATASET = {name: folder for folder, name in DATASET_FOLDERS.items()}

POSTURE_COLUMNS: tuple[str, ...] = POSTURE_CHANNELS
"""``N.csv``: neck pitch, yaw; torso pitch, roll, yaw; right then left shoulder yaw,
elbow, wrist prosupination."""
CARTESIAN_COLUMNS: tuple[str, ...] = (
    "waist_z", "r_hand_x", "r_hand_y", "r_hand_z", "l_hand_x", "l_hand_y", "l_hand_z",
)
"""``pN.csv``: waist height, right hand, left hand positions (m, world frame)."""
COM_COLUMNS: tuple[str, ...] = ("com_x", "com_y")
"""``cN.csv``: centre-of-mass ground projection (m); an optional third column is com z."""

_FILE_NAME = re.compile(r"(?P<kind>[pc]?)(?P<n>\d+)\.csv")
_KIND_OF_PREFIX = {"": "posture", "p": "cartesian", "c": "com"}


@dataclass(frozen=True)
class AndyDemo:
    """One demonstration read from the dataset: 20 reference channels at a fixed rate."""

    dataset: str
    task: str
    source_task: str
    split: str
    number: int
    """The N of its file names."""
    files: tuple[Path, Path, Path]
    """``N.csv``, ``pN.csv``, ``cN.csv``."""
    stamps_ns: np.ndarray
    values: np.ndarray
    """``[T, 20]`` on REFERENCE_CHANNELS, rad and m."""


@dataclass(frozen=True)
class _DemoFiles:
    dataset: str
    source_task: str
    split: str | None
    number: int
    files: tuple[Path, Path, Path]


# -- reading ---------------------------------------------------------------------------
def dataset_folders(sources: Sequence[Path | str]) -> list[tuple[str, Path]]:
    """``(dataset, folder)`` of every dataset folder named or held by the sources."""
    found: list[tuple[str, Path]] = []
    for raw in sources:
        source = Path(raw)
        if not source.exists():
            raise ImportFormatError(f"no such folder: {source}")
        if not source.is_dir():
            raise ImportFormatError(f"{source} is a file; give the dataset folder")
        if source.name in DATASET_FOLDERS:
            found.append((DATASET_FOLDERS[source.name], source))
            continue
        children = sorted(p for p in source.iterdir() if p.is_dir() and p.name[0] not in "._")
        inner = [p for p in children if p.name in DATASET_FOLDERS]
        unknown = [p.name for p in children if p.name.startswith("dataset") and p not in inner]
        if unknown or not inner:
            what = f"folder {unknown[0]!r} in {source}" if unknown else f"folder {source.name!r}"
            raise ImportFormatError(
                f"unknown dataset {what}: expected {', '.join(DATASET_FOLDERS)} "
                "(or a folder holding them)")
        found.extend((DATASET_FOLDERS[p.name], p) for p in inner)
    names = [name for name, _ in found]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ImportFormatError(f"dataset {repeated[0]} is given twice")
    return found


def _demo_files(folder: Path, dataset: str, source_task: str,
                split: str | None) -> list[_DemoFiles]:
    """The complete (N, pN, cN) triples of one folder; a lone file is an error."""
    triples: dict[int, dict[str, Path]] = {}
    for path in sorted(folder.iterdir()):
        match = _FILE_NAME.fullmatch(path.name)
        if match and path.is_file():
            kind = _KIND_OF_PREFIX[match.group("kind")]
            triples.setdefault(int(match.group("n")), {})[kind] = path
    demos = []
    for number in sorted(triples):
        files = triples[number]
        missing = [f"{prefix}{number}.csv" for prefix, kind in _KIND_OF_PREFIX.items()
                   if kind not in files]
        if missing:
            raise ImportFormatError(
                f"{folder}: demonstration {number} lacks {', '.join(missing)}")
        demos.append(_DemoFiles(dataset, source_task, split, number,
                                (files["posture"], files["cartesian"], files["com"])))
    return demos


def _task_demos(task_folder: Path, dataset: str) -> list[_DemoFiles]:
    split_folders = [task_folder / s for s in SPLITS if (task_folder / s).is_dir()]
    demos = _demo_files(task_folder, dataset, task_folder.name, None)
    if split_folders:
        if demos:
            raise ImportFormatError(
                f"{task_folder} has both demonstration files and train/test subfolders")
        for folder in split_folders:
            demos += _demo_files(folder, dataset, task_folder.name, folder.name)
    if not demos:
        raise ImportFormatError(
            f"no demonstrations (N.csv, pN.csv, cN.csv) in folder {task_folder}")
    return demos


def _assign_splits(demos: list[_DemoFiles], split: str, test_last: int | None) -> list[str]:
    """Split of each demonstration of one task (file order): subfolder, last k, or ``split``."""
    flat = [i for i, d in enumerate(demos) if d.split is None]
    splits = [d.split or split for d in demos]
    if test_last is not None and flat:
        for i in flat[max(len(flat) - test_last, 0):]:
            splits[i] = "test"
        for i in flat[:max(len(flat) - test_last, 0)]:
            splits[i] = "train"
    return splits


def _read_values(files: tuple[Path, Path, Path], degrees: bool) -> np.ndarray:
    posture = read_numeric_csv(files[0], len(POSTURE_COLUMNS))
    cartesian = read_numeric_csv(files[1], len(CARTESIAN_COLUMNS))
    com = read_numeric_csv(files[2], (len(COM_COLUMNS), len(COM_COLUMNS) + 1))
    lengths = {len(posture), len(cartesian), len(com)}
    if len(lengths) > 1:
        raise ImportFormatError(
            f"{files[0].parent}: {files[0].name}, {files[1].name} and {files[2].name} have "
            f"{len(posture)}, {len(cartesian)} and {len(com)} rows; they must be equal")
    if len(posture) < 2:
        raise ImportFormatError(f"{files[0]}: a demonstration needs at least 2 samples")
    if degrees:
        posture = np.deg2rad(posture)
    by_name = dict(zip(POSTURE_COLUMNS, posture.T, strict=True))
    by_name.update(zip(CARTESIAN_COLUMNS, cartesian.T, strict=True))
    by_name.update(zip(COM_COLUMNS, com[:, :len(COM_COLUMNS)].T, strict=True))
    return np.stack([by_name[c] for c in REFERENCE_CHANNELS], axis=1)


def read_andydata(
    sources: Sequence[Path | str],
    *,
    split: str = "train",
    test_last: int | None = None,
    degrees: bool = False,
    rate_hz: float = DEFAULT_RATE_HZ,
) -> list[AndyDemo]:
    """Every demonstration of the dataset folders given, checked and in robot units.

    ``split`` labels every demonstration of a flat task folder; ``test_last=k`` makes
    the last k of each task (by file number) the test set and the others the training
    set. Folders ``<Task>/train/`` and ``<Task>/test/`` give their own split.
    """
    check_split(split)
    check_rate(rate_hz)
    if test_last is not None and test_last < 0:
        raise ConfigError(f"test_last must be 0 or more, got {test_last}")
    demos: list[AndyDemo] = []
    for dataset, folder in dataset_folders(sources):
        tasks = sorted(p for p in folder.iterdir() if p.is_dir() and p.name[0] not in "._")
        if not tasks:
            raise ImportFormatError(f"no task folders in dataset folder {folder}")
        for task_folder in tasks:
            files = _task_demos(task_folder, dataset)
            for entry, entry_split in zip(files, _assign_splits(files, split, test_last),
                                          strict=True):
                values = _read_values(entry.files, degrees)
                demos.append(AndyDemo(dataset, task_label(task_folder.name), task_folder.name,
                                      entry_split, entry.number, entry.files,
                                      sample_stamps_ns(len(values), rate_hz), values))
    return demos


def import_andydata(
    sources: Sequence[Path | str],
    out_dir: Path | str,
    *,
    split: str = "train",
    test_last: int | None = None,
    degrees: bool = False,
    rate_hz: float = DEFAULT_RATE_HZ,
) -> list[Path]:
    """Convert the dataset into ``out_dir/<split>/<task>/<n>.mcap`` logs.

    Everything is read and checked before the first log is written. When the sources
    hold several datasets, each goes to ``out_dir/<dataset>/``.
    """
    demos = read_andydata(sources, split=split, test_last=test_last, degrees=degrees,
                          rate_hz=rate_hz)
    nested = len({d.dataset for d in demos}) > 1
    order = sorted(range(len(demos)), key=lambda i: (demos[i].dataset, demos[i].task,
                                                     SPLITS.index(demos[i].split),
                                                     demos[i].number))
    repetitions = number_within_groups([(demos[i].dataset, demos[i].task, demos[i].split)
                                        for i in order])
    config = {"split": split, "test_last": test_last, "degrees": degrees, "rate_hz": rate_hz}
    written = []
    for i, repetition in zip(order, repetitions, strict=True):
        demo = demos[i]
        path = log_path(Path(out_dir), demo.split, demo.task, repetition,
                        demo.dataset if nested else None)
        info = {
            "dataset": demo.dataset, "task": demo.task, "split": demo.split,
            "repetition": str(repetition), "rate_hz": f"{rate_hz:g}",
            "source": "andydata", "source_task": demo.source_task,
            "source_number": str(demo.number), "posture_units": "deg" if degrees else "rad",
        }
        made_by = provenance("import andydata", {**config, "dataset": demo.dataset,
                                                 "task": demo.task}, inputs=demo.files)
        written.append(write_reference_demonstration(path, demo.stamps_ns, demo.values,
                                                     REFERENCE_CHANNELS, info, made_by))
    return written


# -- writing ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _LogEntry:
    dataset: str
    task: str
    split: str
    repetition: int
    values: np.ndarray


def _log_entry(path: Path, dataset: str | None, rate_hz: float) -> _LogEntry:
    reader = LogReader(path)
    columns = reader.columns(OPERATOR_REFERENCE)
    try:
        values = columns.select(REFERENCE_CHANNELS)
    except KeyError as error:
        raise LogFormatError(f"{path}: {OPERATOR_REFERENCE} {error.args[0]}") from None
    info = reader.metadata().get(DEMONSTRATION, {})
    name = dataset or info.get("dataset")
    if name not in FOLDER_OF_DATASET:
        raise LogFormatError(f"{path}: dataset {name!r} is none of "
                             f"{', '.join(FOLDER_OF_DATASET)}; give the dataset")
    task, split = info.get("task"), info.get("split", "train")
    if not task:
        raise LogFormatError(f"{path}: no task in its demonstration metadata")
    if task != task_label(task):  # the task names a folder: a plain label, never a path
        raise LogFormatError(f"{path}: task {task!r} in its metadata is not a plain name "
                             f"(such as {task_label(task)!r})")
    if split not in SPLITS:
        raise LogFormatError(f"{path}: split {split!r} in its metadata is not train or test")
    stamps = columns.stamps_ns - columns.stamps_ns[0] if len(values) else columns.stamps_ns
    expected = sample_stamps_ns(len(values), rate_hz)
    if np.any(np.abs(stamps - expected) > NS_PER_S / rate_hz / 10):
        raise LogFormatError(f"{path}: {OPERATOR_REFERENCE} is not sampled at {rate_hz:g} Hz")
    try:
        repetition = int(info.get("repetition", 0))
    except ValueError:
        raise LogFormatError(f"{path}: repetition {info.get('repetition')!r} in its metadata "
                             "is not a number") from None
    return _LogEntry(name, task, split, repetition, values)


def write_andydata_layout(
    logs: Iterable[Path | str],
    out_dir: Path | str,
    *,
    dataset: str | None = None,
    degrees: bool = False,
    split_folders: bool = False,
    rate_hz: float = DEFAULT_RATE_HZ,
) -> list[Path]:
    """Write demonstration logs in the dataset's CSV layout; returns the ``N.csv`` paths.

    Each log goes to ``out_dir/<datasetFolder>/<task>/{N,pN,cN}.csv`` with N from 1 per
    task, training demonstrations first (by repetition), then test ones; with
    ``split_folders`` to ``<task>/<split>/`` with N from 1 per split. The dataset comes
    from each log's ``demonstration`` metadata unless ``dataset`` is given.
    """
    entries = [_log_entry(Path(p), dataset, rate_hz) for p in logs]
    if not entries:
        raise LogFormatError("no logs to write")
    entries.sort(key=lambda e: (e.dataset, e.task, SPLITS.index(e.split), e.repetition))
    groups = [(e.dataset, e.task, e.split if split_folders else "") for e in entries]
    numbers = [n + 1 for n in number_within_groups(groups)]
    columns = {name: i for i, name in enumerate(REFERENCE_CHANNELS)}
    written = []
    for entry, number in zip(entries, numbers, strict=True):
        folder = Path(out_dir) / FOLDER_OF_DATASET[entry.dataset] / entry.task
        if split_folders:
            folder = folder / entry.split
        posture = entry.values[:, [columns[c] for c in POSTURE_COLUMNS]]
        write_numeric_csv(folder / f"{number}.csv", np.rad2deg(posture) if degrees else posture)
        write_numeric_csv(folder / f"p{number}.csv",
                          entry.values[:, [columns[c] for c in CARTESIAN_COLUMNS]])
        write_numeric_csv(folder / f"c{number}.csv",
                          entry.values[:, [columns[c] for c in COM_COLUMNS]])
        written.append(folder / f"{number}.csv")
    return written


def export_andydata(dataset_dir: Path | str, out: Path | str, **options) -> list[Path]:
    """Write every log found under ``dataset_dir`` in the dataset's CSV layout under ``out``.

    ``options`` are those of :func:`write_andydata_layout`.
    """
    return write_andydata_layout(find_logs([dataset_dir]), out, **options)
