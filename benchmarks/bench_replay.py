"""Replay throughput: ticks per second with and without IK, where a tick's time goes, and
batch scaling over workers. Run: ``python benchmarks/run.py replay``.

The breakdown times the parts of one replay (wall clock per tick, averaged over the log):
the receiver's poll, the predictor's step, the robot side's step (the IK, or a copy
without it), the robot driven without delay (Table S2's non-delayed trajectory, one IK
step per tick of the operator stream), and the rest (set-up, storing the ticks, summary).
Every replay computes its non-delayed pass (the cache of
:mod:`teleoplog.replay.undelayed` is cleared first) except in the row "the log replayed
again", where it is the one cached by the previous replay of the same log.
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

from teleoplog.batch import plan_jobs, run_jobs
from teleoplog.demo import sample_logs_dir, train_demo_model
from teleoplog.replay import undelayed
from teleoplog.replay.api import replay_job, replay_log
from teleoplog.replay.config import ReplayConfig

LOGS = sample_logs_dir() / "multiple-tasks"


def _ticks_per_second(log: Path, model: Path, config: ReplayConfig, repeats: int,
                      cold: bool = True) -> float:
    """The best of ``repeats`` replays; ``cold``: each computes its non-delayed pass
    (else the pass is the one cached by the previous replay of the log)."""
    best = float("inf")
    ticks = 0
    for _ in range(repeats):
        if cold:
            undelayed.clear_cache()
        start = time.perf_counter()
        _, summary = replay_log(log, None, model, config)
        best = min(best, time.perf_counter() - start)
        ticks = summary["ticks"]
    return ticks / best


@contextlib.contextmanager
def timing(seconds: dict[str, float], parts: dict[str, tuple[object, str]]) -> Iterator[None]:
    """Accumulate the wall time of each ``owner.method`` in ``seconds[part]`` meanwhile."""
    originals = {part: (owner, name, getattr(owner, name)) for part, (owner, name) in
                 parts.items()}

    def timed(part: str, function):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                seconds[part] = seconds.get(part, 0.0) + time.perf_counter() - start
        return wrapper

    for part, (owner, name, function) in originals.items():
        setattr(owner, name, timed(part, function))
    try:
        yield
    finally:
        for owner, name, function in originals.values():
            setattr(owner, name, function)


def _breakdown(log: Path, model: Path, config: ReplayConfig) -> dict[str, float]:
    """Microseconds per tick of each part of one replay (see the module docstring)."""
    from teleoplog.net.receiver import Receiver
    from teleoplog.predict.baselines import DelayedPredictor
    from teleoplog.promp.prescient import PrescientPredictor
    from teleoplog.replay.robot_side import KinematicRobot, ReferenceRobot

    predictor = DelayedPredictor if config.predictor == "delayed" else PrescientPredictor
    robot = KinematicRobot if config.ik else ReferenceRobot
    parts = {"poll": (Receiver, "poll_list"), "predictor": (predictor, "step"),
             "robot": (robot, "step"), "undelayed": (undelayed, "undelayed_trajectory")}
    seconds: dict[str, float] = {}
    replay_log(log, None, model, config)  # warm caches (the settle, the model)
    undelayed.clear_cache()
    with timing(seconds, parts):
        start = time.perf_counter()
        _, summary = replay_log(log, None, model, config)
        total = time.perf_counter() - start
    ticks = summary["ticks"]
    per_tick = {part: value / ticks * 1e6 for part, value in seconds.items()}
    per_tick["rest"] = total / ticks * 1e6 - sum(per_tick.values())
    per_tick["total"] = total / ticks * 1e6
    return per_tick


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
        again = _ticks_per_second(log, model, ReplayConfig(), repeats, cold=False)
        no_pass = _ticks_per_second(log, model, ReplayConfig(undelayed_pass=False), repeats)
        no_ik = _ticks_per_second(log, model, ReplayConfig(ik=False), repeats)
        delayed = _ticks_per_second(log, model, ReplayConfig(ik=False, predictor="delayed"),
                                    repeats)
        breakdowns = {label: _breakdown(log, model, config) for label, config in (
            ("with IK", ReplayConfig()), ("without IK", ReplayConfig(ik=False)))}
        logs = sorted((LOGS / "test").rglob("*.mcap"))[: 4 if quick else 12]
        one = _batch_seconds(logs, model, 1, out)
        two = _batch_seconds(logs, model, 2, out)
    rows = [
        {"name": "replay with IK (promp)", "value": full, "unit": "ticks/s",
         "peer": "real time (100 ticks/s)", "speedup": full / 100},
        {"name": "replay with IK (promp), the log replayed again", "value": again,
         "unit": "ticks/s", "peer": "real time (100 ticks/s)", "speedup": again / 100},
        {"name": "replay with IK (promp), without the non-delayed pass", "value": no_pass,
         "unit": "ticks/s", "peer": "real time (100 ticks/s)", "speedup": no_pass / 100},
        {"name": "replay without IK (promp)", "value": no_ik, "unit": "ticks/s",
         "peer": "real time (100 ticks/s)", "speedup": no_ik / 100},
        {"name": "replay without IK (delayed)", "value": delayed, "unit": "ticks/s",
         "peer": "real time (100 ticks/s)", "speedup": delayed / 100},
        {"name": f"batch replay, {len(logs)} logs, 2 workers", "value": len(logs) / two,
         "unit": "logs/s", "peer": "1 worker", "speedup": one / two},
    ]
    for label, parts in breakdowns.items():
        rows += [{"name": f"  {label}: {part}", "value": value, "unit": "us/tick",
                  "peer": None, "speedup": None} for part, value in parts.items()]
    return rows
