"""The message types of one file, from the schemas the file itself holds.

A ``ros2msg`` (or ``ros2idl``) schema is parsed from its text with rosbags. When every
type it defines that teleoplog also knows has the same fields, the message is decoded by
the project's typestore (the columnar fast path relies on it); otherwise, or for a type
no project knows (``my_msgs/msg/Foo``), by a typestore of the file's own definitions.
A file whose ``teleoplog_msgs`` type differs from this version's (an older or newer
teleoplog) is decoded by the file's definition, with a :class:`SchemaMismatchWarning`
naming the type: the message is what the file says it is. ``ros1msg`` schemas decode
ROS 1 messages the same way, and ``json`` messages are parsed as JSON. Any other
encoding is a :class:`SchemaError` naming it.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from mcap.records import Channel, Schema
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from teleoplog.errors import SchemaError
from teleoplog.log import types as t

PROJECT_PACKAGE = "teleoplog_msgs/"


class SchemaMismatchWarning(UserWarning):
    """A file's own definition of a teleoplog type differs from this version's."""


@dataclass(frozen=True)
class Decoder:
    """How the messages of one channel are decoded."""

    typename: str
    decode: Callable[[bytes], Any]
    project_type: bool
    """True when decoded by the project's typestore (same definition as this version's)."""


def _ros2_name(name: str) -> str:
    """``pkg/Type`` (ROS 1, some writers) as ``pkg/msg/Type``."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


def _fields(definition: Any) -> list:
    consts, fields = definition[:2]
    return [sorted(consts), [(name.lower(), node) for name, node in fields]]


def _parse(schema: Schema, typename: str) -> dict[str, Any]:
    text = schema.data.decode("utf-8")
    if schema.encoding == "ros2idl":
        return dict(get_types_from_idl(text))
    return dict(get_types_from_msg(text, typename))


def _store_of(definitions: dict[str, Any]):
    """A typestore of ``definitions``: on ROS 2 Humble's when they agree with it, else alone."""
    for base in (Stores.ROS2_HUMBLE, Stores.EMPTY):
        store = get_typestore(base)
        try:
            store.register(definitions)
        except Exception:  # rosbags' TypesysError on a conflicting standard type
            continue
        return store
    raise SchemaError("its definitions conflict with each other")


class FileTypes:
    """Decoders for the channels of one file, built on first use."""

    def __init__(self, name: str, schemas: dict[int, Schema]) -> None:
        self.name = name
        self._schemas = schemas
        self._decoders: dict[tuple[int, str], Decoder] = {}

    def typename(self, channel: Channel) -> str:
        """The type name a channel's schema gives (ROS 2 spelling), or ''."""
        schema = self._schemas.get(channel.schema_id)
        if schema is None:
            return ""
        return _ros2_name(schema.name) if schema.encoding.startswith("ros") else schema.name

    def decoder(self, channel: Channel) -> Decoder:
        """The decoder of a channel's messages; SchemaError when none can be built."""
        key = (channel.schema_id, channel.message_encoding)
        decoder = self._decoders.get(key)
        if decoder is None:
            decoder = self._decoders[key] = self._build(channel)
        return decoder

    def _build(self, channel: Channel) -> Decoder:
        schema = self._schemas.get(channel.schema_id)
        typename = self.typename(channel)
        encoding = channel.message_encoding
        if encoding == "json":
            return Decoder(typename, _json, False)
        if encoding not in ("cdr", "ros1"):
            raise SchemaError(f"{self.name}: topic {channel.topic!r} holds {encoding!r} "
                              "messages; teleoplog decodes cdr (ROS 2), ros1 and json")
        if schema is None or not schema.data:
            if encoding == "cdr" and typename in t.typestore().types:
                return Decoder(typename, lambda data: t.deserialize(data, typename), True)
            raise SchemaError(f"{self.name}: topic {channel.topic!r} has no schema to "
                              "decode its messages by")
        try:
            definitions = _parse(schema, typename)
        except Exception as error:  # rosbags' parser raises its own types
            raise SchemaError(f"{self.name}: the schema of {typename} cannot be parsed: "
                              f"{str(error).splitlines()[0] if str(error) else error}") from None
        if encoding == "cdr" and self._same_as_project(typename, definitions):
            return Decoder(typename, lambda data: t.deserialize(data, typename), True)
        try:
            store = _store_of(definitions)
        except SchemaError as error:
            raise SchemaError(f"{self.name}: the schema of {typename}: {error}") from None
        if typename not in store.types:
            raise SchemaError(f"{self.name}: the schema {schema.name} defines no {typename}")
        read = store.deserialize_cdr if encoding == "cdr" else store.deserialize_ros1

        def decode(data: bytes) -> Any:
            try:
                return read(data, typename)
            except Exception as error:
                raise SchemaError(f"cannot decode a {typename} message: {error}") from error

        return Decoder(typename, decode, False)

    def _same_as_project(self, typename: str, definitions: dict[str, Any]) -> bool:
        """True when the project knows ``typename`` and every type of the schema that it
        knows has the same fields; warns when one of the project's own types differs."""
        known = t.typestore().fielddefs
        same = typename in known
        for name, definition in definitions.items():
            if name in known and _fields(known[name]) != _fields(definition):
                same = False
                if name.startswith(PROJECT_PACKAGE):
                    ours = ", ".join(f for f, _ in known[name][1])
                    theirs = ", ".join(f for f, _ in definition[1])
                    warnings.warn(f"{self.name}: its {name} differs from this version's "
                                  f"({theirs} instead of {ours}): read by the file's own "
                                  "definition", SchemaMismatchWarning, stacklevel=5)
        return same


def _json(data: bytes) -> Any:
    try:
        return json.loads(data)
    except (ValueError, UnicodeDecodeError) as error:
        raise SchemaError(f"cannot decode a JSON message: {error}") from None
