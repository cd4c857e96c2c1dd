"""Tracking a reference stream with the whole-body IK (S1), from arrays or from a log.

``teleoplog track`` runs this: every sample of a named-vector topic is one IK tick (dt
from the stamps); the output log holds the reference, the robot's joint states, the
achieved reference channels, the IK status (relaxed constraints) and the robot's frames.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control.config import IKConfig
from teleoplog.control.ik import IKResult, WholeBodyIK
from teleoplog.control.robot import DEFAULT_MODEL, RobotModel
from teleoplog.errors import LogFormatError
from teleoplog.timebase import NS_PER_S, TICK_NS

SETTLE_TICKS = 300
"""IK ticks that bring the home posture onto the first reference before tracking starts
(the operator starts with the robot in the matching posture), as the replay does."""

TRACKING_SUMMARY = "tracking"
"""Metadata record of a tracking log: what the IK achieved."""


@dataclass(frozen=True)
class Tracking:
    """The IK's results, one per reference sample, and a summary of how well it tracked."""

    results: list[IKResult]
    summary: dict[str, Any]


def track_reference(
    stamps_ns: np.ndarray,
    values: np.ndarray,
    channels: Sequence[str] = REFERENCE_CHANNELS,
    robot: RobotModel | None = None,
    config: IKConfig | None = None,
    settle_ticks: int = SETTLE_TICKS,
) -> Tracking:
    """Run the IK over a reference stream (T x C on ``channels``, stamps strictly rising)."""
    robot = robot if robot is not None else RobotModel()
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    values = np.asarray(values, dtype=np.float64)
    channels = tuple(channels)
    if len(stamps) == 0 or values.shape != (len(stamps), len(channels)):
        raise LogFormatError(
            f"reference stream: {len(stamps)} stamps for values of shape {values.shape}"
        )
    if np.any(np.diff(stamps) <= 0):
        raise LogFormatError("reference stream: stamps are not strictly increasing")
    missing = [c for c in REFERENCE_CHANNELS if c not in channels]
    if missing:
        raise LogFormatError(f"reference stream lacks channels: {', '.join(missing)}")
    ik = WholeBodyIK(robot, config)
    if settle_ticks > 0:
        still = np.zeros(len(channels))
        for _ in range(settle_ticks):
            ik.step(values[0], channels, still)
        ik.reset(ik.q)
    steps = np.diff(stamps, prepend=stamps[0] - TICK_NS) / NS_PER_S
    results = [ik.step(row, channels, dt=float(dt)) for row, dt in zip(values, steps, strict=True)]
    return Tracking(results, _summary(robot, stamps, results))


def _summary(robot: RobotModel, stamps: np.ndarray, results: list[IKResult]) -> dict[str, Any]:
    errors = [r.task_errors for r in results]
    hands = np.array([[e["r_hand"], e["l_hand"]] for e in errors])
    ratio = max(
        float(np.max(np.abs(r.qdot[robot.v_indices]) / robot.velocity_limits)) for r in results
    )
    return {
        "model": robot.name,
        "ticks": len(results),
        "duration_s": float(stamps[-1] - stamps[0]) / NS_PER_S,
        "hand_rms_m": float(np.sqrt(np.mean(hands**2))),
        "hand_max_m": float(hands.max()),
        "com_x_max_error_m": max(abs(e["com_x"]) for e in errors),
        "sole_max_drift_m": max(max(e["l_sole"], e["r_sole"]) for e in errors),
        "velocity_bound_ratio_max": ratio,
        "relaxed_ticks": sum(r.solve_status == "relaxed" for r in results),
        "failed_ticks": sum(r.solve_status == "failed" for r in results),
    }


def track_log(
    reference_log: Path | str,
    out: Path | str,
    model_name: str = DEFAULT_MODEL,
    config: IKConfig | None = None,
    topic: str | None = None,
    settle_ticks: int = SETTLE_TICKS,
) -> tuple[Path, dict[str, Any]]:
    """Track a log's named-vector topic; write what the robot did to ``out``.

    Returns the output path and the tracking summary (also stored in the output's
    ``tracking`` metadata record, next to ``provenance``).
    """
    from teleoplog.log import LogReader, LogWriter
    from teleoplog.log import messages as m
    from teleoplog.log import topics as tp
    from teleoplog.log import types as t
    from teleoplog.log.time_base import for_output_of
    from teleoplog.provenance import PROVENANCE, provenance

    config = config if config is not None else IKConfig()
    reference_log = Path(reference_log)
    reader = LogReader(reference_log)
    topic = topic or tp.OPERATOR_REFERENCE
    if not reader.has_topic(topic):
        raise LogFormatError(f"{reference_log}: no topic {topic}")
    reader.expect_type(topic, *t.NAMED_VECTOR_TYPES)
    columns = reader.columns(topic)
    robot = RobotModel(model_name)
    tracking = track_reference(columns.stamps_ns, columns.values, columns.names, robot, config,
                               settle_ticks)
    made_by = provenance(
        "track", {"model": model_name, "topic": topic, "settle_ticks": settle_ticks,
                  "ik": config.to_dict()}, inputs=[reference_log])
    metadata = {PROVENANCE: made_by, TRACKING_SUMMARY: tracking.summary}
    demonstration = reader.metadata().get("demonstration")
    if demonstration:
        metadata["demonstration"] = demonstration
    status_cls = t.message_class(t.ROBOT_STATUS)
    first = int(columns.stamps_ns[0]) if len(columns.stamps_ns) else None
    with LogWriter(Path(out), metadata=metadata,
                   time_base=for_output_of(reader.time_base, first)) as writer:
        for stamp, row, result in zip(columns.stamps_ns.tolist(), columns.values,
                                      tracking.results, strict=True):
            writer.write_reference(topic, stamp, columns.names, row)
            writer.write_joint_state(tp.ROBOT_JOINT_STATES, stamp, result.joint_names,
                                     result.joint_positions,
                                     result.qdot[robot.v_indices])
            writer.write_reference(tp.ROBOT_ACHIEVED, stamp, result.channels, result.achieved)
            writer.write(tp.ROBOT_STATUS, t.ROBOT_STATUS, status_cls(
                header=m.header(stamp), fallen=False, left_contact_force=0.0,
                right_contact_force=0.0, relaxed_constraints=list(result.relaxed)), stamp)
            transforms = [m.transform_stamped(stamp, "world", name, xyz, quat)
                          for name, (xyz, quat) in result.frames.items()]
            writer.write(tp.TF, t.TF_MESSAGE, m.tf_message(transforms), stamp)
    return Path(out), tracking.summary


def track_job(source: Path, target: Path, options: dict[str, Any]) -> dict[str, Any]:
    """A batch job: ``options`` holds ``model``, ``topic``, ``settle_ticks`` and ``config``
    (an IKConfig as a dict); returns the tracking summary."""
    _, summary = track_log(source, target, options.get("model", DEFAULT_MODEL),
                           IKConfig(**options.get("config", {})), options.get("topic"),
                           options.get("settle_ticks", SETTLE_TICKS))
    return summary
