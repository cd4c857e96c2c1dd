"""ForwardChannel: composition, reordering, loss and duplicates, determinism."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import (
    BernoulliLoss,
    ConstantDelay,
    Duplication,
    ForwardChannel,
    GilbertElliottLoss,
    NormalDelay,
    PaperDelay,
)

MS = 1_000_000
TICK = 10 * MS


def stream(n):
    return 1_000 * MS + np.arange(n, dtype=np.int64) * TICK


def test_ideal_channel_delivers_everything_in_order():
    send = stream(100)
    out = ForwardChannel.ideal().transmit(send, np.random.default_rng(0))
    np.testing.assert_array_equal(out.index, np.arange(100))
    np.testing.assert_array_equal(out.arrive_ns, send)
    assert out.n_lost == 0 and out.n_duplicates == 0 and out.n_reordered == 0


def test_deliveries_are_in_arrival_order_and_reordering_emerges():
    send = stream(5000)
    out = ForwardChannel(PaperDelay(750 * MS)).transmit(send, np.random.default_rng(1))
    assert np.all(np.diff(out.arrive_ns) >= 0)
    np.testing.assert_array_equal(out.send_ns, send[out.index])
    # sigma = 100 ms >> 10 ms between packets: many arrive before packets sent earlier
    assert out.n_reordered > 0.5 * len(out)
    np.testing.assert_array_equal(np.sort(out.index), np.arange(5000))


def test_constant_delay_never_reorders():
    out = ForwardChannel(ConstantDelay(80 * MS)).transmit(stream(1000), np.random.default_rng(0))
    assert out.n_reordered == 0
    assert np.all(out.delay_ns == 80 * MS)


def test_lost_packets_are_absent_and_duplicates_repeated():
    channel = ForwardChannel(NormalDelay(50 * MS, 5 * MS), BernoulliLoss(0.1),
                             Duplication(0.05, gap_ns=1 * MS))
    n = 50_000
    out = channel.transmit(stream(n), np.random.default_rng(2))
    assert len(out) == n - out.n_lost + out.n_duplicates
    assert abs(out.n_lost / n - 0.1) < 0.01
    assert abs(out.n_duplicates / (n - out.n_lost) - 0.05) < 0.005
    assert not np.isin(out.lost, out.index).any()
    copies = out.index[out.duplicate]
    originals = {int(i): int(a) for i, a, d in zip(out.index, out.arrive_ns, out.duplicate,
                                                    strict=True) if not d}
    for i, a in zip(copies, out.arrive_ns[out.duplicate], strict=True):
        assert a == originals[int(i)] + 1 * MS  # the copy comes `gap` after the original
    counts = np.bincount(out.index, minlength=n)
    assert counts.max() == 2


def test_same_seed_same_deliveries_different_seed_differs():
    channel = ForwardChannel.from_specs("paper:tau_fd=0.25", "ge:p=0.02,r=0.3", "1%")
    a = channel.transmit(stream(2000), np.random.default_rng(5))
    b = channel.transmit(stream(2000), np.random.default_rng(5))
    c = channel.transmit(stream(2000), np.random.default_rng(6))
    for field in ("index", "send_ns", "arrive_ns", "duplicate", "lost"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert not np.array_equal(a.arrive_ns, c.arrive_ns)


def test_delays_do_not_depend_on_the_loss_model():
    """Independent streams: adding loss removes packets but leaves the others' delays."""
    send = stream(3000)
    clean = ForwardChannel(PaperDelay(100 * MS)).transmit(send, np.random.default_rng(8))
    lossy = ForwardChannel(PaperDelay(100 * MS), GilbertElliottLoss(0.05, 0.2)).transmit(
        send, np.random.default_rng(8))
    delay_clean = dict(zip(clean.index.tolist(), clean.delay_ns.tolist(), strict=True))
    for i, d in zip(lossy.index.tolist(), lossy.delay_ns.tolist(), strict=True):
        assert delay_clean[i] == d
    assert lossy.n_lost > 0


def test_channel_from_dict_and_back():
    config = {"delay": "pareto-normal:mean=100ms,jitter=20ms", "loss": "bernoulli:p=0.01",
              "duplicate": 0.001}
    channel = ForwardChannel.from_dict(config)
    again = ForwardChannel.from_dict(channel.to_dict())
    assert again == channel


@pytest.mark.parametrize("config", [{"loss": "none"}, {"delay": "paper:tau_fd=1", "jitter": 1},
                                    {"delay": "paper:tau_fd=1", "duplicate": "2"}])
def test_bad_channel_configs(config):
    with pytest.raises(ConfigError):
        ForwardChannel.from_dict(config)


def test_transmit_wants_integer_nanoseconds():
    with pytest.raises(ConfigError):
        ForwardChannel.ideal().transmit(np.array([0.5, 1.0]), np.random.default_rng(0))
