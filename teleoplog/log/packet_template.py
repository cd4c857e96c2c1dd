"""CDR bytes of teleoplog_msgs/Packet for one fixed list of channel names, filled in place.

The live recorder writes up to thousands of packets a second, all on the channel names
of the last HELLO. Building a message object and having rosbags serialize it costs
about 45 us a packet; here rosbags serializes one message with those names once, and
each packet only overwrites the bytes of its stamp, sequence number, send and receive
times and values (3 us). The offsets of those fields are found by serializing probes
with rosbags (as :mod:`teleoplog.log.columnar` does to read), so the bytes are exactly
rosbags' for the same message: the tests compare the two on random packets.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.timebase import check_stamp_ns

_STAMP = struct.Struct("<iI")
_SEQ = struct.Struct("<I")
_TIME = struct.Struct("<q")


def _first_difference(a: bytes, b: bytes) -> int:
    diff = np.frombuffer(a, np.uint8) != np.frombuffer(b, np.uint8)
    if len(a) != len(b) or not diff.any():
        raise ConfigError("cannot locate a Packet field in its CDR bytes")
    return int(np.argmax(diff))


class PacketTemplate:
    """Serialize Packets on ``names`` (``len(names)`` values each) without rosbags per packet."""

    def __init__(self, names: Sequence[str]) -> None:
        self.names = tuple(names)
        n = len(self.names)
        zeros = np.zeros(n)
        self._base = t.serialize(m.packet(0, 0, 0, self.names, zeros), t.PACKET)

        def offset(**fields) -> int:
            probe = {"seq": 0, "send_ns": 0, "receive_ns": 0, "values": zeros, **fields}
            return _first_difference(self._base, t.serialize(
                m.packet(probe["seq"], probe["send_ns"], probe["receive_ns"], self.names,
                         probe["values"]), t.PACKET))

        # The header stamp is the receive time: a 1 s receive time moves the stamp's
        # seconds first; -1 ns sets every byte of the receive field (and of the stamp).
        self._stamp = offset(receive_ns=1_000_000_000)
        self._seq = offset(seq=1)
        self._send = offset(send_ns=1)
        ones = t.serialize(m.packet(0, 0, -1, self.names, zeros), t.PACKET)
        changed = np.flatnonzero(np.frombuffer(self._base, np.uint8)
                                 != np.frombuffer(ones, np.uint8))
        self._receive = int(changed[changed >= self._stamp + _STAMP.size][0])
        self._values = offset(values=np.full(n, 1.0)) - 6 if n else -1
        # 1.0 is 00 00 00 00 00 00 f0 3f: its first non-zero byte is the 7th of the value.
        self._n = n

    def serialize(self, seq: int, send_ns: int, receive_ns: int, values: np.ndarray) -> bytes:
        """The CDR payload of one Packet (header stamp = receive time, as messages.packet)."""
        values = np.asarray(values, dtype="<f8")
        if values.shape != (self._n,):
            raise ConfigError(f"a packet on these {self._n} channels needs {self._n} values, "
                              f"got {values.size}")
        buffer = bytearray(self._base)
        seconds, nanoseconds = divmod(check_stamp_ns(receive_ns, "a packet"), 1_000_000_000)
        _STAMP.pack_into(buffer, self._stamp, seconds, nanoseconds)
        _SEQ.pack_into(buffer, self._seq, int(seq))
        _TIME.pack_into(buffer, self._send, int(send_ns))
        _TIME.pack_into(buffer, self._receive, int(receive_ns))
        if self._n:
            buffer[self._values:self._values + 8 * self._n] = values.tobytes()
        return bytes(buffer)
