"""MCAP reader: topics, metadata, attachments, messages by topic and time range.

The file is read in one sequential pass, which also serves files that were never
finished (a crash, SIGKILL): everything up to the last whole record is kept and a
:class:`TruncatedLogWarning` says how much was recovered. Every chunk is checked against
its CRC-32 (and its declared size) before any of its records is used: a damaged chunk
(bytes flipped on disk, a bad copy) is skipped whole, the pass goes on with the next
record, and a :class:`DamagedLogWarning` says how many chunks and bytes were lost. The
reader never returns bytes it could not check, and never raises anything but
:class:`LogFormatError` (or a subclass) on a bad file.
"""

from __future__ import annotations

import functools
import io
import json
import struct
import warnings
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import lz4.frame
import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Attachment, Channel, Metadata, Schema, Statistics

from teleoplog.errors import LogFormatError, SchemaError, TopicNotFoundError
from teleoplog.log import time_base as tb
from teleoplog.log import types as t

MCAP_MAGIC = b"\x89MCAP0\r\n"
MAX_CHUNK_BYTES = 1 << 30
"""The largest uncompressed chunk accepted (teleoplog writes 1 MiB chunks): a damaged
size field must not make the reader allocate gigabytes."""
_INT64_MAX = (1 << 63) - 1
_MESSAGE_PREFIX = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK_PREFIX = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
_PARSED_RECORDS = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.METADATA: Metadata,
                   Opcode.ATTACHMENT: Attachment}


class TruncatedLogWarning(UserWarning):
    """A log was not finished; what was whole has been read."""


class DamagedLogWarning(TruncatedLogWarning):
    """Some chunks of a log failed their integrity check and were skipped."""


class _DamagedChunk(Exception):
    """A chunk whose bytes cannot be trusted (CRC, size or structure)."""


@dataclass(frozen=True)
class TopicInfo:
    """A topic of a log: its message type and count."""

    name: str
    type: str
    count: int


@dataclass
class _TopicData:
    typename: str
    log_times: list[int]
    payloads: list[bytes]


def _log_time(value: int) -> int:
    """An MCAP log time (uint64) that fits teleoplog's int64 nanoseconds."""
    if value > _INT64_MAX:
        raise ValueError(f"log time {value} out of range")
    return value


class LogReader:
    """Read a teleoplog (or any ROS 2 CDR) MCAP log."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            raise LogFormatError(f"{self.path} is a folder, not an MCAP file")
        try:
            data = self.path.read_bytes()
        except FileNotFoundError:
            raise LogFormatError(f"no such file: {self.path}") from None
        self._schemas: dict[int, Schema] = {}
        self._channels: dict[int, Channel] = {}
        self._topics: dict[str, _TopicData] = {}
        self._by_channel: dict[int, _TopicData] = {}
        self._metadata: dict[str, dict[str, str]] = {}
        self._attachments: list[Attachment] = []
        self._orphans: dict[int, list[tuple[int, bytes]]] = {}
        self.recovered = False
        """True when the file was not finished or had damaged chunks: read in part."""
        self.damaged_chunks = 0
        self.damaged_bytes = 0
        self.missing_records = 0
        """Records the file's own Statistics count but the pass did not meet (damaged)."""
        self.recovery_note: str | None = None
        self._statistics: Statistics | None = None
        self._chunks_seen = self._metadata_seen = 0
        self._read_all(data)

    def _read_all(self, data: bytes) -> None:
        """One pass over the records; index records are skipped, chunks checked and parsed."""
        if len(data) < len(MCAP_MAGIC) or data[: len(MCAP_MAGIC)] != MCAP_MAGIC:
            raise LogFormatError(f"{self.path} is not an MCAP file")
        offset, size = len(MCAP_MAGIC), len(data)
        header_read = False
        cut: Exception | None = None
        try:
            while True:
                if offset + 9 > size:
                    raise EOFError("record header cut short")
                opcode = data[offset]
                (length,) = struct.unpack_from("<Q", data, offset + 1)
                start, offset = offset + 9, offset + 9 + length
                if offset > size:
                    raise EOFError("record cut short")
                if not header_read:
                    if opcode != Opcode.HEADER:
                        raise LogFormatError(f"{self.path} is not an MCAP file (no header record)")
                    header_read = True
                    continue
                if opcode == Opcode.CHUNK:
                    self._chunks_seen += 1
                    try:
                        self._read_chunk(data, start, offset)
                    except _DamagedChunk:
                        self.damaged_chunks += 1
                        self.damaged_bytes += length
                elif opcode == Opcode.MESSAGE:
                    channel_id, _, log_time, _ = _MESSAGE_PREFIX.unpack_from(data, start)
                    self._add_message(channel_id, _log_time(log_time),
                                      data[start + _MESSAGE_PREFIX.size:offset])
                elif opcode in _PARSED_RECORDS:
                    record = _PARSED_RECORDS[opcode].read(
                        ReadDataStream(io.BytesIO(data[start:offset])))
                    self._keep(record)
                    self._metadata_seen += isinstance(record, Metadata)
                elif opcode == Opcode.STATISTICS:
                    self._statistics = Statistics.read(
                        ReadDataStream(io.BytesIO(data[start:offset])))
                if opcode == Opcode.FOOTER:
                    if data[offset:] != MCAP_MAGIC:
                        raise EOFError("the closing magic bytes are missing")
                    break
        except LogFormatError:
            raise
        except Exception as error:  # whatever a cut or damaged record makes a parser raise
            if not header_read:
                raise LogFormatError(
                    f"{self.path} is cut short before the end of its MCAP header: "
                    "nothing to recover") from None
            cut = error
        stats = self._statistics if cut is None else None
        if stats is not None:  # a record whose opcode was damaged is skipped as unknown
            self.missing_records = (max(0, stats.chunk_count - self._chunks_seen)
                                    + max(0, stats.metadata_count - self._metadata_seen)
                                    + max(0, stats.attachment_count - len(self._attachments)))
        lost = self._adopt_orphans(damaged=cut is not None or self.damaged_chunks > 0
                                   or self.missing_records > 0)
        if stats is not None and not self.missing_records:
            read = sum(len(d.log_times) for d in self._topics.values())
            self.missing_records = max(0, stats.message_count - read)
        if cut is not None or self.damaged_chunks or self.missing_records:
            self._note_recovery(cut, size, lost)

    @property
    def damaged(self) -> bool:
        """True when chunks failed their check or records the summary counts are missing."""
        return bool(self.damaged_chunks or self.missing_records)

    def _adopt_orphans(self, damaged: bool) -> int:
        """Messages met before their channel record (its chunk was damaged) join their topic
        if the channel turned up later (the summary repeats it); returns how many did not."""
        lost = 0
        for channel_id, rows in self._orphans.items():
            if channel_id not in self._channels:
                if not damaged:
                    raise LogFormatError(f"{self.path}: message on unknown channel {channel_id}")
                lost += len(rows)
                continue
            for log_time, payload in rows:
                self._add_message(channel_id, log_time, payload)
        self._orphans.clear()
        return lost

    def _keep(self, record: object) -> None:
        if isinstance(record, Schema):
            self._schemas[record.id] = record
        elif isinstance(record, Channel):
            self._channels[record.id] = record
        elif isinstance(record, Metadata):
            self._metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Attachment):
            self._attachments.append(record)

    def _note_recovery(self, cut: Exception | None, size: int, lost: int) -> None:
        count = sum(len(d.log_times) for d in self._topics.values())
        self.recovered = True
        parts = []
        if cut is not None:
            parts.append(f"was not finished ({type(cut).__name__})")
        if self.damaged_chunks:
            parts.append(f"has {self.damaged_chunks} damaged chunk"
                         f"{'s' if self.damaged_chunks > 1 else ''} ({self.damaged_bytes} bytes, "
                         "failed the CRC check, skipped)")
        if self.missing_records:
            parts.append(f"misses {self.missing_records} of the records its summary counts "
                         "(damaged record headers)")
        dropped = f", {lost} messages of unknown channels dropped" if lost else ""
        self.recovery_note = (
            f"{self.path.name} {' and '.join(parts)}: recovered {count} messages "
            f"on {len(self._topics)} topics from {size} bytes{dropped}"
        )
        category = DamagedLogWarning if self.damaged else TruncatedLogWarning
        warnings.warn(self.recovery_note, category, stacklevel=4)  # at LogReader()

    def _read_chunk(self, data: bytes, start: int, end: int) -> None:
        """Check a chunk (size, CRC-32) and parse its records; all or nothing.

        Raises :class:`_DamagedChunk` when its bytes cannot be trusted, before any of its
        records is kept. Messages are parsed without building a record object each.
        """
        try:
            _, _, uncompressed_size, crc = _CHUNK_PREFIX.unpack_from(data, start)
            at = start + _CHUNK_PREFIX.size
            (name_length,) = struct.unpack_from("<I", data, at)
            compression = data[at + 4:at + 4 + name_length].decode()
            at += 4 + name_length
            (records_length,) = struct.unpack_from("<Q", data, at)
        except (struct.error, UnicodeDecodeError):
            raise _DamagedChunk from None
        if at + 8 + records_length > end or uncompressed_size > MAX_CHUNK_BYTES:
            raise _DamagedChunk
        compressed = data[at + 8:at + 8 + records_length]
        try:
            if compression == "zstd":
                declared = zstandard.frame_content_size(compressed)
                if declared not in (-1, uncompressed_size):
                    raise _DamagedChunk  # never allocate what a damaged frame header says
                body = zstandard.ZstdDecompressor().decompress(
                    compressed, max_output_size=max(uncompressed_size, 1))
            elif compression == "lz4":
                body = lz4.frame.LZ4FrameDecompressor().decompress(
                    compressed, max_length=uncompressed_size + 1)
            elif compression == "":
                body = compressed
            else:  # MCAP knows no other: a damaged name (or a file from no MCAP writer)
                raise _DamagedChunk
        except _DamagedChunk:
            raise
        except Exception:  # zstd / lz4 errors on damaged frames
            raise _DamagedChunk from None
        if len(body) != uncompressed_size or (crc != 0 and zlib.crc32(body) != crc):
            raise _DamagedChunk
        records: list[object] = []
        messages: list[tuple[int, int, bytes]] = []
        try:
            offset, end_of_chunk = 0, len(body)
            while offset < end_of_chunk:
                opcode = body[offset]
                (length,) = struct.unpack_from("<Q", body, offset + 1)
                start, offset = offset + 9, offset + 9 + length
                if offset > end_of_chunk:
                    raise _DamagedChunk
                if opcode == Opcode.MESSAGE:
                    channel_id, _, log_time, _ = _MESSAGE_PREFIX.unpack_from(body, start)
                    messages.append((channel_id, _log_time(log_time),
                                     body[start + _MESSAGE_PREFIX.size:offset]))
                elif opcode in _PARSED_RECORDS:
                    records.append(_PARSED_RECORDS[opcode].read(
                        ReadDataStream(io.BytesIO(body[start:offset]))))
        except Exception:  # a CRC-valid chunk that is still not MCAP (written wrong)
            raise _DamagedChunk from None
        for record in records:
            self._keep(record)
        for channel_id, log_time, payload in messages:
            self._add_message(channel_id, log_time, payload)

    def _add_message(self, channel_id: int, log_time: int, payload: bytes) -> None:
        topic = self._by_channel.get(channel_id)
        if topic is None:
            channel = self._channels.get(channel_id)
            if channel is None:  # its channel record may come later (a damaged chunk)
                self._orphans.setdefault(channel_id, []).append((log_time, payload))
                return
            topic = self._topics.get(channel.topic)
            if topic is None:
                schema = self._schemas.get(channel.schema_id)
                typename = schema.name if schema is not None else ""
                topic = self._topics[channel.topic] = _TopicData(typename, [], [])
            self._by_channel[channel_id] = topic
        topic.log_times.append(log_time)
        topic.payloads.append(payload)

    # -- time base -----------------------------------------------------------------
    @functools.cached_property
    def time_base(self) -> tb.TimeBase | None:
        """The log's ``time_base`` record (None for logs older than it)."""
        return tb.from_metadata(self._metadata)

    @functools.cached_property
    def epoch_ns(self) -> int:
        """What every time this reader returns is relative to (0 without a time base)."""
        base = self.time_base
        return base.epoch_ns if base is not None else 0

    # -- summary -------------------------------------------------------------------
    def topics(self) -> dict[str, TopicInfo]:
        """Every topic with messages, by name."""
        return {
            name: TopicInfo(name, d.typename, len(d.log_times))
            for name, d in sorted(self._topics.items())
        }

    def has_topic(self, topic: str) -> bool:
        """True if the log has messages on ``topic``."""
        return topic in self._topics

    def metadata(self) -> dict[str, dict[str, str]]:
        """Metadata records, by name (values are strings, some JSON)."""
        return dict(self._metadata)

    def metadata_value(self, name: str, key: str, default: Any = None) -> Any:
        """One metadata value, JSON-decoded when it is JSON."""
        raw = self._metadata.get(name, {}).get(key)
        if raw is None:
            return default
        try:
            return json.loads(raw)
        except json.JSONDecodeError:
            return raw

    def attachments(self) -> list[Attachment]:
        """Attachment records in file order."""
        return list(self._attachments)

    def time_range_ns(self) -> tuple[int, int] | None:
        """First and last log time over all topics, or None for an empty log."""
        times = [d.log_times for d in self._topics.values() if d.log_times]
        if not times:
            return None
        epoch = self.epoch_ns
        return min(min(ts) for ts in times) - epoch, max(max(ts) for ts in times) - epoch

    # -- messages ------------------------------------------------------------------
    def _topic(self, topic: str) -> _TopicData:
        data = self._topics.get(topic)
        if data is None:
            known = ", ".join(sorted(self._topics)) or "none"
            raise TopicNotFoundError(f"{self.path} has no topic {topic!r} (topics: {known})")
        return data

    def topic_type(self, topic: str) -> str:
        """The message type name of a topic."""
        return self._topic(topic).typename

    def expect_type(self, topic: str, *typenames: str) -> str:
        """The type of ``topic``; SchemaError unless it is one of ``typenames``."""
        typename = self.topic_type(topic)
        if typename not in typenames:
            expected = " or ".join(typenames)
            raise SchemaError(f"{self.path}: topic {topic!r} holds {typename or 'untyped'} "
                              f"messages, expected {expected}")
        return typename

    def raw(self, topic: str) -> tuple[np.ndarray, list[bytes]]:
        """Log times (int64 ns relative to the time base, sorted) and CDR payloads of a topic."""
        data = self._topic(topic)
        times = np.asarray(data.log_times, dtype=np.int64) - self.epoch_ns
        if times.size > 1 and np.any(np.diff(times) < 0):
            order = np.argsort(times, kind="stable")
            return times[order], [data.payloads[i] for i in order]
        return times, data.payloads

    def messages(
        self,
        topics: Iterable[str] | None = None,
        start_ns: int | None = None,
        end_ns: int | None = None,
    ) -> Iterator[tuple[str, int, Any]]:
        """Decoded messages ``(topic, log_time_ns, message)`` in log-time order."""
        names = list(self._topics) if topics is None else list(topics)
        rows: list[tuple[int, int, str, bytes]] = []
        for order, name in enumerate(names):
            times, payloads = self.raw(name)
            for log_time, payload in zip(times.tolist(), payloads, strict=True):
                if start_ns is not None and log_time < start_ns:
                    continue
                if end_ns is not None and log_time > end_ns:
                    continue
                rows.append((log_time, order, name, payload))
        rows.sort(key=lambda row: (row[0], row[1]))
        for log_time, _, name, payload in rows:
            yield name, log_time, self.decode(name, payload)

    def decode(self, topic: str, payload: bytes) -> Any:
        """Decode one payload of ``topic`` with its schema's type; stamps relative to the
        time base (:mod:`teleoplog.log.time_base`)."""
        typename = self._topic(topic).typename
        if not typename:
            raise SchemaError(f"topic {topic!r} has no schema")
        return tb.shift_stamps(t.deserialize(payload, typename), -self.epoch_ns)

    def columns(self, topic: str, field: str | None = None):
        """The topic as columns: see :func:`teleoplog.log.columnar.read_columns`."""
        from teleoplog.log.columnar import read_columns

        return read_columns(self, topic, field)
