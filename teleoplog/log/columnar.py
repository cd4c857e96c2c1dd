"""Columnar access: one call returns a topic as ``(stamps_ns, values[T, C], names)``.

Messages whose variable-length parts (names, frame id) are the same share one byte
layout, so their values sit at the same offsets in every payload. The layout is found
once per payload length by serializing the first message with rosbags twice, with every
varying field set to all-zero and to all-one bytes: the bytes that differ are the
varying ones. All payloads of that length are then stacked into one byte matrix and the
stamps and values are read with a single numpy view. A payload whose fixed bytes differ
from the first one (other names, say) is decoded message by message, so the result is
always what per-message decoding gives. This fast path is taken only when the file's
definition of the type is the project's own; it reads chunk by chunk into preallocated
arrays.

Any other type (one teleoplog does not know, decoded by the file's own schema) is read
by its numeric leaves, named by their dotted paths (``value``, ``pose.position.x``,
``data[3]``), message by message: strings, bytes and the header are left out, arrays
are read when named (their length may vary from message to message), and the header
stamp, when there is one, gives the row's stamp (else the log time does).
"""

from __future__ import annotations

import copy
import dataclasses
import numbers
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from teleoplog.errors import LogFormatError, SchemaError
from teleoplog.log import types as t
from teleoplog.log.messages import stamp_to_ns


class _TopicCount(Protocol):
    count: int


class MessageSource(Protocol):
    """What the columns are read from: the part of :class:`teleoplog.log.reader.LogReader`
    this module uses (it never imports the reader, which imports it: it is handed one)."""

    epoch_ns: int

    def topics(self) -> Mapping[str, _TopicCount]: ...
    def topic_type(self, topic: str) -> str: ...
    def uses_project_type(self, topic: str) -> bool: ...
    def decode(self, topic: str, payload: bytes) -> Any: ...
    def batches(self, topic: str) -> Iterator[tuple[np.ndarray, list[bytes]]]: ...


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


def _read_tf_topic(reader: MessageSource, topic: str) -> Columns:
    """TFMessage as columns ``<child>.x .. <child>.qw``, one row per message.

    The frames are those of all messages, in the order they first appear; a message that
    does not carry a frame (a frame that comes and goes, as the predicted hands of
    ``/markers/tf``) has NaN in its columns. The stamp is the first transform's.
    """
    axes = ("x", "y", "z", "qx", "qy", "qz", "qw")
    rows: list[dict[str, tuple[float, ...]]] = []
    stamps, log_times = [], []
    frames: dict[str, int] = {}
    for times, payloads in reader.batches(topic):
        log_times.append(times)
        for payload in payloads:
            msg = reader.decode(topic, payload)
            row = {}
            for tf in msg.transforms:
                tr, rot = tf.transform.translation, tf.transform.rotation
                row[tf.child_frame_id] = (tr.x, tr.y, tr.z, rot.x, rot.y, rot.z, rot.w)
                frames.setdefault(tf.child_frame_id, len(frames))
            rows.append(row)
            stamps.append(stamp_to_ns(msg.transforms[0].header.stamp) if msg.transforms else 0)
    values = np.full((len(rows), len(frames), len(axes)), np.nan)
    for i, row in enumerate(rows):
        for child, pose in row.items():
            values[i, frames[child]] = pose
    columns = tuple(f"{child}.{axis}" for child in frames for axis in axes)
    return _in_log_time_order(Columns(np.array(stamps, dtype=np.int64),
                                      values.reshape(len(rows), len(columns)), columns,
                                      _concatenate(log_times)))


def _concatenate(parts: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)


def _in_log_time_order(columns: Columns) -> Columns:
    """Rows sorted by log time (stable), as :meth:`LogReader.raw` gives them."""
    times = columns.log_times_ns
    if times.size < 2 or not np.any(np.diff(times) < 0):
        return columns
    order = np.argsort(times, kind="stable")
    return Columns(columns.stamps_ns[order], columns.values[order], columns.names, times[order])


def _get(msg: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        msg = getattr(msg, part)
    return msg


def read_columns(reader: MessageSource, topic: str, field: str | None = None) -> Columns:
    """Read ``topic`` as columns (fast for JointState, ReferenceVector and Packet arrays).

    ``field`` picks what to read: ``position`` / ``velocity`` / ``effort`` of a
    JointState, ``values`` of a ReferenceVector or Packet, ``beta`` or ``scalars``
    (alpha, tau_f, tau_b) of a PredictorState, ``point`` of a PointStamped, ``pose`` of
    a PoseStamped.

    Any other type (one teleoplog does not know, decoded by the file's own schema) reads
    by :func:`read_generic_columns`: ``field`` is a dotted path to a number, an array of
    numbers or a message of them (None: every number outside arrays). Reads go chunk by
    chunk: memory is the arrays returned plus one chunk.
    """
    typename = reader.topic_type(topic)
    scalar_fields = _SCALAR_FIELDS.get(typename, {})
    default = _DEFAULT_FIELD.get(typename) or next(iter(scalar_fields), None)
    chosen = field or default
    try:
        if chosen in _ARRAY_SPECS.get(typename, {}):
            return _read_array_topic(reader, topic, typename, _ARRAY_SPECS[typename][chosen])
        if typename == t.TF_MESSAGE and chosen in (None, "transforms"):
            return _read_tf_topic(reader, topic)
        if chosen in scalar_fields:
            return _read_scalar_topic(reader, topic, scalar_fields[chosen])
    except AttributeError as error:  # a file's own definition of a known type, other fields
        raise SchemaError(f"topic {topic!r} ({typename}) lacks a field: {error}") from None
    if typename in _ARRAY_SPECS or typename in _SCALAR_FIELDS or typename == t.TF_MESSAGE:
        raise SchemaError(f"topic {topic!r} ({typename}) has no numeric field {field!r} to read")
    return read_generic_columns(reader, topic, field)


def _read_scalar_topic(reader: MessageSource, topic: str, fields: tuple[str, ...]) -> Columns:
    stamps: list[int] = []
    rows: list[list[float]] = []
    log_times = []
    for times, payloads in reader.batches(topic):
        log_times.append(times)
        for payload in payloads:
            msg = reader.decode(topic, payload)
            stamps.append(stamp_to_ns(msg.header.stamp))
            rows.append([float(_get(msg, f)) for f in fields])
    names = tuple(f.rsplit(".", 1)[-1] for f in fields)
    values = np.array(rows, dtype=np.float64).reshape(len(rows), len(fields))
    return _in_log_time_order(Columns(np.array(stamps, dtype=np.int64), values, names,
                                      _concatenate(log_times)))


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


class _Rows:
    """Output arrays of a known size, grown (doubled) only if the index counted too few."""

    def __init__(self, capacity: int, width: int) -> None:
        self.stamps = np.empty(capacity, dtype=np.int64)
        self.values = np.empty((capacity, width), dtype=np.float64)
        self.log_times = np.empty(capacity, dtype=np.int64)
        self.filled = 0

    def take(self, count: int) -> slice:
        """Room for ``count`` more rows; the slice they go to."""
        need = self.filled + count
        if need > len(self.stamps):
            size = max(need, 2 * len(self.stamps))
            self.stamps = np.resize(self.stamps, size)
            self.values = np.resize(self.values, (size, self.values.shape[1]))
            self.log_times = np.resize(self.log_times, size)
        rows = slice(self.filled, need)
        self.filled = need
        return rows

    def columns(self, names: tuple[str, ...]) -> Columns:
        n = self.filled
        if n == len(self.stamps):
            return Columns(self.stamps, self.values, names, self.log_times)
        return Columns(self.stamps[:n].copy(), self.values[:n].copy(), names,
                       self.log_times[:n].copy())


def _read_array_topic(reader: MessageSource, topic: str, typename: str,
                      spec: _ArraySpec) -> Columns:
    """A float64 array field of every message, chunk by chunk into preallocated arrays.

    Payloads whose fixed bytes match a template of their length are read by one numpy
    view per chunk (when the file's type is the project's own); the others are decoded.
    """
    fast = reader.uses_project_type(topic)
    names: tuple[str, ...] | None = None
    width = 0
    out: _Rows | None = None
    layouts: dict[int, tuple[_Layout | None, np.ndarray]] = {}
    for log_times, payloads in reader.batches(topic):
        if names is None:
            first = reader.decode(topic, payloads[0])
            names = tuple(spec.names_of(first))
            width = len(getattr(first, spec.array_field))
            out = _Rows(reader.topics()[topic].count, width)
        assert out is not None
        n = len(payloads)
        rows_out = out.take(n)
        stamps = out.stamps[rows_out]
        values = out.values[rows_out]
        out.log_times[rows_out] = log_times
        done = np.zeros(n, dtype=bool)
        lengths = np.fromiter((len(p) for p in payloads), dtype=np.int64, count=n)
        for length in sorted(set(lengths.tolist())) if fast else ():
            rows = np.flatnonzero(lengths == length)
            if int(length) not in layouts:
                layouts[int(length)] = _template(reader, topic, typename, spec,
                                                 payloads[rows[0]], names, width)
            layout, template = layouts[int(length)]
            if layout is None:
                continue
            block = np.frombuffer(b"".join(payloads[i] for i in rows),
                                  np.uint8).reshape(len(rows), -1)
            same = np.ones(len(rows), dtype=bool)
            for start, stop in layout.fixed_runs:
                same &= (block[:, start:stop] == template[start:stop]).all(axis=1)
            good = rows[same]
            block = block[same]
            o = layout.stamp_offset
            sec = np.ascontiguousarray(block[:, o:o + 4]).view("<i4")[:, 0].astype(np.int64)
            nanosec = np.ascontiguousarray(block[:, o + 4:o + 8]).view("<u4")[:, 0]
            stamps[good] = (sec * 1_000_000_000 + nanosec.astype(np.int64)
                            - reader.epoch_ns)  # the time base's clock
            if width:
                v = layout.values_offset
                values[good] = np.ascontiguousarray(block[:, v:v + 8 * width]).view("<f8")
            done[good] = True
        for i in np.flatnonzero(~done):
            msg = reader.decode(topic, payloads[i])
            where = rows_out.start + int(i)
            if tuple(spec.names_of(msg)) != names:
                raise LogFormatError(f"topic {topic!r}: channel names change at message {where}")
            row = getattr(msg, spec.array_field)
            if len(row) != width:
                raise LogFormatError(f"topic {topic!r}: {spec.array_field} has {len(row)} values "
                                     f"at message {where}, {width} in the first message")
            stamps[i] = stamp_to_ns(msg.header.stamp)
            values[i] = row
    if out is None:
        return Columns(np.zeros(0, np.int64), np.zeros((0, 0)), (), np.zeros(0, np.int64))
    return _in_log_time_order(out.columns(names or ()))


def _template(reader: MessageSource, topic: str, typename: str, spec: _ArraySpec, payload: bytes,
              names: tuple[str, ...], width: int) -> tuple[_Layout | None, np.ndarray]:
    """The byte layout of the payloads of one length (None: decode them one by one)."""
    template = reader.decode(topic, payload)
    same_shape = len(getattr(template, spec.array_field)) == width
    if tuple(spec.names_of(template)) != names or not same_shape:
        return None, np.zeros(0, np.uint8)
    return _layout(template, spec, typename), np.frombuffer(payload, np.uint8)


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


# -- any other type: its numeric leaves, message by message ---------------------------------
def _children(value: Any) -> list[tuple[str, Any]] | None:
    """The named parts of a message (dataclass or dict), or None for anything else."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)
                if not f.name.startswith("__")]  # rosbags' __msgtype__
    if isinstance(value, dict):
        return [(str(k), v) for k, v in value.items()]
    return None


def _flatten(value: Any, path: str, names: list[str], values: list[float],
             arrays: bool = True) -> None:
    if isinstance(value, bool | numbers.Real | np.bool_):
        names.append(path)
        values.append(float(value))
        return
    if not arrays:
        parts = _children(value)
        for name, item in parts or ():
            _flatten(item, f"{path}.{name}" if path else name, names, values, arrays)
        return
    if isinstance(value, np.ndarray) and value.dtype.kind in "biuf":
        flat = value.reshape(-1)
        names.extend(f"{path}[{i}]" for i in range(len(flat)))
        values.extend(flat.astype(np.float64).tolist())
        return
    if isinstance(value, list | tuple):
        for i, item in enumerate(value):
            _flatten(item, f"{path}[{i}]", names, values)
        return
    parts = _children(value)
    for name, item in parts or ():
        _flatten(item, f"{path}.{name}" if path else name, names, values)


def _get_any(msg: Any, dotted: str) -> Any:
    value = msg
    for part in dotted.split("."):
        if isinstance(value, dict) and part in value:
            value = value[part]
        elif not isinstance(value, dict) and dataclasses.is_dataclass(value) and hasattr(
                value, part):
            value = getattr(value, part)
        else:
            raise KeyError(part)
    return value


def _stamp(msg: Any) -> int | None:
    try:
        stamp = _get_any(msg, "header.stamp")
        return int(_get_any(stamp, "sec")) * 1_000_000_000 + int(_get_any(stamp, "nanosec"))
    except (KeyError, TypeError, ValueError):
        return None


def leaves(msg: Any, field: str | None) -> tuple[list[str], list[float]]:
    """The numeric leaves of ``msg`` (under ``field``), names and values."""
    names: list[str] = []
    values: list[float] = []
    if field is None:  # every number outside arrays (an array's length may vary)
        for name, item in _children(msg) or ():
            if name != "header":
                _flatten(item, name, names, values, arrays=False)
    else:
        _flatten(_get_any(msg, field), field, names, values)
    return names, values


def read_generic_columns(reader: MessageSource, topic: str, field: str | None) -> Columns:
    """``topic`` as columns of the numbers under ``field`` (None: every number outside
    arrays, whose lengths may vary), message by message."""
    typename = reader.topic_type(topic) or "untyped"
    names: tuple[str, ...] | None = None
    rows: list[list[float]] = []
    stamps: list[int] = []
    log_times = []
    for times, payloads in reader.batches(topic):
        log_times.append(times)
        for log_time, payload in zip(times.tolist(), payloads, strict=True):
            msg = reader.decode(topic, payload)
            try:
                row_names, row = leaves(msg, field)
            except KeyError as error:
                known = ", ".join(n for n, _ in _children(msg) or ())
                raise SchemaError(f"topic {topic!r} ({typename}) has no field {field!r} "
                                  f"({error.args[0]!r} missing; fields: {known})") from None
            if names is None:
                if not row_names and (field is None or not isinstance(
                        _get_any(msg, field), np.ndarray | list | tuple)):
                    raise SchemaError(f"topic {topic!r} ({typename}) has no numeric field "
                                      f"{'to read' if field is None else repr(field)}")
                names = tuple(row_names)
            elif len(row) != len(names):
                raise LogFormatError(f"topic {topic!r}: {len(row)} numbers at message "
                                     f"{len(rows)}, {len(names)} in the first message")
            rows.append(row)
            stamp = _stamp(msg)
            stamps.append(log_time if stamp is None else stamp)
    width = len(names or ())
    values = np.array(rows, dtype=np.float64).reshape(len(rows), width)
    times = np.concatenate(log_times) if log_times else np.zeros(0, dtype=np.int64)
    return _in_log_time_order(Columns(np.array(stamps, dtype=np.int64), values, names or (),
                                      times))
