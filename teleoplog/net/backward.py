"""Robot to operator: the backward delay (S4) behind the operator's jitter buffer (S7).

The paper's setting (S9, S10): a constant backward delay tau_b = tau_b,D = tau_f,D,
no jitter, so the buffer adds nothing. With jitter, a :class:`FixedJitterBuffer` of
length d turns it back into the constant tau_b,D + d (S7) and drops the packets later
than that; an :class:`AdaptiveJitterBuffer` trades drops for a varying delay it reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from teleoplog.net.channel import Deliveries, ForwardChannel
from teleoplog.net.delay import ConstantDelay, DelayModel
from teleoplog.net.duplication import Duplication
from teleoplog.net.jitter_buffer import FixedJitterBuffer, JitterBuffer, Playout
from teleoplog.net.loss import LossModel, NoLoss


@dataclass
class BackwardChannel:
    """A one-way channel (delay with deterministic part tau_b,D, loss) + a jitter buffer."""

    delay: DelayModel
    buffer: JitterBuffer
    loss: LossModel = field(default_factory=NoLoss)

    @classmethod
    def paper(cls, tau_bd_ns: int) -> BackwardChannel:
        """S9-S10: tau_b = tau_b,D, no jitter, a buffer of length 0."""
        return cls(ConstantDelay(tau_bd_ns), FixedJitterBuffer(0, tau_bd_ns))

    @classmethod
    def with_fixed_buffer(cls, delay: DelayModel, length_ns: int,
                          loss: LossModel | None = None) -> BackwardChannel:
        """A jittery delay behind a buffer of length d: the operator sees tau_b,D + d (S7)."""
        return cls(delay, FixedJitterBuffer(length_ns, delay.nominal_ns), loss or NoLoss())

    @property
    def channel(self) -> ForwardChannel:
        """The raw one-way channel (before the buffer)."""
        return ForwardChannel(self.delay, self.loss, Duplication())

    def transmit(self, send_ns: np.ndarray, rng: np.random.Generator) -> Deliveries:
        """The raw arrivals at the operator (before the buffer)."""
        return self.channel.transmit(send_ns, rng)

    def deliver(self, send_ns: np.ndarray, rng: np.random.Generator) -> Playout:
        """What the operator sees of the robot packets sent at ``send_ns``."""
        return self.buffer.run(self.transmit(send_ns, rng))

    def current_delay_ns(self) -> int:
        """What the robot should assume for tau_b now: tau_b,D + d (S9 with a buffer)."""
        return self.buffer.current_delay_ns()
