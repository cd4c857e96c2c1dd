"""Rates: 100 Hz reception, 50 Hz to the controller (Appendix III-A), other ratios."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import CONTROLLER_RATE_HZ, RECEIVE_RATE_HZ, RateDivider
from teleoplog.net.schedule import tick_times_ns


def test_paper_rates_send_every_other_tick():
    divider = RateDivider(RECEIVE_RATE_HZ, CONTROLLER_RATE_HZ)
    mask = divider.due_mask(10)
    assert mask.tolist() == [True, False] * 5
    assert [divider.is_due(k) for k in range(10)] == mask.tolist()


@pytest.mark.parametrize(("fast", "slow"), [(100, 30), (100, 100), (240, 100), (100, 7)])
def test_any_ratio_spreads_the_due_ticks(fast, slow):
    divider = RateDivider(fast, slow)
    n = fast * 10
    mask = divider.due_mask(n)
    assert mask.sum() == slow * 10
    gaps = np.diff(np.flatnonzero(mask))
    assert gaps.max() - gaps.min() <= 1
    assert [divider.is_due(k) for k in range(n)] == mask.tolist()


def test_impossible_rates():
    with pytest.raises(ConfigError):
        RateDivider(50, 100)
    with pytest.raises(ConfigError):
        RateDivider(100, 0)


def test_tick_times():
    times = tick_times_ns(5, 4, 100)
    np.testing.assert_array_equal(times, [5, 10_000_005, 20_000_005, 30_000_005])
