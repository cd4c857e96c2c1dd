"""Demonstration logs: writing generated datasets, finding logs, loading demonstrations."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.data.demonstration import Demonstration
from teleoplog.data.synth import SynthDemo, dataset_specs, synthesize
from teleoplog.errors import LogFormatError, TeleoplogError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.provenance import PROVENANCE, provenance

DEMONSTRATION = "demonstration"
"""Metadata record naming a log's dataset, task, split and repetition."""


def write_demonstration(path: Path, demo: SynthDemo, seed: int) -> Path:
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
    meta = {DEMONSTRATION: info, PROVENANCE: provenance("record synth", config, seed=seed)}
    with LogWriter(path, metadata=meta) as writer:
        for stamp, row in zip(demo.stamps_ns.tolist(), demo.values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, REFERENCE_CHANNELS, row)
    return path


def write_dataset(dataset: str, out_dir: Path, seed: int = 0) -> list[Path]:
    """Generate a whole dataset into ``out_dir/<split>/<task>/<n>.mcap``."""
    written = []
    for spec in dataset_specs(dataset):
        demo = synthesize(spec, seed)
        written.append(write_demonstration(out_dir / spec.relative_path, demo, seed))
    return written


def find_logs(paths: Iterable[Path | str]) -> list[Path]:
    """MCAP files named directly or found (recursively, sorted) in the folders given."""
    found: list[Path] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            logs = sorted(p for p in path.rglob("*.mcap") if p.is_file())
            if not logs:
                raise TeleoplogError(f"no .mcap logs in folder {path}")
            found.extend(logs)
        elif path.exists():
            found.append(path)
        else:
            raise TeleoplogError(f"no such file or folder: {path}")
    return found


def load_demonstration(path: Path, topic: str = OPERATOR_REFERENCE,
                       task: str | None = None) -> Demonstration:
    """Read one demonstration log (task from its metadata unless given)."""
    reader = LogReader(path)
    columns = reader.columns(topic)
    info = reader.metadata().get(DEMONSTRATION, {})
    label = task or info.get("task")
    if not label:
        raise LogFormatError(f"{path}: no task in its metadata; give the task name")
    if len(columns.stamps_ns) < 2:
        raise LogFormatError(f"{path}: topic {topic} has fewer than 2 samples")
    return Demonstration(columns.stamps_ns, columns.values, columns.names, label,
                         str(path), dict(info))


def load_demonstrations(paths: Sequence[Path | str], topic: str = OPERATOR_REFERENCE,
                        task: str | None = None) -> list[Demonstration]:
    """Every demonstration in the files and folders given."""
    return [load_demonstration(p, topic, task) for p in find_logs(paths)]
