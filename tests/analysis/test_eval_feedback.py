"""Table S2 replays and the delay sweep's configuration."""

from __future__ import annotations

import pytest

from teleoplog.analysis.feedback import parse_sweep, sweep_config
from teleoplog.errors import ConfigError
from teleoplog.net.config import parse_delay_model
from teleoplog.replay.config import ReplayConfig


def test_sweep_ranges_are_inclusive():
    values = parse_sweep("0.2:4.0:0.2")
    assert len(values) == 20 and values[0] == 0.2 and values[-1] == 4.0
    assert parse_sweep("0.5, 1.5") == (0.5, 1.5)


@pytest.mark.parametrize("bad", ["", "1:0:0.1", "0:1:0", "a:b:c", "1:2", "-1", "0:1e6:0.001"])
def test_bad_sweeps_are_config_errors(bad):
    with pytest.raises(ConfigError):
        parse_sweep(bad)


def test_sweep_delays_are_the_papers_model():
    """Round trip R: forward R/2 + N(0, 2/15 R/2) (S6), backward R/2 (S9)."""
    config = sweep_config(ReplayConfig(ik=False, seed=3), 1.2)
    assert config.backward_delay_s == pytest.approx(0.6)
    assert not config.ik and config.seed == 3
    model = parse_delay_model(config.forward_delay)
    assert model.nominal_ns == 600_000_000
    assert model.std_ns == pytest.approx(2 / 15 * 600e6)
