"""Spec strings and dicts: parsing, units, round trips and one-line errors."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import (
    ConstantDelay,
    CorrelatedNormalDelay,
    NormalDelay,
    PaperDelay,
    ParetoDelay,
    ParetoNormalDelay,
    UniformDelay,
    parse_delay_model,
)
from teleoplog.net.spec import parse_duration_ns, parse_probability

MS = 1_000_000


@pytest.mark.parametrize(("text", "ns"), [
    ("0.75", 750 * MS), ("750ms", 750 * MS), ("750 ms", 750 * MS), ("1.5s", 1_500 * MS),
    ("20us", 20_000), ("5ns", 5), ("1e-3", MS), (0.1, 100 * MS), (2, 2_000 * MS),
])
def test_durations(text, ns):
    assert parse_duration_ns(text, "x") == ns


@pytest.mark.parametrize("text", ["-1", "abc", "nan", "inf", "1 parsec", "", "ms"])
def test_bad_durations(text):
    with pytest.raises(ConfigError):
        parse_duration_ns(text, "x")


def test_probabilities():
    assert parse_probability("1%", "p") == pytest.approx(0.01)
    assert parse_probability("0.25", "p") == 0.25
    with pytest.raises(ConfigError):
        parse_probability("101%", "p")


@pytest.mark.parametrize(("spec", "expected"), [
    ("paper:tau_fd=0.75", PaperDelay(750 * MS)),
    ("normal:mean=0.75,std=0.1", NormalDelay(750 * MS, 100 * MS)),
    ("gaussian: mean = 750ms , std=100ms", NormalDelay(750 * MS, 100 * MS)),
    ("constant:delay=100ms", ConstantDelay(100 * MS)),
    ("uniform:low=0.1,high=0.2", UniformDelay(100 * MS, 200 * MS)),
    ("pareto:mean=0.1,jitter=0.02", ParetoDelay(100 * MS, 20 * MS)),
    ("pareto-normal:mean=0.1,jitter=0.02", ParetoNormalDelay(100 * MS, 20 * MS)),
    ("paretonormal:mean=0.1,jitter=0.02", ParetoNormalDelay(100 * MS, 20 * MS)),
    ("ar1:mean=0.1,std=0.01,rho=0.9", CorrelatedNormalDelay(100 * MS, 10 * MS, 0.9)),
    ({"kind": "normal", "mean": 0.75, "std": 0.1}, NormalDelay(750 * MS, 100 * MS)),
    ({"kind": "Paper", "tau_fd": "250ms"}, PaperDelay(250 * MS)),
    ("constant:0.3", ConstantDelay(300 * MS)),            # the main parameter, bare
    ("paper:750ms", PaperDelay(750 * MS)),
])
def test_delay_specs(spec, expected):
    assert parse_delay_model(spec) == expected


@pytest.mark.parametrize("model", [
    PaperDelay(123_456_789), NormalDelay(750 * MS, 100 * MS), ConstantDelay(1),
    UniformDelay(3, 4), ParetoDelay(100 * MS, 20 * MS), ParetoNormalDelay(7, 3),
    CorrelatedNormalDelay(100 * MS, 10 * MS, 0.123456789),
])
def test_spec_round_trip(model):
    assert parse_delay_model(model.to_spec()) == model
    assert parse_delay_model(model.to_dict()) == model


@pytest.mark.parametrize("spec", [
    "normal:mean=-0.1,std=0.1",        # negative delay
    "paper:tau_fd=-1",
    "constant:delay=-5ms",
    "warp-drive:mean=1",               # unknown kind
    "normal:mean=abc,std=0.1",         # bad number
    "normal:mean=0.1",                 # missing parameter
    "normal:mean=0.1,std=0.1,rho=3",   # unknown parameter
    "normal:mean=0.1,mean=0.2,std=1",  # repeated
    "normal:mean",                     # not key=value
    "uniform:low=0.2,high=0.1",
    "uniform:mean=0.1,jitter=0.2",     # would go negative
    "uniform:low=0.1,high=0.2,mean=0.1,jitter=0.01",
    "ar1:mean=0.1,std=0.01,rho=1",
    "normal:0.3",                      # no bare parameter for this kind
    "constant:0.3,delay=0.4",          # both bare and named
    "constant:0.3,0.4",
    "", ":mean=1", {"mean": 1}, 42,
])
def test_invalid_specs_raise_one_line_config_errors(spec):
    with pytest.raises(ConfigError) as info:
        parse_delay_model(spec)
    message = str(info.value)
    assert message and "\n" not in message


def test_unknown_kind_lists_the_known_ones():
    with pytest.raises(ConfigError, match="pareto-normal"):
        parse_delay_model("warp:x=1")


def test_a_model_object_passes_through():
    model = NormalDelay(1, 1)
    assert parse_delay_model(model) is model
    small = parse_delay_model("normal:mean=1ns,std=1ns")
    assert small.sample(3, np.random.default_rng(0)).size == 3
