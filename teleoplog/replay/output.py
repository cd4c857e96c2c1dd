"""Write a replay's result as an annotated MCAP log (topics: docs/log-format.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.log import LogWriter
from teleoplog.log import messages as m
from teleoplog.log import topics as tp
from teleoplog.log import types as t
from teleoplog.replay.loop import ReplayResult
from teleoplog.timebase import NS_PER_S

REPLAY_SUMMARY = "replay"


def _seconds_or_nan(ns: int) -> float:
    return ns / NS_PER_S if ns >= 0 else float("nan")


def write_replay(result: ReplayResult, path: Path, provenance: dict[str, Any],
                 summary: dict[str, Any]) -> Path:
    """Write every stream of ``result`` into ``path`` (via a .partial file)."""
    channels = result.channels
    ticks = result.ticks
    meta = {"provenance": provenance, REPLAY_SUMMARY: summary}
    with LogWriter(path, metadata=meta) as writer:
        ideal = result.ideal
        for stamp, row in zip(ideal.stamps_ns.tolist(), ideal.values, strict=True):
            writer.write_reference(tp.OPERATOR_REFERENCE, stamp, channels, row)
        d = result.deliveries
        for k in range(len(d)):
            index = int(d.index[k])
            writer.write_packet(tp.RECEIVED_PACKETS, index, int(d.send_ns[k]),
                                int(result.received_ns[k]), channels, ideal.values[index])
        state_cls = t.message_class(t.PREDICTOR_STATE)
        status_cls = t.message_class(t.ROBOT_STATUS)
        task_names = sorted({name for dist in ticks.task_distances for name in dist})
        for i, now in enumerate(ticks.tick_ns.tolist()):
            distances = ticks.task_distances[i]
            writer.write(tp.PREDICTOR_STATE, t.PREDICTOR_STATE, state_cls(
                header=m.header(now), mode=ticks.modes[i], task=ticks.tasks[i],
                task_names=task_names,
                task_distances=np.array([distances.get(n, np.nan) for n in task_names]),
                alpha=float(ticks.alpha[i]), tau_f=_seconds_or_nan(int(ticks.tau_f_ns[i])),
                tau_b=float(ticks.tau_b_ns[i]) / NS_PER_S, names=list(channels),
                beta=ticks.beta[i]), now)
            if np.isfinite(ticks.delayed[i]).all():
                writer.write_reference(tp.PREDICTOR_DELAYED, now, channels, ticks.delayed[i])
            if np.isfinite(ticks.predicted[i]).all():
                writer.write_reference(tp.PREDICTOR_PREDICTED, now, channels, ticks.predicted[i])
            writer.write_reference(tp.CONTROLLER_REFERENCE, now, channels, ticks.reference[i])
            writer.write_reference(tp.ROBOT_ACHIEVED, now, channels, ticks.achieved[i])
            if ticks.joint_positions is not None:
                writer.write_joint_state(tp.ROBOT_JOINT_STATES, now, ticks.joint_names,
                                         ticks.joint_positions[i])
                writer.write(tp.ROBOT_STATUS, t.ROBOT_STATUS, status_cls(
                    header=m.header(now), fallen=bool(ticks.fallen[i]),
                    left_contact_force=float(ticks.contact_forces[i, 0]),
                    right_contact_force=float(ticks.contact_forces[i, 1]),
                    relaxed_constraints=list(ticks.relaxed[i])), now)
            if ticks.frames:
                transforms = [m.transform_stamped(now, "world", name, xyz[i], quat[i])
                              for name, (xyz, quat) in ticks.frames.items()]
                writer.write(tp.TF, t.TF_MESSAGE, m.tf_message(transforms), now)
        if result.undelayed is not None:
            for stamp, row in zip(result.undelayed_ns.tolist(), result.undelayed, strict=True):
                writer.write_reference(tp.ROBOT_UNDELAYED, stamp, channels, row)
        for stamp, row in zip(result.feedback_ns.tolist(), result.feedback, strict=True):
            writer.write_reference(tp.OPERATOR_FEEDBACK, stamp, channels, row)
        _write_camera_frames(writer, result)
    return path


def _write_camera_frames(writer: LogWriter, result: ReplayResult) -> None:
    """Robot-side frames at capture time, and the operator's view of them at play time.

    The video goes through the same backward channel and jitter buffer as the feedback
    (S7): a frame is shown when its tick's packet is played, and not at all if dropped.
    """
    played = dict(zip(result.playout.index.tolist(), result.playout.play_ns.tolist(),
                      strict=True))
    for index, stamp, camera, data, image_format in result.ticks.images:
        message = m.compressed_image(stamp, data, image_format, camera)
        writer.write(f"{tp.CAMERA_PREFIX}/{camera}/compressed", t.COMPRESSED_IMAGE, message,
                     stamp)
        if index in played:
            shown = m.compressed_image(played[index], data, image_format, camera)
            writer.write(f"{tp.OPERATOR_CAMERA_PREFIX}/{camera}/compressed",
                         t.COMPRESSED_IMAGE, shown, played[index])
