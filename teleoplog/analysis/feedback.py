"""Table S2 and the delay sweep: replay the test motions with and without compensation.

Each test log is replayed twice under the same network (same seed, so the same delays):
with the prescient predictor (``promp``, the compensated feedback) and with the delayed
baseline (``delayed``, no compensation). A replay's summary holds the RMS of the feedback
the operator sees against their own non-delayed motion, per channel
(:func:`teleoplog.replay.api.summarize_result`); Table S2 is its mean +- std over motions
(:func:`teleoplog.analysis.tables.table_s2`). The replays run in parallel through
:func:`teleoplog.batch.run_jobs`.

The sweep repeats this over mean round-trip delays R: forward delay tau_f = R/2 +
N(0, 2/15 R/2) (the paper's model, S6), backward delay R/2 (S9).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.analysis.motions import ALL, EvalMotion
from teleoplog.analysis.statistics import mean_std
from teleoplog.analysis.tables import table_s2
from teleoplog.batch import Job, JobResult, grouped_by_source, run_jobs
from teleoplog.channels import HAND_CHANNELS, is_cartesian
from teleoplog.errors import ConfigError, TeleoplogError
from teleoplog.replay.api import replay_job, replay_log
from teleoplog.replay.config import ReplayConfig

COMPARED = (("promp", "compensated"), ("delayed", "delayed"))
"""(predictor, label) of the two replays of every motion."""
MAX_SWEEP_POINTS = 200


def replay_summary_job(source: Path, target: Path, options: dict[str, Any]) -> dict[str, Any]:
    """A batch job like :func:`teleoplog.replay.api.replay_job` that writes no file."""
    model = options.get("model")
    config = ReplayConfig(**options.get("config", {}))
    _, summary = replay_log(source, None, Path(model) if model else None, config)
    return summary


def _jobs(motions: Sequence[EvalMotion], model_path: Path, config: ReplayConfig,
          folder: Path, label: str) -> list[Job]:
    options = {"model": str(model_path), "config": config.to_dict()}
    return [Job(m.source, folder / label / f"{i:04d}_{m.task}_{m.source.stem}.mcap", options)
            for i, m in enumerate(motions)]


def _values(results: Sequence[JobResult]) -> list[dict[str, Any]]:
    failed = [r for r in results if r.status == "failed"]
    if failed:
        raise TeleoplogError(f"{len(failed)} replays failed; first: {failed[0].job.source}: "
                             f"{failed[0].message}")
    return [r.value for r in results]


def run_feedback_replays(motions: Sequence[EvalMotion], model_path: Path,
                         config: ReplayConfig, workers: int = 1,
                         out_dir: Path | None = None,
                         on_result: Callable[[JobResult], None] | None = None,
                         ) -> dict[str, list[dict[str, Any]]]:
    """Replay every motion with ``promp`` and ``delayed``: label -> summaries (motion order).

    With ``out_dir`` the annotated replays are written under ``out_dir/<label>/``.
    """
    jobs: list[Job] = []
    spans = {}
    for predictor, label in COMPARED:
        predictor_config = replace(config, predictor=predictor)
        batch = _jobs(motions, model_path, predictor_config, out_dir or Path("."), label)
        spans[label] = (len(jobs), len(jobs) + len(batch))
        jobs.extend(batch)
    function = replay_job if out_dir is not None else replay_summary_job
    # A log's replays in one worker share its non-delayed pass (teleoplog.replay.undelayed).
    results = run_jobs(function, grouped_by_source(jobs, workers), workers=workers,
                       force=True, on_result=on_result)
    return {label: _values(results[a:b]) for label, (a, b) in spans.items()}


def motion_groups(motions: Sequence[EvalMotion], grouping: str) -> dict[str, list[int]]:
    """Indices of the motions in each group (scenario, task or all), plus ``all`` if several."""
    groups: dict[str, list[int]] = {}
    for index, motion in enumerate(motions):
        groups.setdefault(motion.group(grouping), []).append(index)
    if len(groups) > 1:
        groups[ALL] = list(range(len(motions)))
    return groups


def grouped_table_s2(motions: Sequence[EvalMotion], summaries: Mapping[str, Sequence[dict]],
                     channels: Sequence[str], grouping: str) -> dict[str, dict[str, Any]]:
    """Table S2 per group of motions (scenario, task or all), plus ``all`` if several."""
    table = {}
    for name, indices in motion_groups(motions, grouping).items():
        compensated = [summaries["compensated"][i] for i in indices]
        delayed = [summaries["delayed"][i] for i in indices]
        table[name] = table_s2(compensated, delayed, channels)
    return table


def replay_modes(motions: Sequence[EvalMotion], summaries: Mapping[str, Sequence[dict]],
                 grouping: str) -> dict[str, dict[str, Any]]:
    """How the compensated replays went, per group: the mean share of ticks in each
    predictor mode and how often the replay's main task was the motion's own."""
    table = {}
    for name, indices in motion_groups(motions, grouping).items():
        runs = [summaries["compensated"][i]["modes"] for i in indices]
        names = sorted({mode for modes in runs for mode in modes})
        share = {mode: float(np.mean([modes.get(mode, 0) / max(sum(modes.values()), 1)
                                      for modes in runs])) for mode in names}
        correct = sum(1 for i in indices
                      if summaries["compensated"][i]["task"] == motions[i].task)
        table[name] = {"mode_share": share, "task_correct": correct, "n": len(indices)}
    return table


def parse_sweep(spec: str) -> tuple[float, ...]:
    """Round trips in s from ``START:STOP:STEP`` (inclusive) or a comma-separated list."""
    text = spec.strip()
    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if not all(np.isfinite(parts)):
                raise ConfigError(f"bad --sweep {spec!r}: START, STOP and STEP must be finite "
                                  "numbers of seconds")
            if not step > 0 or stop < start:
                raise ConfigError(f"bad --sweep {spec!r}: need START <= STOP and STEP > 0")
            points = (stop - start) / step
            if not points < MAX_SWEEP_POINTS:
                raise ConfigError(f"--sweep {spec!r} has over {MAX_SWEEP_POINTS} points")
            count = int(np.floor(points + 1e-9)) + 1
            if count > MAX_SWEEP_POINTS:
                raise ConfigError(f"--sweep {spec!r} has {count} points (at most "
                                  f"{MAX_SWEEP_POINTS})")
            values = [round(start + i * step, 9) for i in range(count)]
        else:
            values = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise ConfigError(f"bad --sweep {spec!r}: use START:STOP:STEP (s) or a list "
                          f"0.5,1,1.5") from None
    if not values or any(not (0 <= v < 3600) for v in values):
        raise ConfigError(f"bad --sweep {spec!r}: round trips must be in [0, 3600) s")
    if len(values) > MAX_SWEEP_POINTS:
        raise ConfigError(f"--sweep {spec!r} has {len(values)} points (at most "
                          f"{MAX_SWEEP_POINTS})")
    return tuple(values)


def sweep_config(base: ReplayConfig, round_trip_s: float) -> ReplayConfig:
    """The paper's delays for a mean round trip R: tau_f = R/2 + N(0, 2/15 R/2), tau_b = R/2."""
    half = round_trip_s / 2.0
    return replace(base, forward_delay=f"paper:tau_fd={half:.9g}", backward_delay_s=half,
                   delays_from=None, backward_delay_model=None)


def _mean_over(summary: Mapping[str, Any], channels: Sequence[str]) -> float:
    return float(np.mean([summary["feedback_rms"][c] for c in channels]))


def sweep_row(round_trip_s: float, compensated: Sequence[dict], delayed: Sequence[dict],
              channels: Sequence[str]) -> dict[str, Any]:
    """One delay of the sweep: the per-channel table and the hand / posture summaries.

    ``hands`` (m) is, per motion, the mean feedback RMS over the hands' coordinates;
    ``postures`` (rad) the mean over the posture channels; then mean +- std over motions.
    """
    hands = [c for c in channels if c in HAND_CHANNELS]
    postures = [c for c in channels if not is_cartesian(c)]
    row: dict[str, Any] = {"round_trip_s": round_trip_s, "n_motions": len(compensated)}
    for name, group in (("hands", hands), ("postures", postures)):
        if not group:
            continue
        with_c = mean_std([_mean_over(s, group) for s in compensated])
        without = mean_std([_mean_over(s, group) for s in delayed])
        ratio = (with_c["mean"] / without["mean"]
                 if without["mean"] and with_c["mean"] is not None else None)
        row[name] = {"compensation": with_c, "no_compensation": without, "ratio": ratio,
                     "unit": "m" if name == "hands" else "rad"}
    row["channels"] = table_s2(compensated, delayed, channels)
    return row


def run_sweep(motions: Sequence[EvalMotion], model_path: Path, base: ReplayConfig,
              round_trips_s: Sequence[float], channels: Sequence[str], workers: int = 1,
              on_result: Callable[[JobResult], None] | None = None) -> list[dict[str, Any]]:
    """The compensated and delayed feedback error at every round trip (no files written)."""
    if not round_trips_s:
        raise ConfigError("the sweep needs at least one round trip")
    jobs: list[Job] = []
    spans = []
    for index, round_trip in enumerate(round_trips_s):
        config = sweep_config(base, round_trip)
        pair = []
        for predictor, label in COMPARED:
            batch = _jobs(motions, model_path, replace(config, predictor=predictor),
                          Path(f"sweep_{index:03d}"), label)
            pair.append((len(jobs), len(jobs) + len(batch)))
            jobs.extend(batch)
        spans.append(pair)
    results = run_jobs(replay_summary_job, grouped_by_source(jobs, workers), workers=workers,
                       force=True, on_result=on_result)
    rows = []
    for round_trip, ((a, b), (c, d)) in zip(round_trips_s, spans, strict=True):
        rows.append(sweep_row(round_trip, _values(results[a:b]), _values(results[c:d]),
                              channels))
    return rows
