"""The UDP wire format of the operator stream: compact, versioned, validated, no pickle.

Every datagram starts with a 22-byte header, in network byte order (big-endian)::

    offset size  field
    0      4     magic        b"TPLG"
    4      1     version      1
    5      1     type         1 = DATA, 2 = HELLO
    6      2     flags        bit 0: the sender delayed it through a delay model;
                              other bits reserved (sent as 0, ignored on receipt)
    8      4     seq          uint32 sequence number of the data packet
    12     8     send_ns      int64 operator time stamp, ns since the Unix epoch
    20     2     count        uint16 number of channels

then, for DATA, ``count`` float64 values (big-endian); for HELLO, ``count`` channel
names, each a uint8 byte length and that many UTF-8 bytes. A HELLO's ``seq`` is the
sequence number of the next DATA packet. The datagram must be exactly as long as the
header says. No datagram exceeds :data:`MAX_DATAGRAM_BYTES` (one Ethernet frame: no IP
fragmentation), so a DATA packet holds at most :data:`MAX_CHANNELS` values.

:func:`decode_packet` raises :class:`MalformedPacket` (with a short ``reason``) for any
datagram that breaks these rules; the recorder counts and skips them.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from teleoplog.errors import ConfigError

MAGIC = b"TPLG"
VERSION = 1
TYPE_DATA = 1
TYPE_HELLO = 2
FLAG_DELAYED = 0x0001
HEADER = struct.Struct("!4sBBHIqH")
HEADER_BYTES = HEADER.size
MAX_DATAGRAM_BYTES = 1472
"""1500-byte Ethernet MTU - 20 (IPv4 header) - 8 (UDP header)."""
MAX_CHANNELS = (MAX_DATAGRAM_BYTES - HEADER_BYTES) // 8
MAX_NAME_BYTES = 255
_VALUE = np.dtype(">f8")
_UINT32_MAX = 2**32 - 1


class MalformedPacket(ValueError):  # noqa: N818 - the name the recorder's counters use
    """A datagram that is not a valid teleoplog packet (internal: counted, never shown)."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


@dataclass(frozen=True)
class DataPacket:
    """One operator sample: sequence number, send time stamp, channel values."""

    seq: int
    send_ns: int
    values: np.ndarray
    flags: int = 0


@dataclass(frozen=True)
class HelloPacket:
    """The stream's channel names (sent first, then every few seconds)."""

    seq: int
    send_ns: int
    names: tuple[str, ...]
    flags: int = 0


def _header(kind: int, seq: int, send_ns: int, count: int, flags: int) -> bytes:
    if not 0 <= seq <= _UINT32_MAX:
        raise ValueError(f"sequence number {seq} does not fit in uint32")
    if not 0 <= flags <= 0xFFFF:
        raise ValueError(f"flags {flags} do not fit in uint16")
    return HEADER.pack(MAGIC, VERSION, kind, flags, seq, send_ns, count)


def encode_data(seq: int, send_ns: int, values: np.ndarray, flags: int = 0) -> bytes:
    """The DATA datagram of one sample; raises ConfigError when it cannot fit."""
    values = np.asarray(values, dtype=np.float64).ravel()
    if values.size > MAX_CHANNELS:
        raise ConfigError(f"{values.size} channels do not fit in one datagram "
                          f"(at most {MAX_CHANNELS})")
    if not np.all(np.isfinite(values)):
        raise ConfigError(f"packet {seq} holds a value that is not finite")
    header = _header(TYPE_DATA, seq, int(send_ns), values.size, flags)
    return header + values.astype(_VALUE).tobytes()


def encode_hello(seq: int, send_ns: int, names: Sequence[str], flags: int = 0) -> bytes:
    """The HELLO datagram announcing the channel names; raises ConfigError when too long."""
    parts = []
    for name in names:
        raw = name.encode("utf-8")
        if not raw or len(raw) > MAX_NAME_BYTES:
            raise ConfigError(f"channel name {name!r} must be 1 to {MAX_NAME_BYTES} UTF-8 bytes")
        parts.append(bytes([len(raw)]) + raw)
    if len(set(names)) != len(names):
        raise ConfigError("channel names must be unique")
    datagram = _header(TYPE_HELLO, seq, int(send_ns), len(parts), flags) + b"".join(parts)
    if len(datagram) > MAX_DATAGRAM_BYTES or len(parts) > MAX_CHANNELS:
        raise ConfigError(f"the channel names do not fit in one {MAX_DATAGRAM_BYTES}-byte datagram")
    return datagram


def encode_packet(packet: DataPacket | HelloPacket) -> bytes:
    """The datagram of a :class:`DataPacket` or :class:`HelloPacket`."""
    if isinstance(packet, DataPacket):
        return encode_data(packet.seq, packet.send_ns, packet.values, packet.flags)
    return encode_hello(packet.seq, packet.send_ns, packet.names, packet.flags)


def decode_packet(datagram: bytes) -> DataPacket | HelloPacket:
    """Parse and validate a datagram; raises :class:`MalformedPacket` when it is not valid."""
    size = len(datagram)
    if size > MAX_DATAGRAM_BYTES:
        raise MalformedPacket("oversized", f"{size} bytes > {MAX_DATAGRAM_BYTES}")
    if size < HEADER_BYTES:
        raise MalformedPacket("truncated", f"{size} bytes, the header alone is {HEADER_BYTES}")
    magic, version, kind, flags, seq, send_ns, count = HEADER.unpack_from(datagram)
    if magic != MAGIC:
        raise MalformedPacket("magic", f"bad magic {magic!r}")
    if version != VERSION:
        raise MalformedPacket("version", f"version {version}, this reader knows {VERSION}")
    body = memoryview(datagram)[HEADER_BYTES:]
    if kind == TYPE_DATA:
        if len(body) != 8 * count:
            raise MalformedPacket("length", f"{count} channels need {8 * count} bytes, "
                                  f"got {len(body)}")
        values = np.frombuffer(body, dtype=_VALUE).astype(np.float64)
        if not np.all(np.isfinite(values)):
            raise MalformedPacket("values", f"packet {seq} holds a non-finite value")
        return DataPacket(seq, send_ns, values, flags)
    if kind == TYPE_HELLO:
        return HelloPacket(seq, send_ns, _decode_names(body, count), flags)
    raise MalformedPacket("type", f"unknown packet type {kind}")


def _decode_names(body: memoryview, count: int) -> tuple[str, ...]:
    names: list[str] = []
    offset = 0
    for _ in range(count):
        if offset >= len(body):
            raise MalformedPacket("length", f"HELLO announces {count} names, holds {len(names)}")
        length = body[offset]
        raw = bytes(body[offset + 1: offset + 1 + length])
        if length == 0 or len(raw) != length:
            raise MalformedPacket("names", "empty or truncated channel name")
        try:
            names.append(raw.decode("utf-8"))
        except UnicodeDecodeError:
            raise MalformedPacket("names", "a channel name is not UTF-8") from None
        offset += 1 + length
    if offset != len(body):
        raise MalformedPacket("length", f"{len(body) - offset} bytes after the last name")
    if len(set(names)) != len(names):
        raise MalformedPacket("names", "duplicate channel names")
    return tuple(names)
