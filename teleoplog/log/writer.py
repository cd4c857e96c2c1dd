"""MCAP writer: profile ``ros2``, CDR messages, ``ros2msg`` schemas, zstd chunks.

The file is written to a temporary ``.<name>.<pid>.<random>.partial`` beside the target
(created exclusively, never through a link, under the output's lock: see
:mod:`teleoplog.atomic`), flushed to disk (fsync) and renamed into place by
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
from teleoplog.atomic import AtomicFile, leftover_partials
from teleoplog.errors import ConfigError
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.output_lock import OutputLock

LIBRARY = f"teleoplog {__version__}"
DEFAULT_CHUNK_SIZE = 1024 * 1024

def partial_paths(path: Path) -> list[Path]:
    """The unfinished files writers of ``path`` left beside it (see
    :func:`teleoplog.atomic.leftover_partials`)."""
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
        self._sequence: dict[str, int] = {}
        self._closed = False
        self.message_count = 0
        try:
            self._writer = Writer(self._stream, chunk_size=chunk_size,
                                  compression=CompressionType.ZSTD)
            self._writer.start(profile="ros2", library=LIBRARY)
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
        self._sequence[topic] = 0
        return channel_id

    def write(self, topic: str, typename: str, message: Any, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Serialize a rosbags message and append it to ``topic``."""
        self.write_serialized(topic, typename, t.serialize(message, typename), log_time_ns,
                              publish_time_ns)

    def write_serialized(self, topic: str, typename: str, data: bytes, log_time_ns: int,
                         publish_time_ns: int | None = None) -> None:
        """Append CDR bytes of ``typename`` (from rosbags, or a PacketTemplate) to ``topic``."""
        channel_id = self._channel(topic, typename)
        self._writer.add_message(
            channel_id=channel_id,
            log_time=int(log_time_ns),
            publish_time=int(log_time_ns if publish_time_ns is None else publish_time_ns),
            data=data,
            sequence=self._sequence[topic],
        )
        self._sequence[topic] += 1
        self.message_count += 1

    def write_reference(self, topic: str, stamp_ns: int, names: Sequence[str],
                        values: np.ndarray, log_time_ns: int | None = None) -> None:
        """A teleoplog_msgs/ReferenceVector; log time defaults to the stamp."""
        message = m.reference_vector(stamp_ns, names, values)
        log_time = stamp_ns if log_time_ns is None else log_time_ns
        self.write(topic, t.REFERENCE_VECTOR, message, log_time)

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
        self._writer.flush()
        os.fsync(self._stream.fileno())

    # -- life cycle ----------------------------------------------------------------
    def close(self) -> Path:
        """Finish the file (summary, footer) and rename it into place."""
        if not self._closed:
            self._closed = True
            try:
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
