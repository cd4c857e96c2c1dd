"""Test motions for the evaluation: a log's non-delayed trajectory, its task, its onset and end.

The onset and end are found on the operator's own (non-delayed) trajectory by the model's
segmentation (the detector that cut the training demonstrations, Appendix IV-C), so that
time zero of a test motion means what phase zero of the ProMPs means.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.data.demo_logs import find_logs, load_demonstration
from teleoplog.data.tasks import BOTTLE_REACHING, BOX_HANDLING, scenario_of
from teleoplog.errors import ConfigError
from teleoplog.promp.segmentation import SegmentationConfig, detect_motion
from teleoplog.timebase import NS_PER_S

__all__ = ["ALL", "BOTTLE_REACHING", "BOX_HANDLING", "GROUPINGS", "EvalMotion",
           "load_test_motions", "scenario_of"]

ALL = "all"
"""The scenario that pools every motion."""
GROUPINGS = ("scenario", "task", "none")


@dataclass(frozen=True)
class EvalMotion:
    """One test log: the whole non-delayed trajectory and where its motion is."""

    source: Path
    task: str
    stamps_ns: np.ndarray
    """int64 [T]: the log's sample stamps."""
    values: np.ndarray
    """float64 [T, C] on ``channels``."""
    channels: tuple[str, ...]
    onset: int
    """Index of the motion's first sample."""
    end: int
    """Index of the motion's last sample (inclusive)."""

    def group(self, grouping: str) -> str:
        """The table row group: the scenario, the task or everything."""
        if grouping == "task":
            return self.task
        if grouping == "none":
            return ALL
        return scenario_of(self.task)

    @property
    def times_s(self) -> np.ndarray:
        """Seconds since the onset of every sample of the log (negative before it)."""
        return (self.stamps_ns - self.stamps_ns[self.onset]).astype(np.float64) / NS_PER_S

    @property
    def duration_s(self) -> float:
        """Onset to end."""
        return float(self.stamps_ns[self.end] - self.stamps_ns[self.onset]) / NS_PER_S

    def segment(self) -> tuple[np.ndarray, np.ndarray]:
        """(seconds since onset [n], values [n, C]) from the onset to the end."""
        return self.times_s[self.onset:self.end + 1], self.values[self.onset:self.end + 1]


def _round_robin(motions: list[EvalMotion], limit: int) -> list[EvalMotion]:
    """At most ``limit`` motions taken in turn from each task (so every task stays in)."""
    by_task: dict[str, list[EvalMotion]] = {}
    for motion in motions:
        by_task.setdefault(motion.task, []).append(motion)
    chosen: list[EvalMotion] = []
    queues = [list(v) for _, v in sorted(by_task.items())]
    while len(chosen) < limit and any(queues):
        for queue in queues:
            if queue and len(chosen) < limit:
                chosen.append(queue.pop(0))
    return sorted(chosen, key=lambda m: str(m.source))


def load_test_motions(paths: Sequence[Path | str], channels: Sequence[str],
                      segmentation: SegmentationConfig,
                      limit: int | None = None) -> tuple[list[EvalMotion], list[str]]:
    """The test motions of the logs and folders given, and notes on the logs left out.

    A log is left out (with a note) when no motion is detected in it. ``limit`` keeps at
    most that many, taken in turn from each task.
    """
    if limit is not None and limit < 1:
        raise ConfigError(f"--limit must be at least 1 (got {limit})")
    channels = tuple(channels)
    motions, notes = [], []
    for path in find_logs(paths):
        demo = load_demonstration(path)
        position = {c: i for i, c in enumerate(demo.channels)}
        missing = [c for c in channels if c not in position]
        if missing:
            raise ConfigError(f"{path}: the log lacks the model's channels "
                              f"{', '.join(missing)}")
        values = demo.values[:, [position[c] for c in channels]]
        bounds = detect_motion(demo.stamps_ns, values, channels, segmentation)
        if bounds is None or bounds[1] - bounds[0] < 10:
            notes.append(f"{path}: no motion detected, left out")
            continue
        motions.append(EvalMotion(Path(path), demo.task, np.asarray(demo.stamps_ns, np.int64),
                                  values, channels, bounds[0], bounds[1]))
    if not motions:
        raise ConfigError("no test motion to evaluate (no motion detected in the logs)")
    if limit is not None and limit < len(motions):
        motions = _round_robin(motions, limit)
    return motions, notes
