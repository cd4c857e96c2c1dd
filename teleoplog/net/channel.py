"""A one-way channel: delay model + loss model + duplication (S3, S4).

``ForwardChannel.transmit(send_ns, rng)`` carries every packet of a replay at once:
packet k, sent at send_ns[k], gets its own delay tau_k and arrives at send_ns[k] + tau_k,
unless it is lost; a duplicated packet arrives twice. A packet sent later may arrive
earlier: reordering emerges from the per-packet delays, as in netem's time-sorted queue.
The generator is split into three independent streams (delay, loss, duplication), so
changing the loss model does not change the delays a seed gives. A recorded trace
(:class:`teleoplog.net.trace.TraceDelay` by sequence number) also brings the losses and
duplicates of the recorded link; the loss and duplication models act on top of them.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.net.config import parse_delay_model, parse_loss_model
from teleoplog.net.delay import ConstantDelay, DelayModel
from teleoplog.net.duplication import Duplication
from teleoplog.net.loss import LossModel, NoLoss


@dataclass(frozen=True)
class Deliveries:
    """What arrives, in arrival order (ties: send order, the original before its copy).

    ``index`` refers to the transmitted array; lost packets are absent and duplicated
    ones appear twice (``duplicate`` marks the copy).
    """

    index: np.ndarray       # int64, packet index into the transmitted send_ns
    send_ns: np.ndarray     # int64
    arrive_ns: np.ndarray   # int64
    duplicate: np.ndarray   # bool, True for the second copy of a packet
    n_sent: int
    lost: np.ndarray = field(repr=False)  # int64, indices of the lost packets

    def __len__(self) -> int:
        return int(self.index.size)

    @property
    def delay_ns(self) -> np.ndarray:
        """The one-way delay of every delivery, arrive - send (int64 ns)."""
        return self.arrive_ns - self.send_ns

    @property
    def n_lost(self) -> int:
        """Packets that never arrive."""
        return int(self.lost.size)

    @property
    def n_duplicates(self) -> int:
        """Extra copies delivered."""
        return int(np.count_nonzero(self.duplicate))

    @property
    def n_reordered(self) -> int:
        """Deliveries that arrive after a packet sent later (sequence inversions on arrival)."""
        if self.index.size == 0:
            return 0
        seen_max = np.maximum.accumulate(self.index)
        return int(np.count_nonzero(self.index[1:] < seen_max[:-1]))


@dataclass(frozen=True)
class ForwardChannel:
    """Operator to robot: tau_f = tau_f,D + tau_f,S per packet (S3), losses, duplicates."""

    delay: DelayModel
    loss: LossModel = field(default_factory=NoLoss)
    duplication: Duplication = field(default_factory=Duplication)

    def transmit(self, send_ns: np.ndarray, rng: np.random.Generator) -> Deliveries:
        """Carry the packets sent at ``send_ns`` (int64, in send order); see :class:`Deliveries`."""
        send_ns = np.asarray(send_ns)
        if send_ns.ndim != 1 or not np.issubdtype(send_ns.dtype, np.integer):
            raise ConfigError("transmit: send times must be a 1-D array of integer nanoseconds")
        send_ns = send_ns.astype(np.int64)
        n = send_ns.size
        delay_rng, loss_rng, dup_rng = (np.random.default_rng(seed)
                                        for seed in rng.integers(0, 2**63, size=3))
        delays = self.delay.sample(n, delay_rng)
        lost = self.loss.lost(n, loss_rng) | self.delay.recorded_losses(n)
        copied = self.duplication.duplicated(n, dup_rng) & ~lost
        kept = np.flatnonzero(~lost)
        copies = np.flatnonzero(copied)
        trace_copies, trace_copy_delays = self.delay.recorded_copies(n)
        again = ~lost[trace_copies]  # a recorded duplicate of a packet lost here is lost too
        trace_copies, trace_copy_delays = trace_copies[again], trace_copy_delays[again]
        index = np.concatenate([kept, copies, trace_copies]).astype(np.int64)
        is_copy = np.concatenate([np.zeros(kept.size, bool),
                                  np.ones(copies.size + trace_copies.size, bool)])
        offset = np.concatenate([delays[kept], delays[copies] + self.duplication.gap_ns,
                                 trace_copy_delays]).astype(np.int64)
        arrive = send_ns[index] + offset
        order = np.lexsort((is_copy, index, arrive))
        return Deliveries(index=index[order], send_ns=send_ns[index[order]],
                          arrive_ns=arrive[order].astype(np.int64), duplicate=is_copy[order],
                          n_sent=n, lost=np.flatnonzero(lost).astype(np.int64))

    def to_dict(self) -> dict[str, Any]:
        """The configuration, as plain data (for a log's provenance metadata)."""
        return {"delay": self.delay.to_dict(), "loss": self.loss.to_dict(),
                "duplicate": self.duplication.to_dict()}

    @classmethod
    def from_specs(cls, delay: str | Mapping[str, Any] | DelayModel,
                   loss: str | Mapping[str, Any] | LossModel | None = None,
                   duplicate: str | float | Mapping[str, Any] | None = None) -> ForwardChannel:
        """A channel from the three specs (see :mod:`teleoplog.net.config`)."""
        return cls(parse_delay_model(delay), parse_loss_model(loss),
                   duplicate if isinstance(duplicate, Duplication)
                   else Duplication.parse(duplicate))  # type: ignore[arg-type]

    @classmethod
    def from_dict(cls, config: Mapping[str, Any]) -> ForwardChannel:
        """A channel from ``{"delay": ..., "loss": ..., "duplicate": ...}`` (delay required)."""
        unknown = sorted(set(config) - {"delay", "loss", "duplicate"})
        if unknown:
            raise ConfigError(f"channel: unknown key {unknown[0]!r} (expected delay, loss, "
                              "duplicate)")
        if "delay" not in config:
            raise ConfigError("channel: missing 'delay'")
        return cls.from_specs(config["delay"], config.get("loss"), config.get("duplicate"))

    @classmethod
    def ideal(cls) -> ForwardChannel:
        """No delay, no loss: the ground-truth operator stream."""
        return cls(ConstantDelay(0))
