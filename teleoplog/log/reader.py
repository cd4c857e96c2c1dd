"""MCAP reader: topics, metadata, attachments, messages by topic and time range.

A finished log is opened from its summary (:mod:`teleoplog.log.mcap_file`): topics,
counts, times and metadata come without reading a chunk, and a read of some topics or
of a time range reads only the chunks that hold them, one at a time. Every chunk is
checked against its CRC-32 (and its declared size) before any of its records is used: a
damaged chunk (bytes flipped on disk, a bad copy) is skipped whole, and a
:class:`DamagedLogWarning` says how many chunks and messages were lost (:meth:`check`
reads them all, as ``teleoplog info --check`` does).

A file that was never finished (a crash, SIGKILL), or whose summary is missing or
damaged, is indexed by one sequential pass that keeps everything up to the last whole
record; a :class:`TruncatedLogWarning` (or :class:`DamagedLogWarning`) says how much was
recovered. The reader never returns bytes it could not check, and never raises anything
but :class:`LogFormatError` (or a subclass) on a bad file.

Messages are decoded by the file's own schemas (:mod:`teleoplog.log.file_types`), so a
log with types teleoplog does not know reads as well as its own.
"""

from __future__ import annotations

import functools
import heapq
import json
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.records import Attachment

from teleoplog import strict_json
from teleoplog.errors import LogFormatError, SchemaError, TopicNotFoundError
from teleoplog.log import time_base as tb
from teleoplog.log.file_types import Decoder, FileTypes, SchemaMismatchWarning
from teleoplog.log.mcap_file import (
    MAX_CHUNK_BYTES,
    MCAP_MAGIC,
    DamagedChunk,
    Entry,
    McapFile,
    Span,
)

__all__ = ["MAX_CHUNK_BYTES", "MCAP_MAGIC", "DamagedLogWarning", "LogReader",
           "SchemaMismatchWarning", "TopicInfo", "TruncatedLogWarning"]


class TruncatedLogWarning(UserWarning):
    """A log was not finished; what was whole has been read."""


class DamagedLogWarning(TruncatedLogWarning):
    """Some chunks of a log failed their integrity check and were skipped."""


@dataclass(frozen=True)
class TopicInfo:
    """A topic of a log: its message type and count."""

    name: str
    type: str
    count: int


CHECK_AT_OPEN_BYTES = 16 << 20
"""A finished log up to this size has every chunk checked (decompressed, CRC-32) when it
is opened, within about 0.1 s; a bigger one is opened from its summary, its chunks
checked as they are read."""


class LogReader:
    """Read a teleoplog (or any ROS 2 / ROS 1 / JSON) MCAP log.

    ``check`` decides whether every chunk is read and checked when the file is opened:
    True always, False never (chunks are still checked when read), None (the default)
    for files up to :data:`CHECK_AT_OPEN_BYTES`.
    """

    def __init__(self, path: str | Path, check: bool | None = None) -> None:
        self.path = Path(path)
        self._file = McapFile(self.path)
        index = self._index = self._file.index()
        self._types = FileTypes(self.path.name, index.schemas)
        self._counts = dict(index.counts)
        self._topic_channels: dict[str, list[int]] = {}
        for channel_id in sorted(self._counts):
            topic = index.channels[channel_id].topic
            self._topic_channels.setdefault(topic, []).append(channel_id)
        self.recovered = False
        """True when the file was not finished or had damaged chunks: read in part."""
        self.damaged_chunks = index.damaged_chunks
        self.damaged_bytes = index.damaged_bytes
        self.missing_records = 0
        """Records the file's own Statistics count but the pass did not meet (damaged)."""
        self.recovery_note: str | None = None
        self._cut: Exception | None = index.cut
        self._lost = 0
        if not index.from_summary:
            self._check_scan()
        elif check or (check is None and self._file.size <= CHECK_AT_OPEN_BYTES):
            self._check_all()

    # -- damage ----------------------------------------------------------------------
    def _check_scan(self) -> None:
        index = self._index
        stats = index.statistics if index.cut is None else None
        if stats is not None:  # a record whose opcode was damaged is skipped as unknown
            self.missing_records = (
                max(0, stats.chunk_count - index.chunks_seen)
                + max(0, stats.metadata_count - index.metadata_seen)
                + max(0, stats.attachment_count - len(index.attachments)))
        if index.unknown:
            if index.cut is None and not index.damaged_chunks and not self.missing_records:
                raise LogFormatError(
                    f"{self.path}: message on unknown channel {min(index.unknown)}")
            self._lost = sum(index.unknown.values())
        if stats is not None and not self.missing_records:
            self.missing_records = max(0, stats.message_count - sum(self._counts.values()))
        if index.cut is not None or self.damaged_chunks or self.missing_records:
            self._note_recovery()

    @property
    def damaged(self) -> bool:
        """True when chunks failed their check or records the summary counts are missing."""
        return bool(self.damaged_chunks or self.missing_records)

    def _note_recovery(self, stacklevel: int = 4) -> None:
        count = sum(self._counts.values())
        self.recovered = True
        parts = []
        if self._cut is not None:
            parts.append(f"was not finished ({type(self._cut).__name__})")
        if self.damaged_chunks:
            parts.append(f"has {self.damaged_chunks} damaged chunk"
                         f"{'s' if self.damaged_chunks > 1 else ''} ({self.damaged_bytes} bytes, "
                         "failed the CRC check, skipped)")
        if self.missing_records:
            parts.append(f"misses {self.missing_records} of the records its summary counts "
                         "(damaged record headers)")
        dropped = f", {self._lost} messages of unknown channels dropped" if self._lost else ""
        topics = sum(1 for channels in self._topic_channels.values()
                     if any(self._counts.get(c) for c in channels))
        self.recovery_note = (
            f"{self.path.name} {' and '.join(parts)}: recovered {count} messages "
            f"on {topics} topics from {self._file.size} bytes{dropped}"
        )
        category = DamagedLogWarning if self.damaged else TruncatedLogWarning
        warnings.warn(self.recovery_note, category, stacklevel=stacklevel)

    def _load(self, entry: Entry, channels: set[int] | None, warn: bool = True,
              ) -> list[tuple[int, int, bytes]]:
        """The checked messages of an entry (a damaged one is skipped and accounted)."""
        if entry.damaged:
            return []
        try:
            return self._file.read_entry(entry, channels)
        except DamagedChunk:
            self._damaged(entry, warn)
        return []

    def _damaged(self, entry: Entry, warn: bool) -> None:
        """Account for a chunk that failed its check: skipped, its messages lost."""
        entry.damaged = True
        lost = dict(entry.spans) if entry.spans is not None else {
            c: self._file.message_index_span(entry, c) for c in entry.message_index}
        self.damaged_chunks += 1
        self.damaged_bytes += entry.length - 9
        for channel_id, span in lost.items():
            if channel_id in self._counts and span is not None:
                self._counts[channel_id] = max(0, self._counts[channel_id] - span.count)
        if warn:
            self._note_recovery(stacklevel=6)

    def check(self) -> bool:
        """Read and check every chunk (bounded memory: one at a time); True if all are
        whole. Damage found is warned about once, as when the file was opened."""
        self._check_all()
        return not self.damaged

    def _check_all(self) -> None:
        before = self.damaged_chunks
        for entry in self._index.entries:
            if entry.damaged or entry.spans is not None:  # spans known: checked already
                continue
            try:
                self._file.verify_entry(entry)
            except DamagedChunk:
                self._damaged(entry, warn=False)
        if self.damaged_chunks > before:
            self._note_recovery()  # at LogReader() or check()

    def close(self) -> None:
        """Close the file (also done when the reader is dropped)."""
        self._file.close()

    def __enter__(self) -> LogReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- time base -----------------------------------------------------------------
    @functools.cached_property
    def time_base(self) -> tb.TimeBase | None:
        """The log's ``time_base`` record (None for logs older than it)."""
        return tb.from_metadata(self._index.metadata)

    @functools.cached_property
    def epoch_ns(self) -> int:
        """What every time this reader returns is relative to (0 without a time base)."""
        base = self.time_base
        return base.epoch_ns if base is not None else 0

    # -- summary -------------------------------------------------------------------
    def topics(self) -> dict[str, TopicInfo]:
        """Every topic with messages, by name."""
        return {
            name: TopicInfo(name, self._typename(name),
                            sum(self._counts.get(c, 0) for c in channels))
            for name, channels in sorted(self._topic_channels.items())
        }

    def has_topic(self, topic: str) -> bool:
        """True if the log has messages on ``topic``."""
        return topic in self._topic_channels

    def metadata(self) -> dict[str, dict[str, str]]:
        """Metadata records, by name (values are strings, some JSON)."""
        return dict(self._index.metadata)

    def metadata_value(self, name: str, key: str, default: Any = None) -> Any:
        """One metadata value, JSON-decoded when it is JSON."""
        raw = self._index.metadata.get(name, {}).get(key)
        if raw is None:
            return default
        try:
            return strict_json.loads(raw)
        except json.JSONDecodeError:
            return raw

    def attachments(self) -> list[Attachment]:
        """Attachment records in file order (read when asked for)."""
        found = []
        for offset, length in sorted(self._index.attachments):
            attachment = self._file.attachment(offset, length)
            if attachment is None:
                warnings.warn(f"{self.path.name}: the attachment at offset {offset} is "
                              "damaged: skipped", DamagedLogWarning, stacklevel=2)
            else:
                found.append(attachment)
        return found

    def time_range_ns(self, topic: str | None = None) -> tuple[int, int] | None:
        """First and last log time of ``topic`` (None: over all topics), or None if empty.

        Read from the chunk and message indexes: no chunk is decompressed for a file
        whose summary holds them.
        """
        names = [topic] if topic is not None else list(self._topic_channels)
        if topic is not None:
            self._channels_of(topic)
        channels = {c for name in names for c in self._topic_channels.get(name, ())}
        if not channels:
            return None
        entries = [e for e in self._index.entries if not e.damaged and e.may_hold(channels)]
        first = self._extreme(sorted(entries, key=lambda e: e.start_ns), channels, last=False)
        last = self._extreme(sorted(entries, key=lambda e: -e.end_ns), channels, last=True)
        if first is None or last is None:
            return None
        return first - self.epoch_ns, last - self.epoch_ns

    def _extreme(self, entries: list[Entry], channels: set[int], last: bool) -> int | None:
        best: int | None = None
        for entry in entries:
            bound = entry.end_ns if last else entry.start_ns
            if best is not None and (bound < best if last else bound > best):
                break
            for channel_id in channels:
                span = self._span(entry, channel_id)
                if span is not None:
                    value = span.last if last else span.first
                    best = value if best is None else max(best, value) if last else min(best,
                                                                                         value)
        return best

    def _span(self, entry: Entry, channel_id: int) -> Span | None:
        """Messages of one channel in an entry: from a scan, the message index, or a read."""
        if entry.spans is None:
            if entry.message_index and channel_id not in entry.message_index:
                return None  # the chunk's index lists its channels: not this one
            span = self._file.message_index_span(entry, channel_id)
            if span is not None or entry.damaged:
                return span
            return self._read_spans(entry).get(channel_id)
        return entry.spans.get(channel_id)

    def _read_spans(self, entry: Entry, warn: bool = True) -> dict[int, Span]:
        """Read (and so check) an entry, and keep the spans of its channels."""
        if entry.damaged:
            return {}
        try:
            entry.spans = self._file.entry_spans(entry)
        except DamagedChunk:
            self._damaged(entry, warn)
            return {}
        return entry.spans

    # -- messages ------------------------------------------------------------------
    def _channels_of(self, topic: str) -> list[int]:
        channels = self._topic_channels.get(topic)
        if channels is None:
            known = ", ".join(sorted(self._topic_channels)) or "none"
            raise TopicNotFoundError(f"{self.path} has no topic {topic!r} (topics: {known})")
        return channels

    def _typename(self, topic: str) -> str:
        return self._types.typename(self._index.channels[self._channels_of(topic)[0]])

    def _decoder(self, topic: str) -> Decoder:
        return self._types.decoder(self._index.channels[self._channels_of(topic)[0]])

    def topic_type(self, topic: str) -> str:
        """The message type name of a topic."""
        return self._typename(topic)

    def expect_type(self, topic: str, *typenames: str) -> str:
        """The type of ``topic``; SchemaError unless it is one of ``typenames``."""
        typename = self.topic_type(topic)
        if typename not in typenames:
            expected = " or ".join(typenames)
            raise SchemaError(f"{self.path}: topic {topic!r} holds {typename or 'untyped'} "
                              f"messages, expected {expected}")
        return typename

    def uses_project_type(self, topic: str) -> bool:
        """True when ``topic`` decodes by the project's own definition of its type."""
        return self._decoder(topic).project_type

    def batches(self, topic: str, start_ns: int | None = None, end_ns: int | None = None,
                ) -> Iterator[tuple[np.ndarray, list[bytes]]]:
        """Log times (relative to the time base) and payloads of ``topic``, one chunk at a
        time in file order, read only from the chunks that hold the topic in the
        (inclusive) time range."""
        channels = set(self._channels_of(topic))
        start_ns, end_ns = self._file_times(start_ns, end_ns)
        epoch = self.epoch_ns
        for entry in self._index.entries:
            if not entry.overlaps(start_ns, end_ns) or not entry.may_hold(channels):
                continue
            rows = [(log_time, payload) for _, log_time, payload in self._load(entry, channels)
                    if (start_ns is None or log_time >= start_ns)
                    and (end_ns is None or log_time <= end_ns)]
            if rows:
                yield (np.fromiter((r[0] for r in rows), dtype=np.int64, count=len(rows))
                       - epoch, [r[1] for r in rows])

    def _file_times(self, start_ns: int | None, end_ns: int | None,
                    ) -> tuple[int | None, int | None]:
        """A time range relative to the time base, as the file's own (absolute) times."""
        epoch = self.epoch_ns
        return (None if start_ns is None else start_ns + epoch,
                None if end_ns is None else end_ns + epoch)

    def raw(self, topic: str) -> tuple[np.ndarray, list[bytes]]:
        """Log times (int64 ns relative to the time base, sorted) and CDR payloads of a topic."""
        parts = list(self.batches(topic))
        times = (np.concatenate([p[0] for p in parts]) if parts
                 else np.zeros(0, dtype=np.int64))
        payloads = [payload for _, batch in parts for payload in batch]
        if times.size > 1 and np.any(np.diff(times) < 0):
            order = np.argsort(times, kind="stable")
            return times[order], [payloads[i] for i in order]
        return times, payloads

    def messages(
        self,
        topics: Iterable[str] | None = None,
        start_ns: int | None = None,
        end_ns: int | None = None,
        file_clock: bool = False,
    ) -> Iterator[tuple[str, int, Any]]:
        """Decoded messages ``(topic, log_time_ns, message)`` in log-time order (at equal
        times, in the order the topics are given, then in file order). Times (the range's
        and the messages', log times and stamps) are relative to the time base, or with
        ``file_clock`` the file's own, as other MCAP tools show them.

        Chunks are read a group at a time: the chunks whose time ranges overlap (one, in a
        log written in time order).
        """
        names = sorted(self._topic_channels) if topics is None else list(topics)
        order = {c: i for i, name in enumerate(names) for c in self._channels_of(name)}
        channels = set(order)
        if not file_clock:
            start_ns, end_ns = self._file_times(start_ns, end_ns)
        shift = 0 if file_clock else self.epoch_ns
        entries = sorted((e for e in self._index.entries
                          if e.overlaps(start_ns, end_ns) and e.may_hold(channels)),
                         key=lambda e: (e.start_ns, e.offset))
        group: list[Entry] = []
        group_end = None
        for entry in [*entries, None]:
            if entry is not None and (group_end is None or entry.start_ns <= group_end):
                group.append(entry)
                group_end = max(group_end or entry.end_ns, entry.end_ns)
                continue
            yield from self._group_messages(group, order, start_ns, end_ns, shift)
            group, group_end = ([entry], entry.end_ns) if entry is not None else ([], None)

    def _group_messages(self, group: list[Entry], order: dict[int, int],
                        start_ns: int | None, end_ns: int | None, shift: int,
                        ) -> Iterator[tuple[str, int, Any]]:
        rows: list[tuple[int, int, int, int, bytes]] = []
        for entry in sorted(group, key=lambda e: e.offset):
            for channel_id, log_time, payload in self._load(entry, set(order)):
                if (start_ns is None or log_time >= start_ns) and (end_ns is None
                                                                    or log_time <= end_ns):
                    rows.append((log_time, order[channel_id], len(rows), channel_id, payload))
        heapq.heapify(rows)
        channels = self._index.channels
        while rows:
            log_time, _, _, channel_id, payload = heapq.heappop(rows)
            channel = channels[channel_id]
            message = self._types.decoder(channel).decode(payload)
            yield channel.topic, log_time - shift, tb.shift_stamps(message, -shift)

    def decode(self, topic: str, payload: bytes) -> Any:
        """Decode one payload of ``topic`` by its schema (the file's own definition); stamps
        relative to the time base (:mod:`teleoplog.log.time_base`)."""
        if not self._typename(topic):
            raise SchemaError(f"topic {topic!r} has no schema")
        return tb.shift_stamps(self._decoder(topic).decode(payload), -self.epoch_ns)

    def columns(self, topic: str, field: str | None = None):
        """The topic as columns: see :func:`teleoplog.log.columnar.read_columns`."""
        from teleoplog.log.columnar import read_columns

        return read_columns(self, topic, field)
