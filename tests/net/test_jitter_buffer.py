"""Jitter buffers: constant output delay tau_b,D + d (S7), drops, the adaptive length."""

import numpy as np
import pytest
from scipy.stats import norm

from teleoplog.errors import ConfigError
from teleoplog.net import (
    AdaptiveJitterBuffer,
    BackwardChannel,
    ConstantDelay,
    CorrelatedNormalDelay,
    Duplication,
    FixedJitterBuffer,
    ForwardChannel,
    NormalDelay,
)

MS = 1_000_000
TICK = 10 * MS
TAU_BD = 100 * MS
SIGMA = 10 * MS


def send_times(n):
    return np.arange(n, dtype=np.int64) * TICK


@pytest.mark.parametrize("length_ms", [0, 5, 15, 30])
def test_fixed_buffer_makes_the_delay_constant_and_drops_the_late(length_ms):
    length = length_ms * MS
    channel = BackwardChannel.with_fixed_buffer(NormalDelay(TAU_BD, SIGMA), length)
    n = 20_000
    playout = channel.deliver(send_times(n), np.random.default_rng(4))
    assert np.all(playout.delay_ns == TAU_BD + length)          # S7: constant
    assert np.all(np.diff(playout.send_ns) > 0)                  # re-ordered by time stamp
    assert np.all(playout.arrive_ns <= playout.play_ns)
    expected_drop = norm.sf(length / SIGMA)                      # P(jitter > d)
    assert abs(playout.drop_rate - expected_drop) < 0.01
    assert playout.stats.played + playout.stats.late_drops == n
    assert channel.current_delay_ns() == TAU_BD + length


def test_dropped_are_exactly_those_later_than_the_deadline():
    d = 8 * MS
    out = ForwardChannel(NormalDelay(TAU_BD, SIGMA)).transmit(send_times(5000),
                                                             np.random.default_rng(1))
    playout = FixedJitterBuffer(d, TAU_BD).run(out)
    too_late = np.sort(out.index[out.delay_ns > TAU_BD + d])
    np.testing.assert_array_equal(playout.dropped, too_late)


def test_paper_backward_channel_is_the_constant_delay():
    playout = BackwardChannel.paper(TAU_BD).deliver(send_times(500), np.random.default_rng(0))
    assert np.all(playout.delay_ns == TAU_BD) and playout.drop_rate == 0


def test_duplicates_are_dropped_not_played_twice():
    out = ForwardChannel(ConstantDelay(TAU_BD), duplication=Duplication(0.3)).transmit(
        send_times(1000), np.random.default_rng(2))
    playout = FixedJitterBuffer(0, TAU_BD).run(out)
    np.testing.assert_array_equal(playout.index, np.arange(1000))
    assert playout.stats.duplicates == out.n_duplicates > 0
    assert playout.drop_rate == 0


def test_streaming_interface_matches_offline_run():
    out = ForwardChannel(NormalDelay(TAU_BD, SIGMA)).transmit(send_times(800),
                                                             np.random.default_rng(3))
    buffer = FixedJitterBuffer(10 * MS, TAU_BD)
    played = []
    arrivals = list(zip(out.index.tolist(), out.send_ns.tolist(), out.arrive_ns.tolist(),
                        strict=True))
    k = 0
    for tick in range(1200):
        now = tick * TICK
        while k < len(arrivals) and arrivals[k][2] <= now:
            seq, send, arrive = arrivals[k]
            played.extend(buffer.pop(arrive))
            buffer.push(seq, send, arrive, payload=f"state {seq}")
            k += 1
        played.extend(buffer.pop(now))
    offline = FixedJitterBuffer(10 * MS, TAU_BD).run(out)
    np.testing.assert_array_equal([p.seq for p in played], offline.index)
    assert all(p.payload == f"state {p.seq}" for p in played)


def test_adaptive_buffer_follows_the_jitter_percentile():
    percentile = 95.0
    buffer = AdaptiveJitterBuffer(TAU_BD, percentile=percentile, window=500)
    out = ForwardChannel(NormalDelay(TAU_BD, SIGMA)).transmit(send_times(20_000),
                                                             np.random.default_rng(5))
    playout = buffer.run(out)
    expected_length = norm.ppf(percentile / 100) * SIGMA
    assert abs(buffer.current_length_ns() - expected_length) < 0.2 * expected_length
    assert buffer.current_delay_ns() == TAU_BD + buffer.current_length_ns()
    # it drops about 1 - percentile of the packets
    assert abs(playout.drop_rate - (1 - percentile / 100)) < 0.02
    assert np.all(np.diff(playout.play_ns) >= 0) and np.all(np.diff(playout.send_ns) > 0)


def test_adaptive_buffer_grows_when_the_jitter_grows():
    n = 6000
    send = send_times(n)
    rng = np.random.default_rng(6)
    calm = NormalDelay(TAU_BD, 2 * MS).sample(n // 2, rng)
    stormy = NormalDelay(TAU_BD, 20 * MS).sample(n // 2, rng)
    delays = np.concatenate([calm, stormy])
    buffer = AdaptiveJitterBuffer(TAU_BD, percentile=90, window=300)
    lengths = []
    order = np.argsort(send + delays, kind="stable")
    for k in order:
        for _ in buffer.pop(int(send[k] + delays[k])):
            pass
        buffer.push(int(k), int(send[k]), int(send[k] + delays[k]))
        lengths.append((int(k), buffer.current_length_ns()))
    calm_len = np.median([length for k, length in lengths if 1000 < k < n // 2])
    storm_len = np.median([length for k, length in lengths if k > n // 2 + 1000])
    assert storm_len > 5 * calm_len
    assert abs(storm_len - norm.ppf(0.9) * 20 * MS) < 0.25 * norm.ppf(0.9) * 20 * MS


def test_adaptive_buffer_drops_less_than_a_short_fixed_one_under_correlated_jitter():
    out = ForwardChannel(CorrelatedNormalDelay(TAU_BD, SIGMA, 0.95)).transmit(
        send_times(20_000), np.random.default_rng(7))
    adaptive = AdaptiveJitterBuffer(TAU_BD, percentile=95, window=200)
    adaptive_playout = adaptive.run(out)
    fixed = FixedJitterBuffer(5 * MS, TAU_BD).run(out)
    assert adaptive_playout.drop_rate < fixed.drop_rate


def test_adaptive_bounds_and_initial_length():
    buffer = AdaptiveJitterBuffer(TAU_BD, min_length_ns=3 * MS, max_length_ns=4 * MS,
                                  initial_length_ns=3 * MS, min_samples=5)
    assert buffer.current_length_ns() == 3 * MS
    for k in range(5):
        buffer.push(k, k * TICK, k * TICK + TAU_BD + 50 * MS)  # very late
    assert buffer.current_length_ns() == 4 * MS                  # capped at max
    with pytest.raises(ConfigError):
        AdaptiveJitterBuffer(TAU_BD, percentile=0)
    with pytest.raises(ConfigError):
        AdaptiveJitterBuffer(TAU_BD, min_length_ns=5, max_length_ns=1)
    with pytest.raises(ConfigError):
        FixedJitterBuffer(-1, TAU_BD)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("length_ms", [0, 7, 25])
def test_the_fixed_buffers_vectorised_run_is_the_packet_by_packet_one(seed, length_ms):
    from teleoplog.net.jitter_buffer import JitterBuffer

    rng = np.random.default_rng(seed)
    delay = (NormalDelay(TAU_BD, SIGMA) if seed % 2
             else CorrelatedNormalDelay(TAU_BD, 3 * SIGMA, 0.9))
    channel = ForwardChannel(delay, duplication=Duplication(0.1 * (seed % 3)))
    deliveries = channel.transmit(send_times(400), rng)
    fast = FixedJitterBuffer(length_ms * MS, TAU_BD)
    slow = FixedJitterBuffer(length_ms * MS, TAU_BD)
    vectorised, reference = fast.run(deliveries), JitterBuffer.run(slow, deliveries)
    for name in ("index", "send_ns", "arrive_ns", "play_ns", "dropped"):
        assert np.array_equal(getattr(vectorised, name), getattr(reference, name)), name
    assert vectorised.stats == reference.stats
    assert fast.stats() == slow.stats() and fast._last_play_ns == slow._last_play_ns
    assert len(vectorised.index) > 0 and (len(vectorised.dropped) > 0 or length_ms == 25)
