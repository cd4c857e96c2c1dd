"""Demonstration logs: writing generated datasets, finding logs, loading demonstrations."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.demonstration import Demonstration
from teleoplog.data.files import expand_files, find_logs  # noqa: F401 (find_logs: re-exported)
from teleoplog.data.synth import SynthDemo, dataset_specs, synthesize
from teleoplog.data.variability import HUMAN
from teleoplog.errors import ConfigError, LogFormatError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import types as t
from teleoplog.log.time_base import SYNTHETIC_TIME_BASE, TimeBase, for_output_of
from teleoplog.log.topics import OPERATOR_REFERENCE, OPERATOR_SEGMENTS
from teleoplog.provenance import PROVENANCE, provenance

DEMONSTRATION = "demonstration"
"""Metadata record naming a log's dataset, task, split and repetition."""


def demonstration_writer(path: Path, info: Mapping[str, Any], made_by: Mapping[str, Any],
                         time_base: TimeBase = SYNTHETIC_TIME_BASE) -> LogWriter:
    """A LogWriter for one demonstration: its ``demonstration`` and ``provenance`` records.

    ``info`` names the demonstration (dataset, task, split, repetition, rate_hz and
    whatever its source adds); ``made_by`` is a :func:`teleoplog.provenance.provenance`
    record; ``time_base`` what its stamps are relative to (the synthetic epoch, or
    ``RECORDED_TIME_BASE`` for absolute stamps). Use as a context manager: the log appears
    at ``path`` only when complete.
    """
    return LogWriter(path, metadata={DEMONSTRATION: info, PROVENANCE: made_by},
                     time_base=time_base)


def write_reference_demonstration(
    path: Path,
    stamps_ns: np.ndarray,
    values: np.ndarray,
    channels: Sequence[str],
    info: Mapping[str, Any],
    made_by: Mapping[str, Any],
) -> Path:
    """Write a demonstration as the ``/operator/reference`` stream on named channels."""
    if len(stamps_ns) != len(values):
        raise ValueError(f"{len(stamps_ns)} stamps for {len(values)} rows of values")
    first = int(stamps_ns[0]) if len(stamps_ns) else None
    with demonstration_writer(path, info, made_by, for_output_of(None, first)) as writer:
        for stamp, row in zip(np.asarray(stamps_ns).tolist(), values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, channels, row)
    return path


def write_demonstration(path: Path, demo: SynthDemo, seed: int, variability: str = HUMAN) -> Path:
    """Write one generated demonstration as an MCAP log."""
    spec = demo.spec
    info = {
        "dataset": spec.dataset, "task": spec.task, "split": spec.split,
        "repetition": str(spec.repetition), "obstacle": spec.obstacle,
        "goal_offset": list(spec.goal_offset), "seed": str(seed),
        "rate_hz": "100", "onset_s": f"{demo.onset_s:.4f}",
        "motion_duration_s": f"{demo.motion_duration_s:.4f}",
    }
    config = {"dataset": spec.dataset, "task": spec.task, "split": spec.split,
              "repetition": spec.repetition}
    if variability != HUMAN:
        info["variability"] = variability
        config["variability"] = variability
    return write_reference_demonstration(path, demo.stamps_ns, demo.values, REFERENCE_CHANNELS,
                                         info, provenance("record synth", config, seed=seed))


def write_dataset(dataset: str, out_dir: Path, seed: int = 0,
                  variability: str = HUMAN) -> list[Path]:
    """Generate a whole dataset into ``out_dir/<split>/<task>/<n>.mcap`` (``variability``:
    :mod:`teleoplog.data.variability`)."""
    if not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"the seed must be a whole number >= 0, got {seed!r}")
    written = []
    for spec in dataset_specs(dataset):
        demo = synthesize(spec, seed, variability=variability)
        written.append(write_demonstration(out_dir / spec.relative_path, demo, seed,
                                           variability))
    return written


def load_demonstration(path: Path, topic: str = OPERATOR_REFERENCE,
                       task: str | None = None) -> Demonstration:
    """Read one demonstration log (task from its metadata unless given)."""
    reader = LogReader(path)
    if topic not in reader.topics() and OPERATOR_SEGMENTS in reader.topics():
        raise LogFormatError(f"{path} is a human motion log (topic {OPERATOR_SEGMENTS}), "
                             f"not robot references ({topic}): run `teleoplog retarget` first")
    reader.expect_type(topic, *t.NAMED_VECTOR_TYPES)
    columns = reader.columns(topic)
    info = reader.metadata().get(DEMONSTRATION, {})
    label = task or info.get("task")
    if not label:
        raise LogFormatError(f"{path}: no task in its metadata; give it with --task")
    if len(columns.stamps_ns) < 2:
        raise LogFormatError(f"{path}: topic {topic} has fewer than 2 samples")
    return Demonstration(columns.stamps_ns, columns.values, columns.names, label,
                         str(path), dict(info))


def load_demonstrations(paths: Sequence[Path | str], topic: str = OPERATOR_REFERENCE,
                        task: str | None = None) -> list[Demonstration]:
    """Every demonstration in the files and folders given."""
    return [load_demonstration(p, topic, task) for p in find_logs(paths)]
