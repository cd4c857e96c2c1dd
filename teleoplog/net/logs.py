"""Reading the packets a robot-side log recorded (``/robot/received``, teleoplog_msgs/Packet)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.errors import LogFormatError
from teleoplog.log import LogReader
from teleoplog.log import types as log_types
from teleoplog.log.topics import RECEIVED_PACKETS


@dataclass(frozen=True)
class PacketTable:
    """Every recorded packet, in log (receive) order."""

    seq: np.ndarray         # int64
    send_ns: np.ndarray     # int64, operator clock
    receive_ns: np.ndarray  # int64, robot clock
    values: np.ndarray      # float64 [N, C]
    names: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.seq.size)

    @property
    def tau_f_ns(self) -> np.ndarray:
        """S8: receive - send per packet."""
        return self.receive_ns - self.send_ns


def packet_topic(reader: LogReader, topic: str | None) -> str:
    """``topic``, or the log's packet topic (/robot/received, else its only Packet topic)."""
    if topic is not None:
        return topic
    topics = [name for name, info in reader.topics().items()
              if info.type == log_types.PACKET]
    if RECEIVED_PACKETS in topics or not topics:
        return RECEIVED_PACKETS
    if len(topics) > 1:
        raise LogFormatError(f"{reader.path.name} has several packet topics "
                             f"({', '.join(topics)}); say which one")
    return topics[0]


def read_packets(path: str | Path, topic: str | None = None) -> PacketTable:
    """The packets of a log (decoded message by message; the names of the last one)."""
    reader = LogReader(path)
    topic = packet_topic(reader, topic)
    if reader.topic_type(topic) != log_types.PACKET:
        raise LogFormatError(f"topic {topic!r} holds {reader.topic_type(topic)}, not packets")
    _, payloads = reader.raw(topic)
    messages = [reader.decode(topic, payload) for payload in payloads]
    widths = {len(m.values) for m in messages}
    if len(widths) > 1:
        raise LogFormatError(f"topic {topic!r} mixes packets of {sorted(widths)} channels")
    width = widths.pop() if widths else 0
    names = tuple(messages[-1].names) if messages else ()
    values = (np.stack([np.asarray(m.values, dtype=np.float64) for m in messages])
              if messages else np.zeros((0, width)))
    return PacketTable(
        seq=np.array([m.seq for m in messages], dtype=np.int64),
        send_ns=np.array([m.send_time_ns for m in messages], dtype=np.int64),
        receive_ns=np.array([m.receive_time_ns for m in messages], dtype=np.int64),
        values=values, names=names,
    )
