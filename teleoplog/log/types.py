"""Message types of teleoplog logs: ROS 2 standard types plus the custom ones of schemas/.

Every message is serialized to ROS 2 CDR by rosbags' typestore, never by hand. Custom
types are read at run time from the ``.msg`` files under ``schemas/<package>/msg/``.
"""

from __future__ import annotations

import functools
import os
import struct
from pathlib import Path
from typing import Any

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from teleoplog.errors import ConfigError, SchemaError

JOINT_STATE = "sensor_msgs/msg/JointState"
REFERENCE_VECTOR = "teleoplog_msgs/msg/ReferenceVector"
PACKET = "teleoplog_msgs/msg/Packet"
PREDICTOR_STATE = "teleoplog_msgs/msg/PredictorState"
ROBOT_STATUS = "teleoplog_msgs/msg/RobotStatus"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
POINT_STAMPED = "geometry_msgs/msg/PointStamped"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
COMPRESSED_IMAGE = "sensor_msgs/msg/CompressedImage"
STRING = "std_msgs/msg/String"

NAMED_VECTOR_TYPES = (JOINT_STATE, REFERENCE_VECTOR)
"""Types of a named vector of channels: a JointState (names in ``name``, values in
``position``: what teleoplog writes) or a ReferenceVector (logs of earlier versions)."""
SEPARATOR = "=" * 80


def schemas_dir() -> Path:
    """Folder of the project's ``.msg`` files (override with TELEOPLOG_SCHEMAS)."""
    override = os.environ.get("TELEOPLOG_SCHEMAS")
    if override:
        return Path(override)
    return Path(__file__).resolve().parents[2] / "schemas"


@functools.cache
def typestore() -> Typestore:
    """The ROS 2 Humble typestore extended with teleoplog's custom messages."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    root = schemas_dir()
    msg_files = sorted(root.glob("*/msg/*.msg"))
    if not msg_files:
        raise SchemaError(f"no .msg schema files found under {root}")
    definitions: dict[str, Any] = {}
    for path in msg_files:
        typename = f"{path.parent.parent.name}/msg/{path.stem}"
        definitions.update(get_types_from_msg(path.read_text(), typename))
    store.register(definitions)
    return store


def _msg_file(typename: str) -> Path | None:
    package, _, name = typename.partition("/msg/")
    path = schemas_dir() / package / "msg" / f"{name}.msg"
    return path if path.is_file() else None


@functools.cache
def message_definition(typename: str) -> bytes:
    """The ``ros2msg`` schema text of a type, with its dependencies, for the MCAP schema.

    A type of schemas/ is embedded as its ``.msg`` file, comments included (units,
    allowed values), followed by its dependencies as rosbags writes them.
    """
    try:
        text, _ = typestore().generate_msgdef(typename, ros_version=2)
    except Exception as error:  # rosbags raises its own types for unknown names
        raise SchemaError(f"unknown message type {typename!r}") from error
    own = _msg_file(typename)
    if own is not None:
        _, separator, dependencies = text.partition(SEPARATOR + "\n")
        text = own.read_text().rstrip("\n") + "\n" + separator + dependencies
    return text.encode()


def message_class(typename: str) -> type:
    """The rosbags dataclass of a message type."""
    try:
        return typestore().types[typename]
    except KeyError:
        raise SchemaError(f"unknown message type {typename!r}") from None


def serialize(message: Any, typename: str) -> bytes:
    """CDR bytes of a message (rosbags); ConfigError when a field does not fit its CDR type
    (the int32 seconds of a stamp past 2038), whichever code built the message."""
    try:
        return bytes(typestore().serialize_cdr(message, typename))
    except struct.error as error:
        raise ConfigError(f"a {typename} message holds a value out of range for its CDR type "
                          f"({error}): a time stamp past 2038-01-19 03:14:07 UTC? (a ROS 2 "
                          "builtin_interfaces/Time holds 32-bit seconds)") from None


def deserialize(data: bytes, typename: str) -> Any:
    """A message from CDR bytes (rosbags); SchemaError if the bytes do not fit the type."""
    try:
        return typestore().deserialize_cdr(data, typename)
    except Exception as error:
        raise SchemaError(f"cannot decode a {typename} message: {error}") from error
