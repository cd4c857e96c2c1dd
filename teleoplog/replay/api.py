"""Replay one operator log into an annotated output log: the library's main call."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from teleoplog.analysis.metrics import rms_by_channel, tracking_rms
from teleoplog.errors import ConfigError, name_list
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import PredictorConfig
from teleoplog.provenance import provenance
from teleoplog.replay.config import ReplayConfig
from teleoplog.replay.loop import ReplayResult, run_replay
from teleoplog.replay.output import write_replay
from teleoplog.replay.robot_side import make_robot_side
from teleoplog.replay.stream import read_operator_stream
from teleoplog.replay.undelayed import cached_undelayed_trajectory
from teleoplog.timebase import NS_PER_S


def load_model(model_path: Path | None, predictor: str):
    """The ProMP model a predictor needs (None for the baselines without a model).

    A model file is read once per process and version of the file (a batch worker
    replays many logs with one model); the cached model's arrays are read-only. A version
    is the file's inode, size and modification time: ``teleoplog train`` replaces a model
    by a rename (a new inode), so a retrained model is always read anew.
    """
    if model_path is None:
        if predictor == "promp":
            raise ConfigError("the promp predictor needs --model (train one with "
                              "`teleoplog train`)")
        return None
    path = Path(model_path)
    try:
        status = path.stat()
    except OSError:  # the loader says what is wrong
        return _read_model(path, None)
    return _read_model(path, (str(path.resolve()), status.st_mtime_ns, status.st_size,
                              status.st_ino))


@functools.lru_cache(maxsize=4)
def _read_model(path: Path, version: tuple[str, int, int, int] | None):
    from teleoplog.promp.model import ProMPModel

    model = ProMPModel.load(path)
    model.channel_scales.flags.writeable = False
    for task in model.tasks:
        for array in (task.weight_mean, task.weight_cov, task.alphas, task.durations_ns,
                      task.joint_weight_cov):
            if array is not None:
                array.flags.writeable = False
    return model


def _rms_or_none(rms: np.ndarray, channels: tuple[str, ...]) -> dict[str, float | None]:
    return {c: v if np.isfinite(v) else None  # None: the feedback never met the motion
            for c, v in rms_by_channel(rms, channels).items()}


def summarize_result(result: ReplayResult) -> dict[str, Any]:
    """Figures of a replay: feedback RMS per channel (Table S2), modes, network counts.

    ``feedback_rms`` is against the non-delayed trajectory (Table S2): the robot side
    driven without delay (:mod:`teleoplog.replay.undelayed`; the operator's stream
    without the IK, or when that pass was skipped: ``feedback_reference`` says which);
    ``feedback_rms_vs_operator`` against the operator's own stream; and
    ``undelayed_rms`` is the robot's own error without delay (zero without the pass);
    ``fell_at_s`` when the simulated robot first fell (None if it never did).
    """
    ideal = result.ideal
    if result.undelayed is None:
        undelayed_ns, undelayed = ideal.stamps_ns, ideal.values
        reference = "operator"
    else:
        undelayed_ns, undelayed = result.undelayed_ns, result.undelayed
        reference = "undelayed"
    rms = tracking_rms(undelayed_ns, undelayed, result.feedback_ns, result.feedback)
    vs_operator = tracking_rms(ideal.stamps_ns, ideal.values, result.feedback_ns,
                               result.feedback)
    own = tracking_rms(ideal.stamps_ns, ideal.values, undelayed_ns, undelayed)
    modes = result.ticks.modes
    tasks = [t for t in result.ticks.tasks if t]
    ticks_ns = result.ticks.tick_ns
    fallen = np.flatnonzero(result.ticks.fallen)  # only a simulated robot falls
    stats = result.receiver_stats
    return {
        "ticks": len(result.ticks.tick_ns),
        "feedback_reference": reference,
        "feedback_rms": _rms_or_none(rms, result.channels),
        "feedback_rms_vs_operator": _rms_or_none(vs_operator, result.channels),
        "undelayed_rms": _rms_or_none(own, result.channels),
        "task": max(set(tasks), key=tasks.count) if tasks else None,
        "final_task": tasks[-1] if tasks else None,
        "modes": {m: modes.count(m) for m in sorted(set(modes))},
        "packets": {"sent": int(result.deliveries.n_sent), "lost": int(result.deliveries.n_lost),
                    "duplicates": int(result.deliveries.n_duplicates),
                    "reordered": int(stats.reordered), "late": int(stats.late)},
        "tau_f_mean_s": float(np.mean(result.deliveries.delay_ns) / NS_PER_S)
        if len(result.deliveries) else None,
        "feedback_drop_rate": float(result.playout.drop_rate),
        "relaxed_ticks": sum(1 for r in result.ticks.relaxed if r),
        "fallen_ticks": int(fallen.size),
        "fell_at_s": float(ticks_ns[fallen[0]] - ticks_ns[0]) / NS_PER_S if fallen.size else None,
    }


def fall_warning(source: Path, summary: dict[str, Any]) -> str | None:
    """A one-line warning when the (simulated) robot fell during a replay, else None."""
    if summary.get("fell_at_s") is None:
        return None
    return (f"{source}: the simulated robot fell {summary['fell_at_s']:.2f} s into the replay "
            f"and was down on {summary['fallen_ticks']} of {summary['ticks']} ticks: its "
            "feedback is not a teleoperation's")


def replay_log(
    source: Path,
    out: Path | None,
    model_path: Path | None,
    config: ReplayConfig,
    progress: Callable[[int, int], None] | None = None,
    topic: str = OPERATOR_REFERENCE,
) -> tuple[ReplayResult, dict[str, Any]]:
    """Replay ``source`` under ``config``; write the annotated log to ``out`` if given.

    BLAS runs on one thread meanwhile: every matrix of a tick is tiny, and OpenBLAS's
    spinning threads made replays 1.6x slower on a busy 2-core machine.
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return _replay(source, out, model_path, config, progress, topic)


def _replay(source: Path, out: Path | None, model_path: Path | None, config: ReplayConfig,
            progress: Callable[[int, int], None] | None, topic: str,
            ) -> tuple[ReplayResult, dict[str, Any]]:
    model = load_model(model_path, config.predictor)
    stream = read_operator_stream(source, topic)
    channels = tuple(model.channels) if model is not None else stream.channels
    if config.ik:
        _check_ik_channels(channels, "the model" if model is not None else str(source))
    predictor_config = PredictorConfig(**config.predictor_options)
    truth = None
    if config.predictor == "oracle":  # the operator's true stream: the replayed log itself
        ideal = stream.on_channels(channels)
        truth = (ideal.stamps_ns, ideal.values)
    predictor = make_predictor(config.predictor, model, predictor_config, channels=channels,
                               truth=truth)
    robot = make_robot_side(config.robot_side, config.ik, channels, config.robot_model,
                            reference_lowpass_s=config.reference_lowpass_s,
                            ik_options=config.ik_options)
    result = run_replay(stream, predictor, robot, config, progress)
    if config.ik and config.undelayed_pass:
        ik_key = tuple(sorted(config.ik_options.items()))
        result.undelayed_ns, result.undelayed = cached_undelayed_trajectory(
            result.ideal,
            (config.robot_side, config.robot_model, config.reference_lowpass_s, ik_key),
            lambda: make_robot_side(config.robot_side, config.ik, channels,
                                    config.robot_model, cameras=False,
                                    reference_lowpass_s=config.reference_lowpass_s,
                                    ik_options=config.ik_options),
            config.tick_ns)
    summary = summarize_result(result)
    if out is not None:
        inputs = [source] + ([model_path] if model_path is not None else [])
        record = provenance("replay", config.to_dict(), inputs, config.seed)
        write_replay(result, out, record, summary)
    return result, summary


def _check_ik_channels(channels: tuple[str, ...], whose: str) -> None:
    """ConfigError unless ``channels`` hold every reference channel the IK tracks."""
    from teleoplog.channels import REFERENCE_CHANNELS

    missing = [c for c in REFERENCE_CHANNELS if c not in channels]
    if missing:
        raise ConfigError(f"{whose} lacks channels the IK tracks: {name_list(missing)}; "
                          "replay with --no-ik, or use logs and a model with every reference "
                          "channel")


def replay_job(source: Path, target: Path, options: dict[str, Any]) -> dict[str, Any]:
    """A batch job: ``options`` holds ``model`` (path or None) and ``config`` (a dict)."""
    model = options.get("model")
    config = ReplayConfig.from_dict(options.get("config", {}))
    _, summary = replay_log(source, target, Path(model) if model else None, config)
    return summary
