"""Write a replay's result as an annotated MCAP log (topics: docs/log-format.md).

Every stream is a generator of ``(log time, topic, type, message)`` in its own time
order; the streams are merged by log time (ties in the order listed here), so the file's
chunks follow each other in time.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.control.link_tree import link_tree
from teleoplog.control.robot import BASE_FRAME
from teleoplog.log import LogWriter
from teleoplog.log import messages as m
from teleoplog.log import time_base as tb
from teleoplog.log import topics as tp
from teleoplog.log import types as t
from teleoplog.replay.loop import ReplayResult
from teleoplog.timebase import NS_PER_S

REPLAY_SUMMARY = "replay"

Record = tuple[int, str, str, Any]
"""(log time ns, topic, message type, message)."""


def _seconds_or_nan(ns: int) -> float:
    return ns / NS_PER_S if ns >= 0 else float("nan")


def replay_time_base(result: ReplayResult) -> tb.TimeBase:
    """The output keeps the operator log's time base (the synthetic epoch for older logs)."""
    stamps = result.ideal.stamps_ns
    return tb.for_output_of(result.ideal.time_base, int(stamps[0]) if len(stamps) else None)


def write_replay(result: ReplayResult, path: Path, provenance: dict[str, Any],
                 summary: dict[str, Any]) -> Path:
    """Write every stream of ``result`` into ``path`` (via a .partial file), in time order."""
    meta = {"provenance": provenance, REPLAY_SUMMARY: summary}
    with LogWriter(path, metadata=meta, time_base=replay_time_base(result)) as writer:
        for log_time, topic, typename, message in merged_records(result):
            writer.write(topic, typename, message, log_time)
    return path


def merged_records(result: ReplayResult) -> Iterator[Record]:
    """Every message of a replay output, in log-time order."""
    streams = [_operator_reference(result), _received_packets(result), _tick_records(result),
               _undelayed(result), _feedback(result), *_camera_frames(result),
               *_markers(result), _robot(result)]
    return heapq.merge(*streams, key=lambda record: record[0])


MARKER_POINTS = {"r_hand": ("r_hand_x", "r_hand_y", "r_hand_z"),
                 "l_hand": ("l_hand_x", "l_hand_y", "l_hand_z"),
                 "com": ("com_x", "com_y", None)}
"""Frames of tp.MARKERS_TF and their channels (None: 0, the CoM's ground projection)."""


def _marker_stream(name: str, stamps: np.ndarray, values: np.ndarray,
                   channels: tuple[str, ...]) -> Iterator[Record]:
    """``name/<point>`` frames in ``world`` for each row (the points whose channels exist)."""
    columns = {point: [channels.index(c) if c is not None else None for c in axes]
               for point, axes in MARKER_POINTS.items()
               if all(c is None or c in channels for c in axes)}
    if not columns:
        return
    identity = (0.0, 0.0, 0.0, 1.0)
    order = np.argsort(stamps, kind="stable")
    for k in order.tolist():
        stamp, row = int(stamps[k]), values[k]
        if not np.isfinite(row).all():
            continue
        transforms = [m.transform_stamped(
            stamp, m.WORLD_FRAME, f"{name}/{point}",
            [float(row[i]) if i is not None else 0.0 for i in index], identity)
            for point, index in columns.items()]
        yield stamp, tp.MARKERS_TF, t.TF_MESSAGE, m.tf_message(transforms)


def _markers(result: ReplayResult) -> list[Iterator[Record]]:
    channels = result.channels
    return [_marker_stream("ideal", result.ideal.stamps_ns, result.ideal.values, channels),
            _marker_stream("predicted", result.ticks.tick_ns, result.ticks.predicted, channels),
            _marker_stream("seen", result.feedback_ns, result.feedback, channels)]


def _vector(topic: str, stamp: int, channels: tuple[str, ...], row: np.ndarray) -> Record:
    return stamp, topic, t.JOINT_STATE, m.named_vector(stamp, channels, row)


def _operator_reference(result: ReplayResult) -> Iterator[Record]:
    ideal = result.ideal
    for stamp, row in zip(ideal.stamps_ns.tolist(), ideal.values, strict=True):
        yield _vector(tp.OPERATOR_REFERENCE, stamp, result.channels, row)


def _received_packets(result: ReplayResult) -> Iterator[Record]:
    """Packets at their receive time; the receiver's clock only moves forward (S8)."""
    d = result.deliveries
    rows = sorted(range(len(d)), key=lambda k: int(result.received_ns[k]))
    for k in rows:
        index, receive = int(d.index[k]), int(result.received_ns[k])
        yield receive, tp.RECEIVED_PACKETS, t.PACKET, m.packet(
            index, int(d.send_ns[k]), receive, result.channels, result.ideal.values[index])


def _tick_records(result: ReplayResult) -> Iterator[Record]:
    """What each tick produced, tick after tick."""
    channels, ticks = result.channels, result.ticks
    state_cls = t.message_class(t.PREDICTOR_STATE)
    status_cls = t.message_class(t.ROBOT_STATUS)
    task_names = sorted({name for dist in ticks.task_distances for name in dist})
    for i, now in enumerate(ticks.tick_ns.tolist()):
        distances = ticks.task_distances[i]
        yield now, tp.PREDICTOR_STATE, t.PREDICTOR_STATE, state_cls(
            header=m.header(now), mode=ticks.modes[i], task=ticks.tasks[i],
            task_names=task_names,
            task_distances=np.array([distances.get(n, np.nan) for n in task_names]),
            alpha=float(ticks.alpha[i]), tau_f=_seconds_or_nan(int(ticks.tau_f_ns[i])),
            tau_b=float(ticks.tau_b_ns[i]) / NS_PER_S, names=list(channels),
            beta=ticks.beta[i])
        if np.isfinite(ticks.delayed[i]).all():
            yield _vector(tp.PREDICTOR_DELAYED, now, channels, ticks.delayed[i])
        if np.isfinite(ticks.predicted[i]).all():
            yield _vector(tp.PREDICTOR_PREDICTED, now, channels, ticks.predicted[i])
        yield _vector(tp.CONTROLLER_REFERENCE, now, channels, ticks.reference[i])
        yield _vector(tp.ROBOT_ACHIEVED, now, channels, ticks.achieved[i])
        if ticks.joint_positions is not None:
            yield now, tp.ROBOT_JOINT_STATES, t.JOINT_STATE, m.joint_state(
                now, ticks.joint_names, ticks.joint_positions[i])
            yield now, tp.ROBOT_STATUS, t.ROBOT_STATUS, status_cls(
                header=m.header(now), fallen=bool(ticks.fallen[i]),
                left_contact_force=float(ticks.contact_forces[i, 0]),
                right_contact_force=float(ticks.contact_forces[i, 1]),
                relaxed_constraints=list(ticks.relaxed[i]))


def _robot(result: ReplayResult) -> Iterator[Record]:
    """The robot for viewers: its URDF and fixed links once, the moving links each tick."""
    ticks = result.ticks
    if ticks.joint_positions is None or BASE_FRAME not in ticks.frames or not len(ticks.tick_ns):
        return
    tree = link_tree(result.config.robot_model)
    first = int(ticks.tick_ns[0])
    urdf = tree.description if result.config.mesh_uris == "file" else tree.package_description
    yield first, tp.ROBOT_DESCRIPTION, t.STRING, t.message_class(t.STRING)(data=urdf)
    yield first, tp.TF_STATIC, t.TF_MESSAGE, m.tf_message(
        [m.transform_stamped(first, parent, child, xyz, quat)
         for parent, child, xyz, quat in tree.static_transforms()])
    base_xyz, base_quat = ticks.frames[BASE_FRAME]
    xyz, quat = tree.trajectory(base_xyz, base_quat, ticks.joint_names, ticks.joint_positions)
    pairs = tree.frame_pairs()
    for i, now in enumerate(ticks.tick_ns.tolist()):
        yield now, tp.TF, t.TF_MESSAGE, m.tf_message(
            [m.transform_stamped(now, parent, child, xyz[i, k], quat[i, k])
             for k, (parent, child) in enumerate(pairs)])


def _undelayed(result: ReplayResult) -> Iterator[Record]:
    if result.undelayed is None:
        return
    for stamp, row in zip(result.undelayed_ns.tolist(), result.undelayed, strict=True):
        yield _vector(tp.ROBOT_UNDELAYED, stamp, result.channels, row)


def _feedback(result: ReplayResult) -> Iterator[Record]:
    """The feedback at its display time (the playout is in play order already)."""
    order = np.argsort(result.feedback_ns, kind="stable")
    for k in order.tolist():
        yield _vector(tp.OPERATOR_FEEDBACK, int(result.feedback_ns[k]), result.channels,
                      result.feedback[k])


def _camera_frames(result: ReplayResult) -> list[Iterator[Record]]:
    """Robot-side frames at capture time, and the operator's view of them at play time.

    The video goes through the same backward channel and jitter buffer as the feedback
    (S7): a frame is shown when its tick's packet is played, and not at all if dropped.
    """
    played = dict(zip(result.playout.index.tolist(), result.playout.play_ns.tolist(),
                      strict=True))
    images = result.ticks.images

    def captured() -> Iterator[Record]:
        for _, stamp, camera, data, image_format in images:
            yield stamp, f"{tp.CAMERA_PREFIX}/{camera}/compressed", t.COMPRESSED_IMAGE, \
                m.compressed_image(stamp, data, image_format, camera)

    def shown() -> Iterator[Record]:
        rows = sorted(((played[index], camera, data, image_format)
                       for index, _, camera, data, image_format in images if index in played),
                      key=lambda row: row[0])
        for stamp, camera, data, image_format in rows:
            yield stamp, f"{tp.OPERATOR_CAMERA_PREFIX}/{camera}/compressed", \
                t.COMPRESSED_IMAGE, m.compressed_image(stamp, data, image_format, camera)

    return [captured(), shown()]
