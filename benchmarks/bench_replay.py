"""Replay throughput: ticks per second with and without IK, and batch scaling over workers."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from teleoplog.batch import plan_jobs, run_jobs
from teleoplog.demo import sample_logs_dir, train_demo_model
from teleoplog.replay.api import replay_job, replay_log
from teleoplog.replay.config import ReplayConfig

LOGS = sample_logs_dir() / "multiple-tasks"


def _ticks_per_second(log: Path, model: Path, config: ReplayConfig, repeats: int) -> float:
    best = float("inf")
    ticks = 0
    for _ in range(repeats):
        start = time.perf_counter()
        _, summary = replay_log(log, None, model, config)
        best = min(best, time.perf_counter() - start)
        ticks = summary["ticks"]
    return ticks / best


def _batch_seconds(logs: list[Path], model: Path, workers: int, out: Path) -> float:
    config = ReplayConfig(ik=True).to_dict()
    jobs = plan_jobs(logs, [LOGS / "test"], out / f"w{workers}",
                     {"model": str(model), "config": config})
    start = time.perf_counter()
    results = run_jobs(replay_job, jobs, workers=workers, force=True)
    assert all(r.status == "done" for r in results), [r.message for r in results]
    return time.perf_counter() - start


def run(quick: bool) -> list[dict]:
    log = LOGS / "test" / "reach_bottle_table" / "0.mcap"
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder)
        model = train_demo_model(LOGS, out)
        repeats = 1 if quick else 3
        full = _ticks_per_second(log, model, ReplayConfig(), repeats)
        no_ik = _ticks_per_second(log, model, ReplayConfig(ik=False), repeats)
        delayed = _ticks_per_second(log, model, ReplayConfig(ik=False, predictor="delayed"),
                                    repeats)
        logs = sorted((LOGS / "test").rglob("*.mcap"))[: 4 if quick else 12]
        one = _batch_seconds(logs, model, 1, out)
        two = _batch_seconds(logs, model, 2, out)
    return [
        {"name": "replay with IK (promp)", "value": full, "unit": "ticks/s",
         "peer": "real time (100 ticks/s)", "speedup": full / 100},
        {"name": "replay without IK (promp)", "value": no_ik, "unit": "ticks/s",
         "peer": "real time (100 ticks/s)", "speedup": no_ik / 100},
        {"name": "replay without IK (delayed)", "value": delayed, "unit": "ticks/s",
         "peer": "real time (100 ticks/s)", "speedup": delayed / 100},
        {"name": f"batch replay, {len(logs)} logs, 2 workers", "value": len(logs) / two,
         "unit": "logs/s", "peer": "1 worker", "speedup": one / two},
    ]
