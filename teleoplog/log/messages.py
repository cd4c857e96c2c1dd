"""Builders of the messages teleoplog writes, from plain arrays and integer-ns stamps."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from teleoplog.log import types as t
from teleoplog.timebase import NS_PER_S, check_stamp_ns


def header(stamp_ns: int, frame_id: str = "") -> Any:
    """A std_msgs/Header for an integer-nanosecond stamp."""
    time_cls = t.message_class("builtin_interfaces/msg/Time")
    header_cls = t.message_class("std_msgs/msg/Header")
    sec, nanosec = divmod(check_stamp_ns(stamp_ns, "a message"), NS_PER_S)
    return header_cls(stamp=time_cls(sec=sec, nanosec=nanosec), frame_id=frame_id)


def stamp_to_ns(stamp: Any) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def _f64(values: Sequence[float] | np.ndarray | None) -> np.ndarray:
    if values is None:
        return np.zeros(0, dtype=np.float64)
    return np.ascontiguousarray(values, dtype=np.float64).reshape(-1)


def joint_state(
    stamp_ns: int,
    names: Sequence[str],
    position: np.ndarray,
    velocity: np.ndarray | None = None,
    effort: np.ndarray | None = None,
    frame_id: str = "",
) -> Any:
    """sensor_msgs/JointState."""
    return t.message_class(t.JOINT_STATE)(
        header=header(stamp_ns, frame_id), name=list(names), position=_f64(position),
        velocity=_f64(velocity), effort=_f64(effort),
    )


WORLD_FRAME = "world"
"""The frame of every position teleoplog writes (docs/log-format.md, "Units")."""


def named_vector(stamp_ns: int, names: Sequence[str], values: np.ndarray) -> Any:
    """A named vector of channels as a sensor_msgs/JointState: the channel names in
    ``name``, the values in ``position`` (m or rad), ``frame_id`` the world frame its
    Cartesian channels are in. Every viewer plots it by channel name."""
    return joint_state(stamp_ns, names, values, frame_id=WORLD_FRAME)


def reference_vector(stamp_ns: int, names: Sequence[str], values: np.ndarray) -> Any:
    """teleoplog_msgs/ReferenceVector (the named vector of earlier versions; still read)."""
    return t.message_class(t.REFERENCE_VECTOR)(
        header=header(stamp_ns), names=list(names), values=_f64(values)
    )


def packet(
    seq: int, send_ns: int, receive_ns: int, names: Sequence[str], values: np.ndarray
) -> Any:
    """teleoplog_msgs/Packet (header stamp = receive time)."""
    return t.message_class(t.PACKET)(
        header=header(receive_ns), seq=int(seq), send_time_ns=int(send_ns),
        receive_time_ns=int(receive_ns), names=list(names), values=_f64(values),
    )


def point_stamped(stamp_ns: int, xyz: Sequence[float], frame_id: str = "world") -> Any:
    """geometry_msgs/PointStamped."""
    point_cls = t.message_class("geometry_msgs/msg/Point")
    x, y, z = (float(v) for v in xyz)
    return t.message_class(t.POINT_STAMPED)(
        header=header(stamp_ns, frame_id), point=point_cls(x=x, y=y, z=z)
    )


def transform_stamped(
    stamp_ns: int, parent: str, child: str, xyz: Sequence[float], quat_xyzw: Sequence[float]
) -> Any:
    """geometry_msgs/TransformStamped."""
    vector_cls = t.message_class("geometry_msgs/msg/Vector3")
    quat_cls = t.message_class("geometry_msgs/msg/Quaternion")
    transform_cls = t.message_class("geometry_msgs/msg/Transform")
    x, y, z = (float(v) for v in xyz)
    qx, qy, qz, qw = (float(v) for v in quat_xyzw)
    return t.message_class("geometry_msgs/msg/TransformStamped")(
        header=header(stamp_ns, parent), child_frame_id=child,
        transform=transform_cls(
            translation=vector_cls(x=x, y=y, z=z), rotation=quat_cls(x=qx, y=qy, z=qz, w=qw)
        ),
    )


def tf_message(transforms: Sequence[Any]) -> Any:
    """tf2_msgs/TFMessage."""
    return t.message_class(t.TF_MESSAGE)(transforms=list(transforms))


def pose_stamped(
    stamp_ns: int, xyz: Sequence[float], quat_xyzw: Sequence[float], frame_id: str = "world"
) -> Any:
    """geometry_msgs/PoseStamped."""
    point_cls = t.message_class("geometry_msgs/msg/Point")
    quat_cls = t.message_class("geometry_msgs/msg/Quaternion")
    pose_cls = t.message_class("geometry_msgs/msg/Pose")
    x, y, z = (float(v) for v in xyz)
    qx, qy, qz, qw = (float(v) for v in quat_xyzw)
    return t.message_class(t.POSE_STAMPED)(
        header=header(stamp_ns, frame_id),
        pose=pose_cls(position=point_cls(x=x, y=y, z=z),
                      orientation=quat_cls(x=qx, y=qy, z=qz, w=qw)),
    )


def compressed_image(stamp_ns: int, data: bytes, image_format: str, frame_id: str = "") -> Any:
    """sensor_msgs/CompressedImage (format 'jpeg' or 'png')."""
    return t.message_class(t.COMPRESSED_IMAGE)(
        header=header(stamp_ns, frame_id), format=image_format,
        data=np.frombuffer(data, dtype=np.uint8),
    )
