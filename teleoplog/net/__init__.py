"""The network between operator and robot (Appendix III): delays, losses, receiver, buffers.

Offline, a :class:`ForwardChannel` (delay model + loss + duplication, S3-S6) carries a
whole stream at once; the robot's :class:`Receiver` measures tau_f (S8) and re-orders
by time stamp; a :class:`BackwardChannel` with a jitter buffer makes the backward delay
constant (S7, S9, S10). Live, :func:`stream_log` sends a stream over UDP and
:class:`UdpRecorder` records what arrives into an MCAP log (wire format: :mod:`.wire`).
"""

from teleoplog.lazy_exports import lazy_exports

_EXPORTS = {
    "backward": ("BackwardChannel",),
    "channel": ("Deliveries", "ForwardChannel"),
    "clock": ("ClockError",),
    "config": ("parse_delay_model", "parse_loss_model"),
    "delay": ("PAPER_JITTER_RATIO", "ConstantDelay", "CorrelatedNormalDelay", "DelayModel",
              "NormalDelay", "PaperDelay", "UniformDelay"),
    "duplication": ("Duplication",),
    "jitter_buffer": ("AdaptiveJitterBuffer", "FixedJitterBuffer", "JitterBuffer",
                      "JitterBufferStats", "Played", "Playout"),
    "logs": ("PacketTable", "read_packets"),
    "loss": ("BernoulliLoss", "GilbertElliottLoss", "LossModel", "NoLoss"),
    "netem": ("ParetoDelay", "ParetoNormalDelay"),
    "receiver": ("Observation", "Observations", "Receiver", "ReceiverStats"),
    "recorder": ("RecorderStats", "UdpRecorder"),
    "schedule": ("CONTROLLER_RATE_HZ", "RECEIVE_RATE_HZ", "RateDivider"),
    "streamer": ("StreamReport", "stream_log"),
    "trace": ("TraceDelay",),
    "wire": ("MAX_DATAGRAM_BYTES", "DataPacket", "HelloPacket", "MalformedPacket",
             "decode_packet", "encode_packet"),
}
"""Submodule -> the names this package re-exports from it, imported on first use (so that
a light submodule, e.g. the CLI's defaults, does not pull in the whole network stack)."""
__all__, __getattr__ = lazy_exports(__name__, _EXPORTS, globals())
