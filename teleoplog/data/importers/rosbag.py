"""ROS 1 and ROS 2 bags (rosbags' AnyReader): joint states and transforms into a log.

A JointState topic becomes ``/robot/joint_states`` with one fixed joint order: the
``joints`` given, or else the order of the first message; every later message is
re-ordered by name to it (a message lacking one of those joints is an error, as is one
whose set of joints changes when no ``joints`` are given). TFMessage topics become
``/tf`` (``*/tf_static`` becomes ``/tf_static``). Header stamps are kept; each
message's log time is the time the bag recorded it. Messages are re-serialized as
ROS 2 CDR whatever the bag's ROS version.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError

from teleoplog.data.demo_logs import demonstration_writer
from teleoplog.data.importers.layout import check_split, log_path, number_within_groups, task_label
from teleoplog.errors import ImportFormatError, TeleoplogError
from teleoplog.log import LogWriter
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.mcap_file import open_regular_file
from teleoplog.log.time_base import RECORDED_TIME_BASE
from teleoplog.log.topics import ROBOT_JOINT_STATES, TF, TF_STATIC
from teleoplog.provenance import provenance

_BAG_SUFFIXES = (".bag", ".mcap", ".db3")


@dataclass(frozen=True)
class BagPlan:
    """What one bag import reads and writes: source topic -> log topic."""

    joint_topic: str | None
    tf_topics: dict[str, str]


def bag_inputs(bag: Path) -> list[Path]:
    """The files of a bag (a ROS 2 bag is a folder), for the provenance record."""
    return sorted(p for p in bag.rglob("*") if p.is_file()) if bag.is_dir() else [bag]


def _open(bag: Path) -> AnyReader:
    if not bag.exists():
        raise ImportFormatError(f"no such bag: {bag}")
    if not bag.is_dir():  # a FIFO or a device is refused before rosbags waits on it
        open_regular_file(bag, "a ROS bag", ImportFormatError).close()
    try:
        reader = AnyReader([bag], default_typestore=t.typestore())
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError, TypeError, IndexError,
            struct.error, EOFError) as error:  # rosbags' parsers on a file that is no bag
        detail = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise ImportFormatError(f"{bag} is not a readable ROS bag: {detail}") from None
    return reader


def plan_topics(reader: AnyReader, bag: Path, joint_topic: str | None) -> BagPlan:
    """Pick the JointState topic and the TF topics of a bag."""
    by_type: dict[str, list[str]] = {}
    for connection in reader.connections:
        topics = by_type.setdefault(connection.msgtype, [])
        if connection.topic not in topics:
            topics.append(connection.topic)
    joint_topics = sorted(by_type.get(t.JOINT_STATE, []))
    if joint_topic is not None:
        if joint_topic not in joint_topics:
            found = ", ".join(joint_topics) or "none"
            raise ImportFormatError(
                f"{bag} has no JointState topic {joint_topic!r} (JointState topics: {found})")
    elif len(joint_topics) > 1:
        raise ImportFormatError(f"{bag} has several JointState topics ({', '.join(joint_topics)}):"
                                " choose one with --joint-topic")
    elif joint_topics:
        joint_topic = joint_topics[0]
    tf_topics = {topic: TF_STATIC if topic.rstrip("/").endswith("tf_static") else TF
                 for topic in sorted(by_type.get(t.TF_MESSAGE, []))}
    if joint_topic is None and not tf_topics:
        found = ", ".join(sorted({c.topic for c in reader.connections})) or "none"
        raise ImportFormatError(f"{bag} has no JointState or TFMessage topic (topics: {found})")
    return BagPlan(joint_topic, tf_topics)


class _JointOrder:
    """Re-orders JointState arrays to one joint order (given, or the first message's)."""

    def __init__(self, topic: str, joints: Sequence[str] | None) -> None:
        self.topic = topic
        self.names: tuple[str, ...] | None = tuple(joints) if joints else None
        self.given = bool(joints)

    def arrays(self, msg: Any, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        names = list(msg.name)
        if self.names is None:
            if len(set(names)) != len(names):
                raise ImportFormatError(f"{self.topic}: message {index} repeats a joint name")
            self.names = tuple(names)
        position = {n: i for i, n in enumerate(names)}
        missing = [n for n in self.names if n not in position]
        if missing or (not self.given and len(names) != len(self.names)):
            what = f"lacks {', '.join(missing[:5])}" if missing else "has other joints"
            raise ImportFormatError(
                f"{self.topic}: message {index} {what} (joints of the first message: "
                f"{len(self.names)}); choose the joints present in every message with --joints")
        order = np.array([position[n] for n in self.names], dtype=np.intp)
        out = []
        for field in ("position", "velocity", "effort"):
            values = np.asarray(getattr(msg, field), dtype=np.float64)
            if len(values) == len(names):
                out.append(values[order])
            elif len(values) == 0 and field != "position":
                out.append(values)
            else:
                raise ImportFormatError(f"{self.topic}: message {index} has {len(names)} joints "
                                        f"but {len(values)} {field} values")
        return out[0], out[1], out[2]


def _transform(tf: Any) -> Any:
    tr, q = tf.transform.translation, tf.transform.rotation
    return m.transform_stamped(m.stamp_to_ns(tf.header.stamp), tf.header.frame_id,
                               tf.child_frame_id, (tr.x, tr.y, tr.z), (q.x, q.y, q.z, q.w))


def _copy_messages(reader: AnyReader, plan: BagPlan, order: _JointOrder | None,
                   writer: LogWriter) -> dict[str, int]:
    counts = {ROBOT_JOINT_STATES: 0, TF: 0, TF_STATIC: 0}
    wanted = [c for c in reader.connections
              if c.topic == plan.joint_topic and c.msgtype == t.JOINT_STATE
              or c.topic in plan.tf_topics and c.msgtype == t.TF_MESSAGE]
    for connection, log_time, raw in reader.messages(connections=wanted):
        try:
            msg = reader.deserialize(raw, connection.msgtype)
        except Exception as error:  # rosbags raises several types for bad payloads
            raise ImportFormatError(f"cannot decode a {connection.msgtype} message on "
                                    f"{connection.topic}: {error}") from None
        if connection.msgtype == t.JOINT_STATE and order is not None:
            position, velocity, effort = order.arrays(msg, counts[ROBOT_JOINT_STATES])
            out = m.joint_state(m.stamp_to_ns(msg.header.stamp), order.names or (), position,
                                velocity, effort)
            out.header.frame_id = msg.header.frame_id
            writer.write(ROBOT_JOINT_STATES, t.JOINT_STATE, out, log_time)
            counts[ROBOT_JOINT_STATES] += 1
        else:
            topic = plan.tf_topics[connection.topic]
            writer.write(topic, t.TF_MESSAGE,
                         m.tf_message([_transform(tf) for tf in msg.transforms]), log_time)
            counts[topic] += 1
    return {topic: n for topic, n in counts.items() if n}


def import_rosbag(
    bags: Sequence[Path | str],
    out_dir: Path | str,
    *,
    joints: Sequence[str] | None = None,
    joint_topic: str | None = None,
    task: str | None = None,
    split: str = "train",
) -> list[Path]:
    """Convert bags into ``out_dir/<split>/<task>/<n>.mcap`` logs (one per bag).

    ``task`` defaults to each bag's name (as a task label); ``n`` numbers the bags of
    one task in the order given. A bag that fails leaves no output file of its own.
    """
    check_split(split)
    if not bags:
        raise ImportFormatError("no bags given")
    paths = [Path(b) for b in bags]
    labels = [task_label(task) if task else task_label(_bag_name(p)) for p in paths]
    written = []
    for bag, label, repetition in zip(paths, labels, number_within_groups(labels), strict=True):
        reader = _open(bag)
        try:
            plan = plan_topics(reader, bag, joint_topic)
            order = _JointOrder(ROBOT_JOINT_STATES, joints) if plan.joint_topic else None
            topics = {**({plan.joint_topic: ROBOT_JOINT_STATES} if plan.joint_topic else {}),
                      **plan.tf_topics}
            info = {
                "dataset": "rosbag", "task": label, "split": split,
                "repetition": str(repetition), "source": bag.name,
                "ros_version": "2" if reader.is2 else "1", "topics": topics,
            }
            config = {"joints": list(joints) if joints else None, "joint_topic": joint_topic,
                      "task": label, "split": split}
            made_by = provenance("import rosbag", config, inputs=bag_inputs(bag))
            path = log_path(Path(out_dir), split, label, repetition)
            with demonstration_writer(path, info, made_by, RECORDED_TIME_BASE) as writer:
                counts = _copy_messages(reader, plan, order, writer)
                if order is not None and order.names is not None:
                    writer.add_metadata("joints", {"names": list(order.names)})
                if not counts:
                    raise ImportFormatError(f"{bag}: its JointState and TF topics have no messages")
        except TeleoplogError:
            raise
        except Exception as error:  # a damaged bag fails inside rosbags in many ways
            raise ImportFormatError(f"{bag}: cannot be read: {error}") from None
        finally:
            reader.close()
        written.append(path)
    return written


def _bag_name(bag: Path) -> str:
    return bag.stem if bag.suffix in _BAG_SUFFIXES else bag.name
