"""Trace-driven delays: CSV layouts, units, cycling or erroring when exhausted; traces by
sequence number (losses, duplicates, short traces, traces of another stream)."""

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.log import LogWriter
from teleoplog.log import topics as tp
from teleoplog.net import ForwardChannel, TraceDelay, parse_delay_model
from teleoplog.net.trace import TraceWarning, read_trace_csv

RNG = np.random.default_rng(0)


def write(tmp_path, text, name="trace.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_plain_column_in_seconds_is_replayed_packet_by_packet(tmp_path):
    path = write(tmp_path, "# delays of a link\n0.1\n0.25\n0.05\n")
    model = parse_delay_model(f"trace:file={path}")
    np.testing.assert_array_equal(model.sample(3, RNG), [100_000_000, 250_000_000, 50_000_000])
    with pytest.warns(TraceWarning, match="3 delays for 7 packets: packets 3-6 reuse"):
        again = model.sample(7, RNG)
    np.testing.assert_array_equal(again[3:], [100_000_000, 250_000_000, 50_000_000,
                                              100_000_000])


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
                                  "trace:file=x.csv,exhausted=loop",
                                  "trace:file=x.csv,first_seq=-1",
                                  "trace:file=s.csv,exhausted=cycle"])
def test_bad_trace_specs(tmp_path, spec):
    write(tmp_path, "0.1\n", "x.csv")
    write(tmp_path, "seq,delay\n0,0.1\n", "s.csv")
    with pytest.raises(ConfigError):
        parse_delay_model(spec.replace("x.csv", str(tmp_path / "x.csv"))
                          .replace("s.csv", str(tmp_path / "s.csv")))


def test_trace_spec_round_trip(tmp_path):
    path = write(tmp_path, "1\n2\n3\n")
    model = TraceDelay.from_csv(path, unit="ms", exhausted="error")
    again = parse_delay_model(model.to_spec())
    np.testing.assert_array_equal(again.delays_ns, model.delays_ns)
    assert again.exhausted == "error"
    assert model.nominal_ns == 2_000_000


SEND = np.arange(8, dtype=np.int64) * 10_000_000


def by_seq(seq, delays_ms, **options):
    return TraceDelay(np.asarray(delays_ms, dtype=np.int64) * 1_000_000, seq=np.asarray(seq),
                      **options)


def arrivals(deliveries):
    return sorted(zip(deliveries.index.tolist(), (deliveries.delay_ns // 1_000_000).tolist(),
                      strict=True))


def test_trace_by_sequence_number_replays_losses_and_duplicates():
    # recorded in receive order: seq 2 and 5 lost, seq 3 arrived twice (3 ms, then 9 ms)
    trace = by_seq([0, 1, 3, 4, 3, 6, 7], [10, 11, 3, 14, 9, 16, 17])
    out = ForwardChannel(trace).transmit(SEND, RNG)
    assert arrivals(out) == [(0, 10), (1, 11), (3, 3), (3, 9), (4, 14), (6, 16), (7, 17)]
    np.testing.assert_array_equal(out.lost, [2, 5])
    assert out.n_duplicates == 1 and out.duplicate[out.index == 3].tolist().count(True) == 1
    assert out.delay_ns[(out.index == 3) & ~out.duplicate] == 3_000_000  # the first arrival


def test_synthetic_loss_and_duplication_act_on_top_of_a_trace():
    trace = by_seq([0, 1, 3, 4, 3, 6, 7], [10, 11, 3, 14, 9, 16, 17])
    out = ForwardChannel.from_specs(trace, "bernoulli:p=0.5", "duplicate:p=1,gap=1ms").transmit(
        SEND, np.random.default_rng(3))
    lost = set(out.lost.tolist())
    assert {2, 5} < lost
    assert set(out.index.tolist()) == set(range(8)) - lost
    if 3 not in lost:   # a recorded copy and a synthetic one
        assert out.index.tolist().count(3) == 3
    assert all(out.index.tolist().count(k) == 2 for k in set(range(8)) - lost - {3})


def test_short_trace_by_sequence_number_loses_the_rest_with_a_warning():
    trace = by_seq([1, 2, 3], [5, 6, 7])
    with pytest.warns(TraceWarning, match="packets 0, 4-7 .5 of 8. have no record and are lost"):
        out = ForwardChannel(trace).transmit(SEND, RNG)
    np.testing.assert_array_equal(out.lost, [0, 4, 5, 6, 7])
    with pytest.raises(ConfigError, match="no record of packets 0, 4-7 of 8"):
        by_seq([1, 2, 3], [5, 6, 7], exhausted="error").sample(8, RNG)


def test_trace_of_another_stream_is_refused_by_sequence_numbers():
    with pytest.raises(ConfigError, match="seq 5-12 but the replayed stream has 8 .seq 0-7.: "
                                          "it is the trace of another stream"):
        by_seq(np.arange(5, 13), np.ones(8)).sample(8, RNG)
    # a stream numbered from 100: first_seq says so
    shifted = by_seq(np.arange(100, 108), np.arange(8), first_seq=100)
    assert list(shifted.sample(8, RNG) // 1_000_000) == list(range(8))


def test_check_stream_compares_the_recorded_values():
    values = np.column_stack([np.arange(8.0), np.zeros(8)])
    trace = TraceDelay(np.ones(3, np.int64), seq=np.array([0, 2, 5]),
                       values=values[[0, 2, 5]][:, [1, 0]], names=("b", "a"))
    trace.check_stream(values, ("a", "b"))                  # the same stream, other order
    trace.check_stream(values[:, :1] + 1, ("c",))           # nothing in common: no check
    changed = values.copy()
    changed[2, 0] += 1e-6
    with pytest.raises(ConfigError, match="another stream: its packet seq 2 carries a = 2"):
        trace.check_stream(changed, ("a", "b"))


def test_csv_with_a_seq_column_is_a_trace_by_sequence_number(tmp_path):
    path = write(tmp_path, "seq,delay_ms\n0,1\n1,2\n3,4\n")
    trace = TraceDelay.from_csv(path)
    assert trace.by_sequence and trace.exhausted == "lost"
    out = ForwardChannel(trace).transmit(SEND[:4], RNG)
    assert arrivals(out) == [(0, 1), (1, 2), (3, 4)] and out.lost.tolist() == [2]
    plain = TraceDelay.from_csv(write(tmp_path, "delay_ms\n1\n2\n", "plain.csv"),
                                exhausted="lost")
    with pytest.warns(TraceWarning, match="packets 2-3 are lost"):
        out = ForwardChannel(plain).transmit(SEND[:4], RNG)
    assert out.lost.tolist() == [2, 3]


def test_log_trace_from_a_recorded_log_and_its_spec(tmp_path):
    path = tmp_path / "robot.mcap"
    with LogWriter(path) as writer:
        for seq, delay in ((0, 30), (2, 10), (1, 50), (3, 20)):
            send = 1_000_000_000 + seq * 10_000_000
            writer.write_packet(tp.RECEIVED_PACKETS, seq, send, send + delay * 1_000_000,
                                ("x",), [float(seq)])
    trace = parse_delay_model(f"trace:log={path}")
    assert trace.by_sequence and trace.names == ("x",)
    assert list(trace.sample(4, RNG) // 1_000_000) == [30, 50, 10, 20]
    again = parse_delay_model(TraceDelay.from_log(path, first_seq=0, exhausted="error").to_spec())
    assert again.exhausted == "error" and list(again.seq) == list(trace.seq)


@pytest.mark.parametrize("rows, message", [
    ("seq,delay_ms\n0,5\n1,-x\n", "row 3: '-x' is not a number"),
    ("seq,delay_ms\n0,5\n0.5,3\n", "row 3: '0.5' is not a sequence number"),
    ("seq,delay_ms\n0,5\n-1,3\n", "row 3: '-1' is not a sequence number"),
    ("0.1\n0.2\nabc\n", "row 3: 'abc' is not a number"),
])
def test_a_bad_csv_cell_is_named_with_its_row(tmp_path, rows, message):
    path = tmp_path / "trace.csv"
    path.write_text(rows)
    with pytest.raises(ConfigError, match=message):
        read_trace_csv(path)
