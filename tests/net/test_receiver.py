"""The robot-side receiver: tau_f (S8), re-ordering by time stamp, per-tick hand-over, counts."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import (
    BernoulliLoss,
    ClockError,
    ConstantDelay,
    Duplication,
    ForwardChannel,
    PaperDelay,
    Receiver,
)

MS = 1_000_000
TICK = 10 * MS
NAMES = ("a", "b")


def values_for(seq):
    return np.array([float(seq), -float(seq)])


def push(receiver, seq, send, arrive):
    receiver.push(seq, send, arrive, values_for(seq))


def test_poll_hands_over_what_arrived_sorted_by_send_stamp():
    rx = Receiver(NAMES)
    push(rx, 2, 20 * MS, 25 * MS)
    push(rx, 0, 0, 28 * MS)
    push(rx, 1, 10 * MS, 22 * MS)
    push(rx, 3, 30 * MS, 45 * MS)
    first = rx.poll(30 * MS)
    np.testing.assert_array_equal(first.seq, [0, 1, 2])
    np.testing.assert_array_equal(first.tau_f_ns, [28 * MS, 12 * MS, 5 * MS])
    np.testing.assert_array_equal(first.values[:, 0], [0, 1, 2])
    assert first.latest.seq == 2 and first.latest.tau_f_ns == 5 * MS
    assert not first.late.any()
    assert len(rx.poll(40 * MS)) == 0
    assert rx.poll(40 * MS).latest.seq == 2  # still the latest when nothing new came
    third = rx.poll(50 * MS)
    np.testing.assert_array_equal(third.seq, [3])
    stats = rx.stats()
    assert stats.reordered == 1  # arrivals: 1, 2, then 0
    assert stats.late == 0 and stats.lost == 0 and stats.pending == 0


def test_late_packets_are_returned_flagged_but_never_become_the_latest():
    rx = Receiver(NAMES)
    push(rx, 1, 10 * MS, 15 * MS)
    push(rx, 0, 0, 35 * MS)  # arrives after packet 1 was handed over
    assert rx.poll(20 * MS).latest.seq == 1
    later = rx.poll(40 * MS)
    np.testing.assert_array_equal(later.seq, [0])
    assert later.late.tolist() == [True]
    assert later.latest.seq == 1
    assert rx.stats().late == 1 and rx.stats().reordered == 1


def test_duplicates_are_counted_and_dropped():
    rx = Receiver(NAMES)
    push(rx, 0, 0, 5 * MS)
    push(rx, 0, 0, 6 * MS)
    push(rx, 1, 10 * MS, 15 * MS)
    push(rx, 1, 10 * MS, 25 * MS)
    assert rx.poll(20 * MS).seq.tolist() == [0, 1]
    assert len(rx.poll(30 * MS)) == 0
    s = rx.stats()
    assert (s.received, s.unique, s.duplicates) == (4, 2, 2)


def test_losses_counted_from_sequence_gaps_and_filled_by_late_arrivals():
    rx = Receiver(NAMES)
    for seq, arrive in [(0, 1), (3, 2), (5, 3), (2, 20)]:
        push(rx, seq, seq * TICK, arrive * MS)
    rx.poll(10 * MS)
    assert rx.stats().lost == 3  # 1, 2, 4 missing so far
    rx.poll(30 * MS)
    assert rx.stats().lost == 2
    assert rx.stats().loss_rate == pytest.approx(2 / 6)


def test_first_seq_none_counts_from_the_first_seen():
    rx = Receiver(NAMES, first_seq=None)
    push(rx, 10, 0, 1)
    push(rx, 12, 0, 2)
    rx.poll(5)
    assert rx.stats().lost == 1
    rx0 = Receiver(NAMES)
    push(rx0, 10, 0, 1)
    rx0.poll(5)
    assert rx0.stats().lost == 10


def test_fed_from_a_channel_every_tick_counts_match_the_channel():
    n = 3000
    send = np.arange(n, dtype=np.int64) * TICK
    values = np.column_stack([np.arange(n), np.arange(n) * 2.0])
    channel = ForwardChannel(PaperDelay(250 * MS), BernoulliLoss(0.05), Duplication(0.02))
    out = channel.transmit(send, np.random.default_rng(3))
    rx = Receiver(NAMES)
    rx.feed(out, values)
    seen = []
    previous_latest = -1
    for tick in range(n + 200):
        obs = rx.poll(tick * TICK)
        assert np.all(np.diff(obs.send_ns) > 0)               # sorted by time stamp
        np.testing.assert_array_equal(obs.values[:, 0], obs.seq)  # values travel with them
        np.testing.assert_array_equal(obs.tau_f_ns, obs.arrive_ns - obs.send_ns)  # S8
        assert np.all(obs.arrive_ns <= tick * TICK)
        if obs.latest is not None:
            assert obs.latest.send_ns >= previous_latest          # never goes back
            previous_latest = obs.latest.send_ns
        seen.extend(obs.seq.tolist())
    stats = rx.stats()
    assert sorted(seen) == sorted(set(out.index.tolist()))
    assert stats.duplicates == out.n_duplicates
    assert stats.unique == n - out.n_lost
    last_received = int(out.index.max())
    assert stats.lost == int(np.count_nonzero(out.lost < last_received))
    assert stats.late > 0 and stats.reordered > 0


def test_clock_offset_shifts_measured_tau_f():
    offset = 3 * MS
    rx = Receiver(NAMES, ClockError(offset_ns=offset))
    send = np.arange(10, dtype=np.int64) * TICK
    rx.push_many(np.arange(10), send, send + 100 * MS, np.zeros((10, 2)))
    obs = rx.poll(10**10)
    np.testing.assert_array_equal(obs.tau_f_ns, 100 * MS + offset)
    np.testing.assert_array_equal(obs.arrive_ns - obs.send_ns, 100 * MS)  # true delay


def test_clock_drift_makes_measured_tau_f_grow_linearly():
    drift_ppm = 50.0
    rx = Receiver(NAMES, ClockError(drift_ppm=drift_ppm))
    n = 6000  # one minute at 100 Hz
    send = np.arange(n, dtype=np.int64) * TICK
    rx.push_many(np.arange(n), send, send + 100 * MS, np.zeros((n, 2)))
    obs = rx.poll(10**12)
    error = obs.tau_f_ns - 100 * MS
    slope = np.polyfit(obs.arrive_ns.astype(float), error.astype(float), 1)[0]
    assert slope == pytest.approx(drift_ppm * 1e-6, rel=1e-3)
    assert error[-1] > error[0]


def test_clock_noise_is_seeded():
    clock = ClockError(noise_std_ns=200_000)
    taus = []
    for seed in (1, 1, 2):
        rx = Receiver(NAMES, clock, np.random.default_rng(seed))
        send = np.arange(500, dtype=np.int64) * TICK
        rx.push_many(np.arange(500), send, send + 50 * MS, np.zeros((500, 2)))
        taus.append(rx.poll(10**12).tau_f_ns)
    np.testing.assert_array_equal(taus[0], taus[1])
    assert not np.array_equal(taus[0], taus[2])
    assert abs((taus[0] - 50 * MS).std() - 200_000) < 0.1 * 200_000
    with pytest.raises(ConfigError):
        Receiver(NAMES, clock)


def test_receiver_rejects_wrong_widths():
    rx = Receiver(NAMES)
    with pytest.raises(ConfigError):
        rx.push(0, 0, 0, np.zeros(3))


def test_constant_delay_gives_one_packet_a_tick():
    send = np.arange(100, dtype=np.int64) * TICK
    out = ForwardChannel(ConstantDelay(75 * MS)).transmit(send, np.random.default_rng(0))
    rx = Receiver(NAMES)
    rx.feed(out, np.zeros((100, 2)))
    sizes = [len(rx.poll(t * TICK)) for t in range(8, 100)]
    assert set(sizes) == {1}


def test_handed_over_values_are_the_receivers_own_read_only_copy():
    rx = Receiver(NAMES)
    values = np.array([[1.0, 2.0], [3.0, 4.0]])
    rx.push_many(np.array([0, 1]), np.array([0, TICK]), np.array([5 * MS, 15 * MS]), values)
    values[:] = -1.0  # the sender reuses its buffer
    handed = rx.poll_list(20 * MS)
    np.testing.assert_array_equal([o.values for o in handed], [[1.0, 2.0], [3.0, 4.0]])
    with pytest.raises(ValueError):
        handed[0].values[0] = 9.0
