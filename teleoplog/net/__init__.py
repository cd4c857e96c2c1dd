"""The network between operator and robot (Appendix III): delays, losses, receiver, buffers.

Offline, a :class:`ForwardChannel` (delay model + loss + duplication, S3-S6) carries a
whole stream at once; the robot's :class:`Receiver` measures tau_f (S8) and re-orders
by time stamp; a :class:`BackwardChannel` with a jitter buffer makes the backward delay
constant (S7, S9, S10). Live, :func:`stream_log` sends a stream over UDP and
:class:`UdpRecorder` records what arrives into an MCAP log (wire format: :mod:`.wire`).
"""

from teleoplog.net.backward import BackwardChannel
from teleoplog.net.channel import Deliveries, ForwardChannel
from teleoplog.net.clock import ClockError
from teleoplog.net.config import parse_delay_model, parse_loss_model
from teleoplog.net.delay import (
    PAPER_JITTER_RATIO,
    ConstantDelay,
    CorrelatedNormalDelay,
    DelayModel,
    NormalDelay,
    PaperDelay,
    UniformDelay,
)
from teleoplog.net.duplication import Duplication
from teleoplog.net.jitter_buffer import (
    AdaptiveJitterBuffer,
    FixedJitterBuffer,
    JitterBuffer,
    JitterBufferStats,
    Played,
    Playout,
)
from teleoplog.net.logs import PacketTable, read_packets
from teleoplog.net.loss import BernoulliLoss, GilbertElliottLoss, LossModel, NoLoss
from teleoplog.net.netem import ParetoDelay, ParetoNormalDelay
from teleoplog.net.receiver import Observation, Observations, Receiver, ReceiverStats
from teleoplog.net.recorder import RecorderStats, UdpRecorder
from teleoplog.net.schedule import CONTROLLER_RATE_HZ, RECEIVE_RATE_HZ, RateDivider
from teleoplog.net.streamer import StreamReport, stream_log
from teleoplog.net.trace import TraceDelay
from teleoplog.net.wire import (
    MAX_DATAGRAM_BYTES,
    DataPacket,
    HelloPacket,
    MalformedPacket,
    decode_packet,
    encode_packet,
)

__all__ = [
    "CONTROLLER_RATE_HZ", "MAX_DATAGRAM_BYTES", "PAPER_JITTER_RATIO", "RECEIVE_RATE_HZ",
    "AdaptiveJitterBuffer", "BackwardChannel", "BernoulliLoss", "ClockError", "ConstantDelay",
    "CorrelatedNormalDelay", "DataPacket", "DelayModel", "Deliveries", "Duplication",
    "FixedJitterBuffer", "ForwardChannel", "GilbertElliottLoss", "HelloPacket", "JitterBuffer",
    "JitterBufferStats", "LossModel", "MalformedPacket", "NoLoss", "NormalDelay", "Observation",
    "Observations", "PacketTable", "PaperDelay", "ParetoDelay", "ParetoNormalDelay", "Played",
    "Playout", "RateDivider", "Receiver", "ReceiverStats", "RecorderStats", "StreamReport",
    "TraceDelay", "UdpRecorder", "UniformDelay", "decode_packet", "encode_packet",
    "parse_delay_model", "parse_loss_model", "read_packets", "stream_log",
]
