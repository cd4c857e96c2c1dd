"""The NTP error model of the robot's clock."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import ClockError

MS = 1_000_000


def test_perfect_clock_reads_true_time():
    t = np.array([0, 5, 10**12])
    np.testing.assert_array_equal(ClockError().read(t), t)


def test_offset_and_drift():
    clock = ClockError(offset_ns=-2 * MS, drift_ppm=100.0, epoch_ns=10**9)
    t = np.array([10**9, 11 * 10**9])
    np.testing.assert_array_equal(clock.read(t) - t, [-2 * MS, -2 * MS + 100_000 * 10])


def test_parse_and_round_trip():
    clock = ClockError.parse("offset=-0.5ms,drift_ppm=20,noise=50us")
    assert clock == ClockError(-500_000, 20.0, 50_000)
    assert ClockError.parse(clock.to_dict()) == clock
    assert ClockError.parse(None) == ClockError()


@pytest.mark.parametrize("spec", ["offset=abc", "noise=-1ms", "skew=3", "sundial:offset=1",
                                  "drift_ppm=2e6"])
def test_bad_clock_specs(spec):
    with pytest.raises(ConfigError):
        ClockError.parse(spec)
