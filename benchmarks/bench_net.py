"""Network models: vectorised transmission, Gilbert-Elliott, receiver, jitter buffer, wire.

Peers are the straightforward per-packet implementations of the same models (what a
netem-like simulation loop does), measured in the same run on the same inputs.
"""

from __future__ import annotations

import heapq
import time

import numpy as np

from teleoplog.net import (
    AdaptiveJitterBuffer,
    ForwardChannel,
    GilbertElliottLoss,
    NormalDelay,
    Receiver,
)
from teleoplog.net.wire import decode_packet, encode_data

MS = 1_000_000


def _best(function, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def _per_packet_channel(send_ns: np.ndarray, rng: np.random.Generator) -> list[tuple[int, int]]:
    """Peer: one packet at a time: a normal delay, a Gilbert-Elliott step, a time-sorted queue."""
    p, r, bad = 0.01, 0.25, False
    queue: list[tuple[int, int]] = []
    for k, send in enumerate(send_ns.tolist()):
        bad = (rng.random() >= r) if bad else (rng.random() < p)
        if bad:
            continue
        delay = max(0.0, 750 * MS + 100 * MS * rng.standard_normal())
        heapq.heappush(queue, (send + int(delay), k))
    return [heapq.heappop(queue) for _ in range(len(queue))]


def _per_packet_gilbert(n: int, rng: np.random.Generator) -> np.ndarray:
    p, r, bad = 0.01, 0.25, False
    lost = np.zeros(n, dtype=bool)
    for k in range(n):
        bad = (rng.random() >= r) if bad else (rng.random() < p)
        lost[k] = bad
    return lost


class _NumpyPercentileBuffer(AdaptiveJitterBuffer):
    """Peer: the same adaptive buffer recomputing np.percentile over the window per packet."""

    def _observe(self, delay_ns: int) -> None:
        self._delays.append(delay_ns)
        if len(self._delays) > self.window:
            self._delays.popleft()
        if len(self._delays) >= self.min_samples:
            target = float(np.percentile(np.fromiter(self._delays, np.int64), self.percentile))
            length = min(max(target - self.base_delay_ns, self.min_length_ns), self.max_length_ns)
            self._current = self.base_delay_ns + int(round(length))


def run(quick: bool) -> list[dict]:
    n = 20_000 if quick else 200_000
    send = np.arange(n, dtype=np.int64) * 10 * MS
    rows = []

    channel = ForwardChannel.from_specs("paper:tau_fd=0.75", "ge:p=0.01,r=0.25")
    ours = _best(lambda: channel.transmit(send, np.random.default_rng(0)))
    peer = _best(lambda: _per_packet_channel(send, np.random.default_rng(0)), 1)
    rows.append({"name": f"ForwardChannel.transmit, {n} packets (paper delay + GE loss)",
                 "value": n / ours, "unit": "packet/s", "peer": "per-packet loop + heapq",
                 "speedup": peer / ours})

    model = GilbertElliottLoss(0.01, 0.25)
    ours = _best(lambda: model.lost(n, np.random.default_rng(1)))
    peer = _best(lambda: _per_packet_gilbert(n, np.random.default_rng(1)), 1)
    rows.append({"name": f"Gilbert-Elliott loss, {n} packets", "value": n / ours,
                 "unit": "packet/s", "peer": "per-packet Markov chain", "speedup": peer / ours})

    deliveries = channel.transmit(send, np.random.default_rng(2))
    values = np.zeros((n, 20))

    def receive() -> None:
        receiver = Receiver([f"c{i}" for i in range(20)])
        receiver.feed(deliveries, values)
        for tick in range(0, int(deliveries.arrive_ns.max()) + 10 * MS, 10 * MS):
            receiver.poll(tick)

    ours = _best(receive, 1)
    rows.append({"name": f"Receiver feed + 100 Hz poll, {len(deliveries)} packets",
                 "value": len(deliveries) / ours, "unit": "packet/s", "peer": None,
                 "speedup": None})

    backward = ForwardChannel(NormalDelay(100 * MS, 10 * MS)).transmit(
        send, np.random.default_rng(3))
    ours = _best(lambda: AdaptiveJitterBuffer(100 * MS, window=200).run(backward), 1)
    peer = _best(lambda: _NumpyPercentileBuffer(100 * MS, window=200).run(backward), 1)
    rows.append({"name": f"AdaptiveJitterBuffer.run, {n} packets, window 200",
                 "value": n / ours, "unit": "packet/s", "peer": "np.percentile per packet",
                 "speedup": peer / ours})

    datagrams = [encode_data(k, k, np.arange(20.0)) for k in range(min(n, 20_000))]
    ours = _best(lambda: [decode_packet(d) for d in datagrams])
    rows.append({"name": "decode_packet, 20 channels", "value": len(datagrams) / ours,
                 "unit": "datagram/s", "peer": None, "speedup": None})
    return rows

