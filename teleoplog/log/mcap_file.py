"""The records of one MCAP file: opened safely, indexed, and read one chunk at a time.

A finished file is indexed from its summary (schemas, channels, statistics, chunk and
metadata indexes) without reading a chunk; its summary CRC is checked when the writer
wrote one. A file without a usable summary (not finished, cut, damaged summary, or
written without one) is indexed by one sequential pass that checks and parses one chunk
at a time and keeps only where each chunk is and what it holds. Either way the
messages are read later, chunk by chunk, through :meth:`McapFile.read_entry`, which
checks a chunk (size, CRC-32, structure) before any of its bytes is used.

Only regular files are read (a FIFO, a device or a folder is refused at once, without
blocking), and no chunk may declare more than :data:`MAX_CHUNK_BYTES` uncompressed:
memory while reading is bounded by one chunk, whatever the file claims.
"""

from __future__ import annotations

import io
import os
import stat
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import lz4.frame
import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    AttachmentIndex,
    Channel,
    ChunkIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
)

from teleoplog.errors import LogFormatError, TeleoplogError

MCAP_MAGIC = b"\x89MCAP0\r\n"
MAX_CHUNK_BYTES = 512 << 20
"""The largest uncompressed chunk accepted, 512 MiB (teleoplog writes 1 MiB chunks). A
chunk declaring more is refused with its offset: a small file must not make the reader
allocate gigabytes (a decompression bomb)."""
_SLACK = 1 << 20  # what compression may add to an incompressible chunk, and its header
_INT64_MAX = (1 << 63) - 1
_RECORD = struct.Struct("<BQ")  # opcode, length
_FOOTER = struct.Struct("<BQQQI")  # opcode, length (20), summary start, offset start, crc
_MESSAGE_PREFIX = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK_PREFIX = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
_PARSED = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.METADATA: Metadata,
           Opcode.ATTACHMENT: Attachment, Opcode.STATISTICS: Statistics,
           Opcode.CHUNK_INDEX: ChunkIndex, Opcode.METADATA_INDEX: MetadataIndex,
           Opcode.ATTACHMENT_INDEX: AttachmentIndex}


class DamagedChunk(Exception):
    """A chunk whose bytes cannot be trusted (CRC, size or structure)."""


@dataclass
class Span:
    """Messages of one channel in one entry: how many, first and last log time."""

    count: int
    first: int
    last: int


@dataclass
class Entry:
    """A chunk (or a message outside any chunk) of the data section."""

    offset: int
    length: int
    """Bytes of the whole record, opcode and length prefix included."""
    start_ns: int
    end_ns: int
    is_chunk: bool = True
    message_index: dict[int, int] = field(default_factory=dict)
    """Channel id -> offset of its MessageIndex record (from the summary)."""
    spans: dict[int, Span] | None = None
    """Channel id -> its messages here; None until known (a summary gives channels only)."""
    damaged: bool = False

    def may_hold(self, channels: set[int]) -> bool:
        """False only when the entry surely holds none of ``channels``."""
        if self.spans is not None:
            return not channels.isdisjoint(self.spans)
        return not self.message_index or not channels.isdisjoint(self.message_index)

    def overlaps(self, start_ns: int | None, end_ns: int | None) -> bool:
        """True if the entry's log times meet the inclusive range."""
        return not ((start_ns is not None and self.end_ns < start_ns)
                    or (end_ns is not None and self.start_ns > end_ns))


@dataclass
class Index:
    """What a file holds and where, from its summary or from a scan."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    entries: list[Entry] = field(default_factory=list)
    counts: dict[int, int] = field(default_factory=dict)
    """Messages per channel."""
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: list[tuple[int, int]] = field(default_factory=list)
    """(offset, length) of each Attachment record."""
    statistics: Statistics | None = None
    from_summary: bool = False
    cut: Exception | None = None
    """Why a scan stopped before the footer (None: it reached it)."""
    damaged_chunks: int = 0
    damaged_bytes: int = 0
    chunks_seen: int = 0
    metadata_seen: int = 0
    unknown: dict[int, int] = field(default_factory=dict)
    """Messages on channels no Channel record defines (a scan only)."""


def open_regular_file(path: Path, what: str = "an MCAP file",
                      error: type[TeleoplogError] = LogFormatError) -> io.FileIO:
    """``path`` opened for reading; ``error`` unless it is a regular file (``what`` names
    what was expected in the message).

    Opened non-blocking, so that a FIFO with no writer is refused at once, not waited on.
    """
    try:
        handle = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise error(f"no such file: {path}") from None
    except OSError as failure:
        raise error(f"cannot open {path}: {failure.strerror or failure}") from None
    mode = os.fstat(handle).st_mode
    if not stat.S_ISREG(mode):
        os.close(handle)
        kind = ("a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
                else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
                else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
        raise error(f"{path} is {kind}, not {what}")
    return io.FileIO(handle, "rb", closefd=True)


def _read(record_type: type, data: bytes):
    return record_type.read(ReadDataStream(io.BytesIO(data)))


def _log_time(value: int) -> int:
    """An MCAP log time (uint64) that fits teleoplog's int64 nanoseconds."""
    if value > _INT64_MAX:
        raise ValueError(f"log time {value} out of range")
    return value


class McapFile:
    """One open MCAP file: its index, and its chunks read on demand."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._file = open_regular_file(path)
        self.size = os.fstat(self._file.fileno()).st_size
        """The size when opened: a file still being written is read up to there."""
        head = self.pread(0, len(MCAP_MAGIC) + 9)
        if head[:len(MCAP_MAGIC)] != MCAP_MAGIC:
            raise LogFormatError(f"{path} is not an MCAP file")
        if len(head) < len(MCAP_MAGIC) + 9:
            self._refuse_cut_header()
        opcode, length = _RECORD.unpack_from(head, len(MCAP_MAGIC))
        if opcode != Opcode.HEADER:
            raise LogFormatError(f"{path} is not an MCAP file (no header record)")
        self.data_start = len(MCAP_MAGIC) + 9 + length
        if self.data_start > self.size:
            self._refuse_cut_header()

    def _refuse_cut_header(self) -> None:
        raise LogFormatError(f"{self.path} is cut short before the end of its MCAP header: "
                             "nothing to recover")

    def close(self) -> None:
        """Close the file (reads after this fail)."""
        self._file.close()

    def __del__(self) -> None:  # a reader dropped without close(): no ResourceWarning
        file = getattr(self, "_file", None)
        if file is not None:
            file.close()

    def pread(self, offset: int, length: int) -> bytes:
        """Up to ``length`` bytes at ``offset`` (fewer only at the end of the file)."""
        parts, done = [], 0
        while done < length:
            part = os.pread(self._file.fileno(), length - done, offset + done)
            if not part:
                break
            parts.append(part)
            done += len(part)
        return b"".join(parts)

    # -- the index ---------------------------------------------------------------------
    def index(self) -> Index:
        """The index from the summary when it is whole and consistent, else from a scan."""
        return self._summary_index() or self.scan()

    def _summary_index(self) -> Index | None:
        tail = len(MCAP_MAGIC) + _FOOTER.size
        if self.size < self.data_start + tail:
            return None
        footer_at = self.size - tail
        footer = self.pread(footer_at, tail)
        if footer[_FOOTER.size:] != MCAP_MAGIC:
            return None
        opcode, length, summary_start, _, crc = _FOOTER.unpack_from(footer)
        if opcode != Opcode.FOOTER or length != 20 or summary_start == 0:
            return None
        if not self.data_start <= summary_start <= footer_at:
            return None
        summary = self.pread(summary_start, footer_at - summary_start)
        if crc and zlib.crc32(footer[:_FOOTER.size - 4], zlib.crc32(summary)) != crc:
            return None  # a damaged summary: the scan decides what is whole
        try:
            return self._parse_summary(summary, summary_start)
        except (ValueError, KeyError, IndexError, struct.error, UnicodeDecodeError, EOFError):
            return None

    def _parse_summary(self, summary: bytes, summary_start: int) -> Index | None:
        index = Index(from_summary=True)
        metadata_refs: list[MetadataIndex] = []
        at = 0
        while at < len(summary):
            opcode, length = _RECORD.unpack_from(summary, at)
            body = summary[at + 9:at + 9 + length]
            if len(body) != length:
                return None
            record = _read(_PARSED[opcode], body) if opcode in _PARSED else None
            if isinstance(record, Schema):
                index.schemas[record.id] = record
            elif isinstance(record, Channel):
                index.channels[record.id] = record
            elif isinstance(record, Statistics):
                index.statistics = record
            elif isinstance(record, ChunkIndex):
                end = record.chunk_start_offset + record.chunk_length
                if not self.data_start <= record.chunk_start_offset < end <= summary_start:
                    return None
                self._check_declared_size(record.uncompressed_size, record.chunk_start_offset)
                self._check_record_size(record.chunk_length - 9, record.chunk_start_offset)
                index.entries.append(Entry(record.chunk_start_offset, record.chunk_length,
                                           _log_time(record.message_start_time),
                                           _log_time(record.message_end_time),
                                           message_index=dict(record.message_index_offsets)))
            elif isinstance(record, MetadataIndex):
                metadata_refs.append(record)
            elif isinstance(record, AttachmentIndex):
                index.attachments.append((record.offset, record.length))
            at += 9 + length
        stats = index.statistics
        if stats is None or stats.chunk_count != len(index.entries) or (
                stats.message_count and not index.entries):
            return None  # messages outside chunks, or an index that does not add up: scan
        if stats.metadata_count != len(metadata_refs) or any(
                c not in index.channels for c in stats.channel_message_counts):
            return None
        index.counts = {c: n for c, n in stats.channel_message_counts.items() if n}
        for ref in metadata_refs:
            record = self._read_record(ref.offset, ref.length, Opcode.METADATA)
            if not isinstance(record, Metadata):
                return None
            index.metadata[record.name] = dict(record.metadata)
        index.entries.sort(key=lambda e: e.offset)
        return index

    def _read_record(self, offset: int, length: int, opcode: int) -> object | None:
        data = self.pread(offset, length)
        if len(data) != length or length < 9 or data[0] != opcode:
            return None
        (record_length,) = struct.unpack_from("<Q", data, 1)
        if record_length != length - 9:
            return None
        try:
            return _read(_PARSED[opcode], data[9:])
        except Exception:  # a damaged record makes the mcap parser raise many types
            return None

    def scan(self) -> Index:
        """One sequential pass: every chunk checked and indexed, nothing kept but the index.

        A file cut short or damaged keeps what is whole (``cut`` says why it stopped).
        """
        index = Index()
        offset = self.data_start
        stream = io.BufferedReader(self._file, buffer_size=1 << 20)  # type: ignore[arg-type]
        stream.seek(offset)
        try:
            self._scan_records(index, stream, offset)
        finally:
            stream.detach()
        self._count(index)
        return index

    def _scan_records(self, index: Index, stream: io.BufferedReader, offset: int) -> None:
        size = self.size
        try:
            while True:
                head = stream.read(9)
                if len(head) < 9:
                    raise EOFError("record header cut short")
                opcode, length = _RECORD.unpack(head)
                start, offset = offset + 9, offset + 9 + length
                if offset > size:
                    raise EOFError("record cut short")
                if opcode == Opcode.CHUNK:
                    index.chunks_seen += 1
                    self._check_record_size(length, start - 9)
                    self._scan_chunk(index, stream.read(length), start - 9, length + 9)
                elif opcode == Opcode.MESSAGE:
                    prefix = stream.read(_MESSAGE_PREFIX.size)
                    channel_id, _, log_time, _ = _MESSAGE_PREFIX.unpack(prefix)
                    log_time = _log_time(log_time)
                    stream.seek(offset)
                    entry = Entry(start - 9, length + 9, log_time, log_time, is_chunk=False,
                                  spans={channel_id: Span(1, log_time, log_time)})
                    index.entries.append(entry)
                elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.METADATA,
                                Opcode.ATTACHMENT, Opcode.STATISTICS):
                    record = _read(_PARSED[opcode], stream.read(length))
                    self._keep(index, record, start - 9, length + 9)
                elif opcode == Opcode.FOOTER:
                    stream.seek(offset)
                    if stream.read(len(MCAP_MAGIC) + 1) != MCAP_MAGIC:
                        raise EOFError("the closing magic bytes are missing")
                    break
                else:  # index records and unknown opcodes: skipped
                    stream.seek(offset)
        except LogFormatError:
            raise
        except Exception as error:  # whatever a cut or damaged record makes a parser raise
            index.cut = error

    @staticmethod
    def _keep(index: Index, record: object, offset: int, length: int) -> None:
        if isinstance(record, Schema):
            index.schemas[record.id] = record
        elif isinstance(record, Channel):
            index.channels[record.id] = record
        elif isinstance(record, Metadata):
            index.metadata[record.name] = dict(record.metadata)
            index.metadata_seen += 1
        elif isinstance(record, Attachment):
            index.attachments.append((offset, length))
        elif isinstance(record, Statistics):
            index.statistics = record

    def _scan_chunk(self, index: Index, record: bytes, offset: int, length: int) -> None:
        try:
            body, start_ns, end_ns = self._chunk_body(record, offset)
            records, messages = _parse_chunk(body)
        except DamagedChunk:
            index.damaged_chunks += 1
            index.damaged_bytes += length - 9
            return
        for item in records:
            self._keep(index, item, offset, length)
        spans: dict[int, Span] = {}
        for channel_id, log_time, _, _ in messages:
            span = spans.get(channel_id)
            if span is None:
                spans[channel_id] = Span(1, log_time, log_time)
            else:
                span.count += 1
                span.first, span.last = min(span.first, log_time), max(span.last, log_time)
        times = [m[1] for m in messages]
        index.entries.append(Entry(offset, length, min(times, default=start_ns),
                                   max(times, default=end_ns), spans=spans))

    @staticmethod
    def _count(index: Index) -> None:
        """Messages per channel; those of channels never defined are counted apart."""
        for entry in index.entries:
            for channel_id, span in (entry.spans or {}).items():
                into = index.counts if channel_id in index.channels else index.unknown
                into[channel_id] = into.get(channel_id, 0) + span.count

    # -- chunks ------------------------------------------------------------------------
    def _check_declared_size(self, size: int, offset: int) -> None:
        if size > MAX_CHUNK_BYTES:
            raise LogFormatError(
                f"{self.path}: the chunk at offset {offset} declares {size} bytes "
                f"uncompressed, over the {MAX_CHUNK_BYTES >> 20} MiB limit: refused")

    def _check_record_size(self, length: int, offset: int) -> None:
        if length > MAX_CHUNK_BYTES + _SLACK:  # compressed, it cannot be much larger
            raise LogFormatError(
                f"{self.path}: the chunk at offset {offset} is {length} bytes, over the "
                f"{MAX_CHUNK_BYTES >> 20} MiB limit: refused")

    def _chunk_body(self, record: bytes | memoryview, offset: int) -> tuple[bytes, int, int]:
        """The checked, decompressed records of a chunk record (without its 9-byte prefix).

        Raises :class:`DamagedChunk` when its bytes cannot be trusted, and LogFormatError
        when it truly declares more than :data:`MAX_CHUNK_BYTES`.
        """
        try:
            start_ns, end_ns, uncompressed_size, crc = _CHUNK_PREFIX.unpack_from(record, 0)
            at = _CHUNK_PREFIX.size
            (name_length,) = struct.unpack_from("<I", record, at)
            compression = bytes(record[at + 4:at + 4 + name_length]).decode()
            at += 4 + name_length
            (records_length,) = struct.unpack_from("<Q", record, at)
        except (struct.error, UnicodeDecodeError):
            raise DamagedChunk from None
        if at + 8 + records_length > len(record):
            raise DamagedChunk
        compressed = memoryview(record)[at + 8:at + 8 + records_length]
        declared = -2
        if compression == "zstd":
            try:
                declared = zstandard.frame_content_size(compressed)
            except zstandard.ZstdError:
                raise DamagedChunk from None
        if uncompressed_size > MAX_CHUNK_BYTES:
            if (declared == uncompressed_size or compression == "lz4"
                    or (compression == "" and records_length == uncompressed_size)):
                self._check_declared_size(uncompressed_size, offset)
            raise DamagedChunk  # a damaged size field, not what the chunk holds
        try:
            if compression == "zstd":
                if declared not in (-1, uncompressed_size):
                    raise DamagedChunk  # never allocate what a damaged frame header says
                body = zstandard.ZstdDecompressor().decompress(
                    compressed, max_output_size=max(uncompressed_size, 1))
            elif compression == "lz4":
                body = lz4.frame.LZ4FrameDecompressor().decompress(
                    bytes(compressed), max_length=uncompressed_size + 1)
            elif compression == "":
                body = bytes(compressed)
            else:  # MCAP knows no other: a damaged name (or a file from no MCAP writer)
                raise DamagedChunk
        except DamagedChunk:
            raise
        except Exception:  # zstd / lz4 errors on damaged frames
            raise DamagedChunk from None
        if len(body) != uncompressed_size or (crc != 0 and zlib.crc32(body) != crc):
            raise DamagedChunk
        try:
            return body, _log_time(start_ns), _log_time(end_ns)
        except ValueError:
            raise DamagedChunk from None

    def read_entry(self, entry: Entry, channels: set[int] | None,
                   ) -> list[tuple[int, int, bytes]]:
        """The messages ``(channel, log_time, payload)`` of an entry, in file order, of
        ``channels`` only (None: all). Raises :class:`DamagedChunk`."""
        rows, body = self._entry_messages(entry)
        if not entry.is_chunk:
            return [(c, t, body[a:b]) for c, t, a, b in rows
                    if channels is None or c in channels]
        view = memoryview(body)
        return [(c, t, view[a:b].tobytes()) for c, t, a, b in rows
                if channels is None or c in channels]

    def entry_spans(self, entry: Entry) -> dict[int, Span]:
        """Check an entry and count its messages per channel (no payload is copied).
        Raises :class:`DamagedChunk`."""
        rows, _ = self._entry_messages(entry)
        spans: dict[int, Span] = {}
        for channel_id, log_time, _, _ in rows:
            span = spans.get(channel_id)
            if span is None:
                spans[channel_id] = Span(1, log_time, log_time)
            else:
                span.count += 1
                if log_time < span.first:
                    span.first = log_time
                if log_time > span.last:
                    span.last = log_time
        return spans

    def verify_entry(self, entry: Entry) -> None:
        """Check an entry's size, CRC-32 and compression without parsing its records.
        Raises :class:`DamagedChunk`."""
        record = self.pread(entry.offset, entry.length)
        if len(record) != entry.length or entry.length < 9:
            raise DamagedChunk
        opcode, length = _RECORD.unpack_from(record)
        if opcode != (Opcode.CHUNK if entry.is_chunk else Opcode.MESSAGE) or (
                length != entry.length - 9):
            raise DamagedChunk
        if entry.is_chunk:
            self._chunk_body(memoryview(record)[9:], entry.offset)

    def _entry_messages(self, entry: Entry) -> tuple[list[tuple[int, int, int, int]], bytes]:
        """The checked records of an entry: messages as (channel, log time, payload start,
        end) in the returned bytes."""
        record = self.pread(entry.offset, entry.length)
        if len(record) != entry.length or entry.length < 9:
            raise DamagedChunk
        opcode, length = _RECORD.unpack_from(record)
        expected = Opcode.CHUNK if entry.is_chunk else Opcode.MESSAGE
        if opcode != expected or length != entry.length - 9:
            raise DamagedChunk
        if not entry.is_chunk:
            channel_id, _, log_time, _ = _MESSAGE_PREFIX.unpack_from(record, 9)
            return [(channel_id, log_time, 9 + _MESSAGE_PREFIX.size, len(record))], record
        body, _, _ = self._chunk_body(memoryview(record)[9:], entry.offset)
        del record
        _, messages = _parse_chunk(body, records=False)
        return messages, body

    def message_index_span(self, entry: Entry, channel_id: int) -> Span | None:
        """The span of one channel in a chunk, from its MessageIndex record (not checked by
        any CRC: used for rates and ranges only); None when it cannot be read."""
        offset = entry.message_index.get(channel_id)
        if offset is None:
            return None
        head = self.pread(offset, 9 + 6)
        if len(head) < 15 or head[0] != Opcode.MESSAGE_INDEX:
            return None
        (length,) = struct.unpack_from("<Q", head, 1)
        channel, array_bytes = struct.unpack_from("<HI", head, 9)
        if channel != channel_id or array_bytes % 16 or array_bytes + 6 > length:
            return None
        data = self.pread(offset + 15, array_bytes)
        if len(data) != array_bytes or not array_bytes:
            return None
        pairs = np.frombuffer(data, dtype="<u8").reshape(-1, 2)
        times = pairs[:, 0]
        return Span(len(times), int(times.min()), int(times.max()))

    def attachment(self, offset: int, length: int) -> Attachment | None:
        """The Attachment record at ``offset`` (None if it is not one)."""
        record = self._read_record(offset, length, Opcode.ATTACHMENT)
        return record if isinstance(record, Attachment) else None


def _parse_chunk(body: bytes, records: bool = True,
                 ) -> tuple[list[object], list[tuple[int, int, int, int]]]:
    """The records of a checked chunk: parsed Schema/Channel/... records (when asked) and
    messages as ``(channel, log_time, payload start, payload end)``."""
    parsed: list[object] = []
    messages: list[tuple[int, int, int, int]] = []
    try:
        offset, end = 0, len(body)
        while offset < end:
            opcode, length = _RECORD.unpack_from(body, offset)
            start, offset = offset + 9, offset + 9 + length
            if offset > end:
                raise DamagedChunk
            if opcode == Opcode.MESSAGE:
                channel_id, _, log_time, _ = _MESSAGE_PREFIX.unpack_from(body, start)
                messages.append((channel_id, _log_time(log_time),
                                 start + _MESSAGE_PREFIX.size, offset))
            elif records and opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.METADATA,
                                        Opcode.ATTACHMENT):
                parsed.append(_read(_PARSED[opcode], body[start:offset]))
    except DamagedChunk:
        raise
    except Exception:  # a CRC-valid chunk that is still not MCAP (written wrong)
        raise DamagedChunk from None
    return parsed, messages
