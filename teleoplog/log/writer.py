"""MCAP writer: profile ``ros2``, CDR messages, ``ros2msg`` schemas, zstd chunks.

Messages are written in log-time order: the writer keeps up to a chunk of them, sorts
them by log time and writes them as one run, so the chunks never overlap in time and a
streaming reader meets every message in order; a message older than what was already
written is refused (the callers merge their streams by time). Stamps given to the writer
are relative to the log's time base (:mod:`teleoplog.log.time_base`), which the writer
adds and records in the ``time_base`` metadata record.

The file is written to a temporary ``.<name>.<pid>.<random>.partial`` beside the target
(created exclusively, never through a link, under the output's lock: see
:mod:`teleoplog.files.atomic`), flushed to disk (fsync) and renamed into place by
:meth:`LogWriter.close`, so a crash or a power cut never leaves a
half file that looks whole; the partial file is still readable (see
:mod:`teleoplog.log.reader`) up to its last chunk. An output never replaces one of its
own inputs (those its ``provenance`` record lists).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.writer import CompressionType, Writer

from teleoplog import __version__, strict_json
from teleoplog.errors import ConfigError
from teleoplog.files.atomic import AtomicFile, leftover_partials
from teleoplog.files.lock import OutputLock
from teleoplog.log import messages as m
from teleoplog.log import time_base as tb
from teleoplog.log import types as t

LIBRARY = f"teleoplog {__version__}"
DEFAULT_CHUNK_SIZE = 1024 * 1024

def partial_paths(path: Path) -> list[Path]:
    """The unfinished files writers of ``path`` left beside it (see
    :func:`teleoplog.files.atomic.leftover_partials`)."""
    return leftover_partials(path)


def metadata_strings(values: Mapping[str, Any]) -> dict[str, str]:
    """MCAP metadata holds strings: keep str values, JSON-encode the rest (sorted keys)."""
    return {
        str(k): v if isinstance(v, str) else strict_json.dumps(v, sort_keys=True, default=str)
        for k, v in values.items()
    }


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def check_not_an_input(path: Path, metadata: Mapping[str, Mapping[str, Any]] | None) -> None:
    """Refuse to write over a file that the output's provenance lists as an input (where
    they are on this machine, or the relative paths the record holds)."""
    record = (metadata or {}).get("provenance") or {}
    places = [str(p) for p in getattr(record, "input_paths", ())]
    for source in record.get("inputs", []) if isinstance(record, Mapping) else []:
        places.append(source.get("path") if isinstance(source, Mapping) else None)
    for where in places:
        if where and (_same_file(path, Path(where))
                      or path.resolve() == Path(where).resolve()):
            raise ConfigError(f"the output {path} would replace its input {where}; "
                              "write it somewhere else")


class LogWriter:
    """Write a teleoplog MCAP log; use as a context manager.

    On a clean exit the partial file is renamed to ``path``; on an exception it is
    removed unless ``keep_partial=True`` (live recordings keep what they captured).
    The output's lock is taken for as long as the file is written, or is ``lock`` (the
    caller's, on the same path).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        metadata: Mapping[str, Mapping[str, Any]] | None = None,
        keep_partial: bool = False,
        lock: OutputLock | None = None,
        time_base: tb.TimeBase = tb.SYNTHETIC_TIME_BASE,
    ) -> None:
        self.path = Path(path)
        self.keep_partial = keep_partial
        if self.path.is_dir():
            raise ConfigError(f"the output {self.path} is a folder; give a file name")
        check_not_an_input(self.path, metadata)
        self._output = AtomicFile(self.path, keep_on_error=keep_partial, lock=lock)
        self.partial = self._output.temporary
        self._stream: IO[bytes] = self._output.stream
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._closed = False
        self.message_count = 0
        self.time_base = time_base
        self._chunk_size = chunk_size
        self._pending: list[tuple[int, int, int, int, bytes]] = []
        """(log time, arrival, channel, publish time, data) not yet handed to the MCAP writer."""
        self._pending_bytes = 0
        self._written_until: int | None = None
        """The latest log time handed to the MCAP writer: nothing older may follow."""
        try:
            self._writer = Writer(self._stream, chunk_size=chunk_size,
                                  compression=CompressionType.ZSTD)
            self._writer.start(profile="ros2", library=LIBRARY)
            self.add_metadata(tb.TIME_BASE, time_base.record())
            for name, values in (metadata or {}).items():
                self.add_metadata(name, values)
        except BaseException:
            self._closed = True
            self._output.abort()
            raise

    # -- records -------------------------------------------------------------------
    def _channel(self, topic: str, typename: str) -> int:
        channel_id = self._channels.get(topic)
        if channel_id is not None:
            return channel_id
        schema_id = self._schemas.get(typename)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                name=typename, encoding="ros2msg", data=t.message_definition(typename)
            )
            self._schemas[typename] = schema_id
        channel_id = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=schema_id
        )
        self._channels[topic] = channel_id
        self._sequence[channel_id] = 0
        return channel_id

    def write(self, topic: str, typename: str, message: Any, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Serialize a rosbags message and append it to ``topic``.

        Its stamps and ``log_time_ns`` are relative to the time base, which is added.
        """
        message = tb.shift_stamps(message, self.time_base.epoch_ns)
        self.write_serialized(topic, typename, t.serialize(message, typename), log_time_ns,
                              publish_time_ns)

    def write_serialized(self, topic: str, typename: str, data: bytes, log_time_ns: int,
                         publish_time_ns: int | None = None) -> None:
        """Append CDR bytes of ``typename`` (from rosbags, or a PacketTemplate) to ``topic``.

        The bytes are written as they are (their stamps on the file's absolute clock);
        ``log_time_ns`` and ``publish_time_ns`` are relative to the time base.
        """
        channel_id = self._channel(topic, typename)
        epoch = self.time_base.epoch_ns
        log_time = int(log_time_ns) + epoch
        if self._written_until is not None and log_time < self._written_until:
            raise ValueError(
                f"{topic}: a message at log time {log_time} comes after one at "
                f"{self._written_until} was written; write the streams merged by time")
        publish = log_time if publish_time_ns is None else int(publish_time_ns) + epoch
        self._pending.append((log_time, self.message_count, channel_id, publish, data))
        self._pending_bytes += len(data)
        self.message_count += 1
        if self._pending_bytes >= self._chunk_size:
            self._write_pending()

    def _write_pending(self) -> None:
        """Hand the pending messages to the MCAP writer in log-time order (stable)."""
        if not self._pending:
            return
        self._pending.sort(key=lambda row: (row[0], row[1]))
        for log_time, _, channel_id, publish, data in self._pending:
            self._writer.add_message(channel_id=channel_id, log_time=log_time,
                                     publish_time=publish, data=data,
                                     sequence=self._sequence[channel_id])
            self._sequence[channel_id] += 1
        self._written_until = self._pending[-1][0]
        self._pending.clear()
        self._pending_bytes = 0

    def write_reference(self, topic: str, stamp_ns: int, names: Sequence[str],
                        values: np.ndarray, log_time_ns: int | None = None) -> None:
        """A named vector of channels (a sensor_msgs/JointState, see
        :func:`teleoplog.log.messages.named_vector`); log time defaults to the stamp."""
        message = m.named_vector(stamp_ns, names, values)
        log_time = stamp_ns if log_time_ns is None else log_time_ns
        self.write(topic, t.JOINT_STATE, message, log_time)

    def write_joint_state(self, topic: str, stamp_ns: int, names: Sequence[str],
                          position: np.ndarray, velocity: np.ndarray | None = None,
                          log_time_ns: int | None = None) -> None:
        """A sensor_msgs/JointState; log time defaults to the stamp."""
        message = m.joint_state(stamp_ns, names, position, velocity)
        log_time = stamp_ns if log_time_ns is None else log_time_ns
        self.write(topic, t.JOINT_STATE, message, log_time)

    def write_packet(self, topic: str, seq: int, send_ns: int, receive_ns: int,
                     names: Sequence[str], values: np.ndarray) -> None:
        """A teleoplog_msgs/Packet, logged at its receive time."""
        self.write(topic, t.PACKET, m.packet(seq, send_ns, receive_ns, names, values), receive_ns)

    def add_metadata(self, name: str, values: Mapping[str, Any]) -> None:
        """A metadata record (non-string values are stored as JSON)."""
        self._writer.add_metadata(name, metadata_strings(values))

    def add_attachment(self, name: str, media_type: str, data: bytes, time_ns: int = 0) -> None:
        """An attachment (e.g. the model file a replay used)."""
        self._writer.add_attachment(create_time=time_ns, log_time=time_ns, name=name,
                                    media_type=media_type, data=data)

    def flush(self) -> None:
        """Close the chunk in progress and flush it to disk (bounds what a crash loses)."""
        self._write_pending()
        self._writer.flush()
        os.fsync(self._stream.fileno())

    # -- life cycle ----------------------------------------------------------------
    def close(self) -> Path:
        """Finish the file (summary, footer) and rename it into place."""
        if not self._closed:
            self._closed = True
            try:
                self._write_pending()
                self._writer.finish()
            except BaseException:
                self._output.abort()
                raise
            self._output.commit()  # fsync, rename into place, release the lock
        return self.path

    def abort(self) -> None:
        """Stop writing; remove the partial file unless ``keep_partial``."""
        if self._closed:
            return
        self._closed = True
        try:
            if self.keep_partial:
                self._write_pending()
                self._writer.flush()
        finally:
            self._output.abort()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
