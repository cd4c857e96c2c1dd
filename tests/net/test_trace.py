"""Trace-driven delays: CSV layouts, units, cycling or erroring when exhausted."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.net import ForwardChannel, TraceDelay, parse_delay_model

RNG = np.random.default_rng(0)


def write(tmp_path, text, name="trace.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_plain_column_in_seconds_is_replayed_packet_by_packet(tmp_path):
    path = write(tmp_path, "# delays of a link\n0.1\n0.25\n0.05\n")
    model = parse_delay_model(f"trace:file={path}")
    np.testing.assert_array_equal(model.sample(3, RNG), [100_000_000, 250_000_000, 50_000_000])
    np.testing.assert_array_equal(model.sample(7, RNG)[3:], [100_000_000, 250_000_000,
                                                             50_000_000, 100_000_000])


def test_unit_option_and_header_units(tmp_path):
    ns = write(tmp_path, "5\n7\n", "ns.csv")
    assert list(parse_delay_model(f"trace:file={ns},unit=ns").sample(2, RNG)) == [5, 7]
    ms = write(tmp_path, "seq,delay_ms\n0,1.5\n1,2\n", "ms.csv")
    assert list(TraceDelay.from_csv(ms).sample(2, RNG)) == [1_500_000, 2_000_000]


def test_send_receive_columns(tmp_path):
    path = write(tmp_path, "seq,send_ns,receive_ns\n0,100,350\n1,200,260\n")
    assert list(TraceDelay.from_csv(path).sample(2, RNG)) == [250, 60]


def test_exhausted_error(tmp_path):
    path = write(tmp_path, "0.1\n0.2\n")
    model = parse_delay_model(f"trace:file={path},exhausted=error")
    assert model.sample(2, RNG).size == 2
    with pytest.raises(ConfigError, match="exhausted=cycle"):
        model.sample(3, RNG)


def test_trace_in_a_channel_with_reordering(tmp_path):
    path = write(tmp_path, "0.05\n0.001\n")
    send = np.array([0, 10_000_000], dtype=np.int64)
    out = ForwardChannel(TraceDelay.from_csv(path)).transmit(send, RNG)
    np.testing.assert_array_equal(out.index, [1, 0])  # packet 1 overtakes packet 0


@pytest.mark.parametrize("text", ["", "0.1\n-0.2\n", "0.1\nabc\n", "a,b\n1,2\n", "nan\n"])
def test_bad_trace_files(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError):
        TraceDelay.from_csv(path)


@pytest.mark.parametrize("spec", ["trace", "trace:file=a.csv,log=b.mcap",
                                  "trace:file=/nonexistent.csv", "trace:file=x.csv,unit=furlong",
                                  "trace:file=x.csv,exhausted=loop"])
def test_bad_trace_specs(tmp_path, spec):
    write(tmp_path, "0.1\n", "x.csv")
    with pytest.raises(ConfigError):
        parse_delay_model(spec.replace("x.csv", str(tmp_path / "x.csv")))


def test_trace_spec_round_trip(tmp_path):
    path = write(tmp_path, "1\n2\n3\n")
    model = TraceDelay.from_csv(path, unit="ms", exhausted="error")
    again = parse_delay_model(model.to_spec())
    np.testing.assert_array_equal(again.delays_ns, model.delays_ns)
    assert again.exhausted == "error"
    assert model.nominal_ns == 2_000_000
