"""What a replay output holds, read once as arrays for the viewer (docs/log-format.md)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.errors import LogFormatError
from teleoplog.log import Columns, LogReader, TruncatedLogWarning
from teleoplog.log import topics as tp
from teleoplog.log.messages import stamp_to_ns
from teleoplog.timebase import NS_PER_S

REQUIRED_TOPICS: tuple[str, ...] = (
    tp.OPERATOR_REFERENCE, tp.PREDICTOR_STATE, tp.CONTROLLER_REFERENCE, tp.ROBOT_ACHIEVED,
    tp.OPERATOR_FEEDBACK,
)
"""Topics every replay writes, with or without IK; a log without them is not a replay."""

REFERENCE_STREAMS: dict[str, str] = {
    "ideal": tp.OPERATOR_REFERENCE,
    "delayed": tp.PREDICTOR_DELAYED,
    "predicted": tp.PREDICTOR_PREDICTED,
    "commanded": tp.CONTROLLER_REFERENCE,
    "achieved": tp.ROBOT_ACHIEVED,
    "feedback": tp.OPERATOR_FEEDBACK,
    "undelayed": tp.ROBOT_UNDELAYED,
}
"""The reference-vector streams of a replay by role, in the order they are drawn."""


@dataclass(frozen=True)
class PredictorTrace:
    """/predictor/state as arrays, one row per tick."""

    stamps_ns: np.ndarray
    modes: tuple[str, ...]
    tasks: tuple[str, ...]
    alpha: np.ndarray
    """S18 time modulation; NaN until estimated."""
    tau_f_s: np.ndarray
    """S8 forward delay of the latest packet; NaN before any."""
    tau_b_s: np.ndarray
    """S9 backward delay the robot anticipates."""
    beta_names: tuple[str, ...]
    beta: np.ndarray
    """S28 blending weight per channel, [T, C]."""
    task_names: tuple[str, ...]
    task_distances: np.ndarray
    """S17 distance to each task, [T, K] (NaN where not computed)."""


CAMERA_SIDES: dict[str, str] = {"robot": tp.CAMERA_PREFIX, "operator": tp.OPERATOR_CAMERA_PREFIX}
"""Camera topics by side: frames at capture (robot) and as the operator sees them (S7)."""


@dataclass(frozen=True)
class CameraStream:
    """One ``/robot/camera/<name>/compressed`` or ``/operator/camera/<name>/compressed`` topic."""

    side: str
    """``robot`` (stamp = capture time) or ``operator`` (stamp = display time)."""
    name: str
    stamps_ns: np.ndarray
    formats: tuple[str, ...]
    frames: tuple[bytes, ...]


@dataclass(frozen=True)
class ReplayData:
    """Everything ``teleoplog view`` draws, from one replay output."""

    path: Path
    references: dict[str, Columns]
    """Reference-vector streams present, by role (see REFERENCE_STREAMS)."""
    predictor: PredictorTrace
    packets_send_ns: np.ndarray
    packets_receive_ns: np.ndarray
    joint_states: Columns | None = None
    frames: Columns | None = None
    """/tf as columns ``<frame>.x .. <frame>.qw`` (root_link, hands, head, soles)."""
    cameras: tuple[CameraStream, ...] = ()
    robot_model: str | None = None
    summary: dict[str, Any] = field(default_factory=dict)
    """The replay's summary metadata (feedback RMS, modes, packets), empty if absent."""
    notes: tuple[str, ...] = field(default=())

    @property
    def tick_ns(self) -> np.ndarray:
        """The replay's tick times (robot clock)."""
        return self.predictor.stamps_ns

    @property
    def tau_f_per_packet_s(self) -> np.ndarray:
        """S8 forward delay of every received packet: receive - send, in seconds."""
        return (self.packets_receive_ns - self.packets_send_ns) / NS_PER_S


def _read_predictor(reader: LogReader) -> PredictorTrace:
    times, payloads = reader.raw(tp.PREDICTOR_STATE)
    n = len(payloads)
    stamps = np.empty(n, dtype=np.int64)
    alpha, tau_f, tau_b = np.empty(n), np.empty(n), np.empty(n)
    modes, tasks, beta, distances = [], [], [], []
    beta_names: tuple[str, ...] = ()
    task_names: tuple[str, ...] = ()
    for i, payload in enumerate(payloads):
        msg = reader.decode(tp.PREDICTOR_STATE, payload)
        stamps[i] = stamp_to_ns(msg.header.stamp)
        modes.append(str(msg.mode))
        tasks.append(str(msg.task))
        alpha[i], tau_f[i], tau_b[i] = msg.alpha, msg.tau_f, msg.tau_b
        if i == 0:
            beta_names, task_names = tuple(msg.names), tuple(msg.task_names)
        if tuple(msg.names) != beta_names or tuple(msg.task_names) != task_names:
            raise LogFormatError(f"{reader.path.name}: {tp.PREDICTOR_STATE} changes its channel "
                                 f"or task names at message {i}")
        beta.append(np.asarray(msg.beta, dtype=np.float64))
        distances.append(np.asarray(msg.task_distances, dtype=np.float64))
    return PredictorTrace(
        stamps_ns=stamps, modes=tuple(modes), tasks=tuple(tasks), alpha=alpha, tau_f_s=tau_f,
        tau_b_s=tau_b, beta_names=beta_names,
        beta=np.array(beta).reshape(n, len(beta_names)), task_names=task_names,
        task_distances=np.array(distances).reshape(n, len(task_names)),
    )


def _read_packets(reader: LogReader) -> tuple[np.ndarray, np.ndarray]:
    if not reader.has_topic(tp.RECEIVED_PACKETS):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    _, payloads = reader.raw(tp.RECEIVED_PACKETS)
    send = np.empty(len(payloads), dtype=np.int64)
    receive = np.empty(len(payloads), dtype=np.int64)
    for i, payload in enumerate(payloads):
        msg = reader.decode(tp.RECEIVED_PACKETS, payload)
        send[i], receive[i] = msg.send_time_ns, msg.receive_time_ns
    return send, receive


def _read_cameras(reader: LogReader) -> tuple[CameraStream, ...]:
    cameras = []
    for side, prefix in CAMERA_SIDES.items():
        for topic in reader.topics():
            if not (topic.startswith(prefix + "/") and topic.endswith("/compressed")):
                continue
            name = topic[len(prefix) + 1:-len("/compressed")].strip("/") or "camera"
            _, payloads = reader.raw(topic)
            stamps, formats, frames = [], [], []
            for payload in payloads:
                msg = reader.decode(topic, payload)
                stamps.append(stamp_to_ns(msg.header.stamp))
                formats.append(str(msg.format))
                frames.append(bytes(np.asarray(msg.data, dtype=np.uint8)))
            cameras.append(CameraStream(side, name, np.array(stamps, dtype=np.int64),
                                        tuple(formats), tuple(frames)))
    return tuple(cameras)


def read_replay(path: str | Path) -> ReplayData:
    """Read a replay output; LogFormatError if it is not MCAP or not a replay's output."""
    path = Path(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", TruncatedLogWarning)
        reader = LogReader(path)
    notes = tuple(str(w.message) for w in caught if issubclass(w.category, TruncatedLogWarning))
    missing = [topic for topic in REQUIRED_TOPICS if not reader.has_topic(topic)]
    if missing and reader.recovered:
        raise LogFormatError(f"{path} was cut off before {', '.join(missing)} "
                             f"({reader.recovery_note}); replay it again")
    if missing:
        raise LogFormatError(f"{path} is not a replay output (missing "
                             f"{', '.join(missing)}; make one with `teleoplog replay`)")
    references = {role: reader.columns(topic) for role, topic in REFERENCE_STREAMS.items()
                  if reader.has_topic(topic)}
    names = references["ideal"].names
    for role, columns in references.items():
        if columns.names != names:
            raise LogFormatError(f"{path.name}: {REFERENCE_STREAMS[role]} has other channels "
                                 f"than {tp.OPERATOR_REFERENCE}")
    predictor = _read_predictor(reader)
    if len(predictor.stamps_ns) == 0:
        raise LogFormatError(f"{path.name}: {tp.PREDICTOR_STATE} has no ticks")
    joints = reader.columns(tp.ROBOT_JOINT_STATES) if reader.has_topic(
        tp.ROBOT_JOINT_STATES) else None
    frames = reader.columns(tp.TF) if reader.has_topic(tp.TF) else None
    send, receive = _read_packets(reader)
    config = reader.metadata_value("provenance", "config", default={})
    robot_model = config.get("robot_model") if isinstance(config, dict) else None
    summary = {key: reader.metadata_value("replay", key)
               for key in reader.metadata().get("replay", {})}
    return ReplayData(
        path=path, references=references, predictor=predictor, packets_send_ns=send,
        packets_receive_ns=receive, joint_states=joints, frames=frames,
        cameras=_read_cameras(reader), robot_model=robot_model, summary=summary, notes=notes,
    )
