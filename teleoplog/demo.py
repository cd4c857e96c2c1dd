"""`teleoplog demo`: train on the sample logs, replay the test motions with and without
compensation at the paper's delays, and summarise as in Table S2."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog import strict_json
from teleoplog.analysis.tables import table_s2
from teleoplog.batch import (
    Job,
    JobResult,
    check_workers,
    grouped_by_source,
    plan_jobs,
    run_jobs,
)
from teleoplog.data.demo_logs import find_logs, load_demonstrations, write_dataset
from teleoplog.errors import ConfigError, TeleoplogError
from teleoplog.files.atomic import write_text_atomically
from teleoplog.replay.api import replay_job
from teleoplog.replay.config import ReplayConfig

DEMO_DATASET = "multiple-tasks"
DEMO_RECORDING_TASK = "pick_low"
DEMO_ONSET_SPEED = 0.02
"""m/s: the sample logs' resting hands stay below 1.3 cm/s and every motion passes 2 cm/s
within 0.5 s of its start, so motions are detected from 2 cm/s on (the library's default
too; noisier recordings need more)."""


def sample_logs_dir() -> Path:
    """The sample logs shipped with the source tree."""
    return Path(__file__).resolve().parents[1] / "sample_logs"


def ensure_sample_logs(out: Path) -> Path:
    """The embedded Multiple Tasks logs, or the same logs regenerated (seed 0) under ``out``."""
    embedded = sample_logs_dir() / DEMO_DATASET
    if (embedded / "train").is_dir() and (embedded / "test").is_dir():
        return embedded
    target = out / "sample_logs" / DEMO_DATASET
    if not (target / "test").is_dir():
        write_dataset(DEMO_DATASET, target, seed=0)
    return target


@dataclass
class DemoResult:
    """What the demo produced."""

    model: Path
    table: dict[str, dict[str, Any]]
    recording: Path | None = None
    results: dict[str, list[JobResult]] = field(default_factory=dict)
    recognised: int = 0
    motions: int = 0
    table_vs_operator: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Table S2 against the operator's own stream (the IK's own error included)."""
    undelayed_rms: dict[str, float] = field(default_factory=dict)
    """Per channel: the robot's own error without any delay (zero without the IK)."""


def train_demo_model(logs: Path, out: Path) -> Path:
    """Train the ProMP model on the training split."""
    from teleoplog.promp.segmentation import SegmentationConfig
    from teleoplog.promp.training import TrainConfig, train_model

    out.mkdir(parents=True, exist_ok=True)
    model_path = out / "model.npz"
    demos = load_demonstrations([logs / "train"])
    config = TrainConfig(segmentation=SegmentationConfig(speed_threshold=DEMO_ONSET_SPEED))
    train_model(demos, config).save(model_path)
    return model_path


def run_demo(out: Path, workers: int = 2, seed: int = 0, ik: bool = True,
             progress: Callable[[JobResult], None] | None = None,
             on_stage: Callable[[str, int], None] | None = None,
             preset: str = "default", limit: int | None = None) -> DemoResult:
    """The whole demo; outputs under ``out`` (model, compensated/ and delayed/ replays).

    ``preset``: the replays' options (:meth:`ReplayConfig.preset`); ``limit``: at most that
    many test motions, taken in turn from each task's folder."""
    check_workers(workers)
    if limit is not None and limit < 1:
        raise ConfigError(f"--limit must be at least 1, got {limit}")
    ReplayConfig.preset(preset, seed=seed, ik=ik)  # impossible options fail before any work
    logs = ensure_sample_logs(out)
    if on_stage:
        on_stage("training the ProMPs on the sample training set", 0)
    model = train_demo_model(logs, out)
    tests = _in_turn(find_logs([logs / "test"]), limit)
    jobs: dict[str, list[Job]] = {}
    for predictor, folder in (("promp", "compensated"), ("delayed", "delayed")):
        config = ReplayConfig.preset(preset, predictor=predictor, seed=seed, ik=ik).to_dict()
        jobs[folder] = plan_jobs(tests, [logs / "test"], out / folder,
                                 {"model": str(model), "config": config})
    if on_stage:
        on_stage(f"replaying {len(tests)} test motions with and without compensation",
                 2 * len(tests))
    # A log's two replays in one worker share its non-delayed pass.
    everything = grouped_by_source([*jobs["compensated"], *jobs["delayed"]], workers)
    done = run_jobs(replay_job, everything, workers=workers, force=True, on_result=progress)
    results = {"compensated": done[:len(tests)], "delayed": done[len(tests):]}
    failed = [r for rs in results.values() for r in rs if r.status == "failed"]
    if failed:
        raise TeleoplogError(f"{len(failed)} replays failed; first: {failed[0].job.source}: "
                             f"{failed[0].message}")
    compensated = [r.value for r in results["compensated"]]
    delayed = [r.value for r in results["delayed"]]
    channels = list(compensated[0]["feedback_rms"])
    table = table_s2(compensated, delayed, channels)
    vs_operator = table_s2(compensated, delayed, channels, key="feedback_rms_vs_operator")
    truth = [r.job.source.parent.name for r in results["compensated"]]
    recognised = sum(1 for s, task in zip(compensated, truth, strict=True) if s["task"] == task)
    write_text_atomically(out / "table_s2.json", strict_json.dumps(table, indent=2))
    write_text_atomically(out / "table_s2_vs_operator.json",
                          strict_json.dumps(vs_operator, indent=2))
    if on_stage:
        on_stage("writing the Rerun recording of one compensated motion", 0)
    recording = write_demo_recording(results["compensated"], out)
    return DemoResult(model, table, recording, results, recognised, len(compensated),
                      vs_operator, _undelayed_rms(compensated, channels))


def _in_turn(logs: list[Path], limit: int | None) -> list[Path]:
    """At most ``limit`` logs, one from each folder (task) in turn, in the folders' order."""
    if limit is None or limit >= len(logs):
        return logs
    by_folder: dict[Path, list[Path]] = {}
    for log in logs:
        by_folder.setdefault(log.parent, []).append(log)
    chosen: list[Path] = []
    while len(chosen) < limit:
        for folder in by_folder.values():
            if folder and len(chosen) < limit:
                chosen.append(folder.pop(0))
    return sorted(chosen)


def _undelayed_rms(summaries: list[dict[str, Any]], channels: list[str]) -> dict[str, float]:
    """Per channel, the mean over motions of the robot's own error without delay (motions
    whose figure is missing, None, left out; NaN if none has it)."""
    means = {}
    for c in channels:
        values = [s["undelayed_rms"][c] for s in summaries if s["undelayed_rms"][c] is not None]
        means[c] = float(np.mean(values)) if values else float("nan")
    return means


def write_demo_recording(results: list[JobResult], out: Path) -> Path:
    """A Rerun recording of the first compensated bottle-reaching motion (or the first)."""
    from teleoplog.viz import write_rrd

    chosen = next((r for r in results if r.job.source.parent.name == DEMO_RECORDING_TASK),
                  results[0])
    return write_rrd(chosen.job.target, out / "demo.rrd")
