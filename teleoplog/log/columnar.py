"""Columnar access: one call returns a topic as ``(stamps_ns, values[T, C], names)``.

Messages whose variable-length parts (names, frame id) are the same share one byte
layout, so their values sit at the same offsets in every payload. The layout is found
once per payload length by serializing the first message with rosbags twice, with every
varying field set to all-zero and to all-one bytes: the bytes that differ are the
varying ones. All payloads of that length are then stacked into one byte matrix and the
stamps and values are read with a single numpy view. A payload whose fixed bytes differ
from the first one (other names, say) is decoded message by message, so the result is
always what per-message decoding gives.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplog.errors import LogFormatError, SchemaError
from teleoplog.log import types as t
from teleoplog.log.messages import stamp_to_ns

if TYPE_CHECKING:
    from teleoplog.log.reader import LogReader


@dataclass(frozen=True)
class Columns:
    """One topic as arrays; ``stamps_ns`` are header stamps, ``log_times_ns`` MCAP log times."""

    stamps_ns: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]
    log_times_ns: np.ndarray

    def column(self, name: str) -> np.ndarray:
        """The values of one named channel."""
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no channel {name!r} (channels: {', '.join(self.names)})") from None

    def select(self, names: Sequence[str]) -> np.ndarray:
        """Values of the named channels, in the order given."""
        return np.stack([self.column(n) for n in names], axis=1) if names else self.values[:, :0]


@dataclass(frozen=True)
class _ArraySpec:
    """How to read one float64 array field and its channel names from a message type."""

    names_of: Callable[[Any], Sequence[str]]
    array_field: str
    varying_int_fields: tuple[tuple[str, int, int], ...] = ()
    varying_arrays: tuple[str, ...] = ()
    """(field, value with all bytes zero, value with all bytes one) of varying integers."""


_ARRAY_SPECS: dict[str, dict[str, _ArraySpec]] = {
    t.JOINT_STATE: {
        f: _ArraySpec(lambda msg: msg.name, f, (), ("position", "velocity", "effort"))
        for f in ("position", "velocity", "effort")
    },
    t.REFERENCE_VECTOR: {"values": _ArraySpec(lambda msg: msg.names, "values")},
    t.PACKET: {
        "values": _ArraySpec(
            lambda msg: msg.names, "values",
            (("seq", 0, 0xFFFFFFFF), ("send_time_ns", 0, -1), ("receive_time_ns", 0, -1)),
        )
    },
    t.PREDICTOR_STATE: {"beta": _ArraySpec(lambda msg: msg.names, "beta")},
}
_DEFAULT_FIELD = {t.JOINT_STATE: "position", t.REFERENCE_VECTOR: "values", t.PACKET: "values",
                  t.PREDICTOR_STATE: "beta"}

_SCALAR_FIELDS: dict[str, dict[str, tuple[str, ...]]] = {
    t.POINT_STAMPED: {"point": ("point.x", "point.y", "point.z")},
    t.POSE_STAMPED: {"pose": ("pose.position.x", "pose.position.y", "pose.position.z",
                              "pose.orientation.x", "pose.orientation.y",
                              "pose.orientation.z", "pose.orientation.w")},
    t.PREDICTOR_STATE: {"scalars": ("alpha", "tau_f", "tau_b")},
}


def _read_tf_topic(reader: LogReader, topic: str, log_times: np.ndarray,
                   payloads: list[bytes]) -> Columns:
    """TFMessage as columns ``<child>.x .. <child>.qw``, one row per message.

    Every message must carry the same child frames in the same order (what teleoplog
    writes); the stamp is the first transform's.
    """
    axes = ("x", "y", "z", "qx", "qy", "qz", "qw")
    rows, stamps, names = [], [], None
    for i, payload in enumerate(payloads):
        msg = reader.decode(topic, payload)
        children = tuple(tf.child_frame_id for tf in msg.transforms)
        if names is None:
            names = children
        elif children != names:
            raise LogFormatError(f"topic {topic!r}: the set of frames changes at message {i}")
        row = []
        for tf in msg.transforms:
            tr, rot = tf.transform.translation, tf.transform.rotation
            row.extend((tr.x, tr.y, tr.z, rot.x, rot.y, rot.z, rot.w))
        rows.append(row)
        stamps.append(stamp_to_ns(msg.transforms[0].header.stamp) if msg.transforms else 0)
    columns = tuple(f"{child}.{axis}" for child in (names or ()) for axis in axes)
    values = np.array(rows, dtype=np.float64).reshape(len(rows), len(columns))
    return Columns(np.array(stamps, dtype=np.int64), values, columns, log_times)


def _get(msg: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        msg = getattr(msg, part)
    return msg


def read_columns(reader: LogReader, topic: str, field: str | None = None) -> Columns:
    """Read ``topic`` as columns (fast for JointState, ReferenceVector and Packet arrays).

    ``field`` picks what to read: ``position`` / ``velocity`` / ``effort`` of a
    JointState, ``values`` of a ReferenceVector or Packet, ``beta`` or ``scalars``
    (alpha, tau_f, tau_b) of a PredictorState, ``point`` of a PointStamped, ``pose`` of
    a PoseStamped.
    """
    typename = reader.topic_type(topic)
    log_times, payloads = reader.raw(topic)
    scalar_fields = _SCALAR_FIELDS.get(typename, {})
    field = field or _DEFAULT_FIELD.get(typename) or next(iter(scalar_fields), None)
    if field in _ARRAY_SPECS.get(typename, {}):
        return _read_array_topic(reader, topic, typename, _ARRAY_SPECS[typename][field],
                                 log_times, payloads)
    if typename == t.TF_MESSAGE and field in (None, "transforms"):
        return _read_tf_topic(reader, topic, log_times, payloads)
    if field in _SCALAR_FIELDS.get(typename, {}):
        return _read_scalar_topic(reader, topic, _SCALAR_FIELDS[typename][field],
                                  log_times, payloads)
    raise SchemaError(f"topic {topic!r} ({typename}) has no numeric field {field!r} to read")


def _read_scalar_topic(reader: LogReader, topic: str, fields: tuple[str, ...],
                       log_times: np.ndarray, payloads: list[bytes]) -> Columns:
    n = len(payloads)
    stamps = np.empty(n, dtype=np.int64)
    values = np.empty((n, len(fields)), dtype=np.float64)
    for i, payload in enumerate(payloads):
        msg = reader.decode(topic, payload)
        stamps[i] = stamp_to_ns(msg.header.stamp)
        values[i] = [float(_get(msg, f)) for f in fields]
    names = tuple(f.rsplit(".", 1)[-1] for f in fields)
    return Columns(stamps, values, names, log_times)


@dataclass(frozen=True)
class _Layout:
    fixed_runs: tuple[tuple[int, int], ...]
    """Byte ranges [start, stop) that are the same in every message of this layout."""
    values_offset: int
    stamp_offset: int


def _runs(mask: np.ndarray) -> tuple[tuple[int, int], ...]:
    """Contiguous [start, stop) ranges where ``mask`` is True."""
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return tuple(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(),
                     strict=True))


def _set_varying(msg: Any, spec: _ArraySpec, ones: bool) -> Any:
    """A copy of ``msg`` with every varying field all-zero (or all-one) bytes."""
    probe = copy.deepcopy(msg)
    stamp = probe.header.stamp
    stamp.sec, stamp.nanosec = (-1, 0xFFFFFFFF) if ones else (0, 0)
    for name, zero, one in spec.varying_int_fields:
        setattr(probe, name, one if ones else zero)
    for name in {spec.array_field, *spec.varying_arrays}:
        array = np.asarray(getattr(probe, name), dtype=np.float64)
        fill = np.frombuffer(b"\xff" * 8, dtype=np.float64)[0] if ones else 0.0
        setattr(probe, name, np.full(array.shape, fill))
    return probe


def _first_difference(a: bytes, b: bytes) -> int:
    diff = np.frombuffer(a, np.uint8) != np.frombuffer(b, np.uint8)
    return int(np.argmax(diff)) if diff.any() else -1


def _layout(msg: Any, spec: _ArraySpec, typename: str) -> _Layout | None:
    zeros = t.serialize(_set_varying(msg, spec, ones=False), typename)
    ones = t.serialize(_set_varying(msg, spec, ones=True), typename)
    if len(zeros) != len(ones):
        return None
    fixed_mask = np.frombuffer(zeros, np.uint8) == np.frombuffer(ones, np.uint8)
    # Locate the array and the stamp: vary one of them only.
    only_values = _set_varying(msg, spec, ones=False)
    setattr(only_values, spec.array_field,
            np.full(len(getattr(msg, spec.array_field)), np.frombuffer(b"\xff" * 8, np.float64)[0]))
    only_stamp = _set_varying(msg, spec, ones=False)
    only_stamp.header.stamp.sec = -1
    values_offset = _first_difference(zeros, t.serialize(only_values, typename))
    stamp_offset = _first_difference(zeros, t.serialize(only_stamp, typename))
    if stamp_offset < 0 or (values_offset < 0 and len(getattr(msg, spec.array_field))):
        return None
    return _Layout(_runs(fixed_mask), values_offset, stamp_offset)


def _read_array_topic(reader: LogReader, topic: str, typename: str, spec: _ArraySpec,
                      log_times: np.ndarray, payloads: list[bytes]) -> Columns:
    n = len(payloads)
    if n == 0:
        return Columns(np.zeros(0, np.int64), np.zeros((0, 0)), (), log_times)
    first = reader.decode(topic, payloads[0])
    names = tuple(spec.names_of(first))
    width = len(getattr(first, spec.array_field))
    stamps = np.empty(n, dtype=np.int64)
    values = np.empty((n, width), dtype=np.float64)
    done = np.zeros(n, dtype=bool)
    lengths = np.fromiter((len(p) for p in payloads), dtype=np.int64, count=n)
    for length in np.unique(lengths):
        rows = np.flatnonzero(lengths == length)
        template = reader.decode(topic, payloads[rows[0]])
        same_shape = len(getattr(template, spec.array_field)) == width
        if tuple(spec.names_of(template)) != names or not same_shape:
            continue
        layout = _layout(template, spec, typename)
        if layout is None:
            continue
        block = np.frombuffer(b"".join(payloads[i] for i in rows), np.uint8).reshape(len(rows), -1)
        same = np.ones(len(rows), dtype=bool)
        for start, stop in layout.fixed_runs:
            same &= (block[:, start:stop] == block[0, start:stop]).all(axis=1)
        good = rows[same]
        block = block[same]
        o = layout.stamp_offset
        sec = np.ascontiguousarray(block[:, o:o + 4]).view("<i4")[:, 0].astype(np.int64)
        nanosec = np.ascontiguousarray(block[:, o + 4:o + 8]).view("<u4")[:, 0].astype(np.int64)
        stamps[good] = sec * 1_000_000_000 + nanosec - reader.epoch_ns  # the time base's clock
        if width:
            v = layout.values_offset
            values[good] = np.ascontiguousarray(block[:, v:v + 8 * width]).view("<f8")
        done[good] = True
    for i in np.flatnonzero(~done):
        msg = reader.decode(topic, payloads[i])
        if tuple(spec.names_of(msg)) != names:
            raise LogFormatError(f"topic {topic!r}: channel names change at message {i}")
        row = getattr(msg, spec.array_field)
        if len(row) != width:
            raise LogFormatError(f"topic {topic!r}: {spec.array_field} has {len(row)} values at "
                                 f"message {i}, {width} in the first message")
        stamps[i] = stamp_to_ns(msg.header.stamp)
        values[i] = row
    return Columns(stamps, values, names, log_times)


def numeric_fields(typename: str) -> tuple[str, ...]:
    """The fields of a message type that :func:`read_columns` can read, default first."""
    fields = list(_ARRAY_SPECS.get(typename, {}))
    default = _DEFAULT_FIELD.get(typename)
    if default in fields:
        fields.remove(default)
        fields.insert(0, default)
    fields += [f for f in _SCALAR_FIELDS.get(typename, {}) if f not in fields]
    if typename == t.TF_MESSAGE:
        fields.append("transforms")
    return tuple(fields)
