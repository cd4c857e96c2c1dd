"""Fuzzing and properties (hypothesis), each target bounded to a few seconds.

Extends what tests/net and tests/promp already check (never-negative delays of built
models, random wire bytes, the blend on smooth signals) with: delay/loss/duplicate specs
parsed from random text, the receiver and the jitter buffer on random arrivals, the
MCAP reader on mutated real logs, the CSV importers on random text, the blend on any
magnitudes, and the recorder's packet template against rosbags.
"""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st

from teleoplog.data.importers.csv_common import read_numeric_csv
from teleoplog.data.importers.xsens import read_xsens_segments
from teleoplog.errors import ConfigError, ImportFormatError, LogFormatError
from teleoplog.log import LogReader
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.packet_template import PacketTemplate
from teleoplog.log.summary import summarize
from teleoplog.net import FixedJitterBuffer, ForwardChannel, Receiver
from teleoplog.net.config import parse_delay_model, parse_loss_model
from teleoplog.net.duplication import Duplication
from teleoplog.predict.blend import PolicyBlend
from teleoplog.timebase import SYNTHETIC_EPOCH_NS
from tests.hardening.fuzzing import FUZZ
from tests.hardening.inputs import TEST_LOG, write_reference_log

MS = 1_000_000


# -- network specs from random text ------------------------------------------------------------
DELAY_KINDS = {  # kind: (required keys, optional keys)
    "paper": (["tau_fd"], []), "normal": (["mean", "std"], []), "gaussian": (["mean", "std"], []),
    "constant": (["delay"], []), "uniform": (["low", "high"], []),
    "pareto": (["mean", "jitter"], []), "pareto-normal": (["mean", "jitter"], []),
    "correlated-normal": (["mean", "std", "rho"], []), "ar1": (["mean", "std", "rho"], []),
}
LOSS_KINDS = {"bernoulli": (["p"], []), "gilbert-elliott": (["p", "r"], ["bad_loss",
                                                                        "good_loss"]),
              "ge": (["loss", "burst"], []), "none": ([], [])}
DUPLICATE_KINDS = {"duplicate": (["p"], ["gap"])}
JUNK = st.sampled_from(["1e400", "-0", "nan", "inf", "0x10", "", " ", "1.5.2", "%", "-1%",
                        "1e-400", "ms", "--1", "\x00", "=", ",", "é"])
NUMBER = st.one_of(
    st.sampled_from(["0", "0.5", "1", "0.01", "0.25", "2", "-0.1", "0.75", "100", "1e-3"]),
    st.floats(-0.2, 1.5).map(lambda v: f"{v:.3f}"),
    st.integers(-5, 2000).map(str),
    st.floats(0, 100).map(lambda v: f"{v:.2f}%"),
)
VALUE = st.one_of(
    st.tuples(NUMBER, st.sampled_from(["", "", "", "s", "ms", "us", "ns"])).map("".join),
    NUMBER, NUMBER, JUNK)


@st.composite
def specs(draw, kinds: dict[str, tuple[list[str], list[str]]]) -> str:
    """Specs of ``kinds`` with plausible, impossible or junk values; now and then a
    missing or unknown key, a bare value, or random text."""
    roll = draw(st.integers(0, 19))
    if roll == 0:
        return draw(st.text(max_size=40))
    kind = draw(st.sampled_from(sorted(kinds)))
    required, optional = kinds[kind]
    if roll == 1 or not required:
        return f"{kind}:{draw(VALUE)}" if draw(st.booleans()) else kind
    keys = list(required) + draw(st.lists(st.sampled_from(optional), unique=True)
                                 if optional else st.just([]))
    if roll == 2:
        keys = keys[1:]  # a missing parameter
    if roll == 3:
        keys.append("zz")  # an unknown one
    return f"{kind}:" + ",".join(f"{k}={draw(VALUE)}" for k in keys)


SPECS = specs(DELAY_KINDS)


@FUZZ
@given(spec=SPECS, seed=st.integers(0, 2**32 - 1), n=st.integers(0, 300))
def test_delay_specs_parse_or_refuse_and_never_give_negative_or_irreproducible_delays(
        spec, seed, n):
    try:
        model = parse_delay_model(spec)
    except ConfigError:
        event("refused")
        return
    event(f"parsed {type(model).__name__}")
    first = model.sample(n, np.random.default_rng(seed))
    again = model.sample(n, np.random.default_rng(seed))
    assert first.dtype == np.int64 and first.shape == (n,)
    assert np.all(first >= 0)
    np.testing.assert_array_equal(first, again)
    assert parse_delay_model(model.to_spec()).sample(n, np.random.default_rng(seed)).tolist() \
        == first.tolist()


@FUZZ
@given(loss=st.one_of(specs(LOSS_KINDS), st.none()),
       duplicate=st.one_of(specs(DUPLICATE_KINDS), NUMBER, st.none()),
       seed=st.integers(0, 2**32 - 1), n=st.integers(0, 300))
def test_loss_and_duplicate_specs_parse_or_refuse_and_keep_every_packet_accounted(
        loss, duplicate, seed, n):
    try:
        channel = ForwardChannel.from_specs("constant:5ms", loss, duplicate)
    except ConfigError:
        event("refused")
        return
    event("parsed")
    send = np.arange(n, dtype=np.int64) * 10 * MS
    out = channel.transmit(send, np.random.default_rng(seed))
    again = channel.transmit(send, np.random.default_rng(seed))
    np.testing.assert_array_equal(out.index, again.index)
    delivered = np.unique(out.index)
    assert out.n_lost + len(delivered) == n
    assert len(out) == len(delivered) + out.n_duplicates
    assert np.all(out.arrive_ns >= out.send_ns) and np.all(np.diff(out.arrive_ns) >= 0)
    assert 0.0 <= parse_loss_model(loss).loss_rate <= 1.0
    assert 0.0 <= Duplication.parse(duplicate).p <= 1.0
    event(f"{out.n_lost} lost" if out.n_lost else "none lost")


# -- the receiver and the jitter buffer on random arrivals --------------------------------------
ARRIVALS = st.lists(st.tuples(st.integers(0, 60), st.integers(0, 400)), min_size=0,
                    max_size=80)
"""(seq, delay in ms) pairs: any order, repeats are duplicates, missing seqs are losses."""


@FUZZ
@given(arrivals=ARRIVALS, ticks=st.lists(st.integers(0, 1000), min_size=1, max_size=20))
def test_receiver_hands_over_each_packet_once_in_stamp_order_and_counts_right(arrivals,
                                                                              ticks):
    receiver = Receiver(("a",), first_seq=None)
    for seq, delay_ms in arrivals:
        receiver.push(seq, seq * 10 * MS, seq * 10 * MS + delay_ms * MS, np.array([seq * 1.0]))
    handed: list[int] = []
    latest_before = None
    for now in sorted(ticks) + [10**6]:
        batch = receiver.poll(now * MS)
        assert np.all(np.diff(batch.send_ns) >= 0)                    # sorted by stamp
        assert np.all(batch.tau_f_ns == batch.receive_ns - batch.send_ns)  # S8
        assert np.all(batch.values[:, 0] == batch.seq)
        if latest_before is not None:
            np.testing.assert_array_equal(batch.late, batch.send_ns < latest_before)
            assert batch.latest.send_ns >= latest_before               # never goes back
        if batch.latest is not None:
            latest_before = batch.latest.send_ns
        handed += batch.seq.tolist()
    unique = {seq for seq, _ in arrivals}
    assert sorted(handed) == sorted(unique)                            # each exactly once
    stats = receiver.stats()
    assert stats.received == len(arrivals)
    assert stats.duplicates == len(arrivals) - len(unique)
    assert stats.pending == 0
    if unique:
        assert stats.lost == max(unique) - min(unique) + 1 - len(unique)


@FUZZ
@given(delays_ms=st.lists(st.integers(0, 300), min_size=0, max_size=120),
       duplicate=st.lists(st.booleans(), max_size=120), length_ms=st.integers(0, 150),
       tau_ms=st.integers(0, 200))
def test_fixed_jitter_buffer_plays_at_a_constant_delay_and_drops_only_the_late(
        delays_ms, duplicate, length_ms, tau_ms):
    n = len(delays_ms)
    send = np.arange(n, dtype=np.int64) * 10 * MS
    arrive = send + np.array(delays_ms, dtype=np.int64) * MS
    copies = [k for k in range(n) if k < len(duplicate) and duplicate[k]]
    index = np.r_[np.arange(n), copies].astype(np.int64)
    arrive_all = np.r_[arrive, arrive[copies] + MS].astype(np.int64)
    order = np.argsort(arrive_all, kind="stable")
    buffer = FixedJitterBuffer(length_ms * MS, tau_ms * MS)
    played = []
    for k in order:
        buffer.push(int(index[k]), int(send[index[k]]), int(arrive_all[k]), None)
        played += buffer.pop(int(arrive_all[k]))
    played += buffer.pop(10**15)
    total = (tau_ms + length_ms) * MS
    assert all(p.play_ns - p.send_ns == total for p in played)                  # S7
    plays = [p.play_ns for p in played]
    assert plays == sorted(plays)
    late = {k for k in range(n) if arrive[k] > send[k] + total}
    assert {p.seq for p in played} == set(range(n)) - late
    stats = buffer.stats()
    assert stats.late_drops == len(late) and stats.duplicates == len(copies)


# -- the MCAP reader on mutated real logs ---------------------------------------------------
@pytest.fixture(scope="module")
def small_log(tmp_path_factory) -> tuple[bytes, dict]:
    columns = LogReader(TEST_LOG).columns("/operator/reference")
    path = write_reference_log(tmp_path_factory.mktemp("fuzz") / "small.mcap",
                               columns.stamps_ns[:120], columns.values[:120],
                               metadata={"demonstration": {"task": "t"}}, chunk_size=2048)
    reader = LogReader(path)
    return path.read_bytes(), {topic: reader.raw(topic) for topic in reader.topics()}


def _read_everything(path: Path) -> tuple[LogReader, list]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reader = LogReader(path)
        summarize(path)
        for topic in reader.topics():
            with contextlib.suppress(LogFormatError):
                reader.columns(topic)
    return reader, caught


def _assert_only_a_tail_or_nothing_silent(reader: LogReader, caught: list, original: dict,
                                          cut: bool) -> None:
    """Compared on the file's own clock: the log times the file holds (the reader's
    relative times plus its time base). The ``time_base`` metadata record, like every MCAP
    metadata record, has no CRC: a flipped byte in it can lose the base without a word,
    which moves the relative times but never alters a message."""
    got = {topic: (times + reader.epoch_ns, payloads)
           for topic, (times, payloads) in ((t, reader.raw(t)) for t in reader.topics())}
    original = {topic: (times + SYNTHETIC_EPOCH_NS, payloads)
                for topic, (times, payloads) in original.items()}
    if not caught:  # read without a word: then it is exactly the original's messages
        assert got.keys() == original.keys()
        for topic, (times, payloads) in original.items():
            np.testing.assert_array_equal(got[topic][0], times)
            assert got[topic][1] == payloads
    elif cut:  # only cut: every topic keeps a prefix of its messages
        for topic, (times, payloads) in got.items():
            k = len(times)
            np.testing.assert_array_equal(times, original[topic][0][:k])
            assert payloads == original[topic][1][:k]


@FUZZ
@given(data=st.data())
def test_mutated_logs_read_with_a_warning_or_raise_log_format_error(tmp_path, small_log, data):
    blob, original = small_log
    mutated = bytearray(blob)
    flips = data.draw(st.lists(st.tuples(st.integers(0, len(blob) - 1), st.integers(1, 255)),
                               max_size=6))
    for at, mask in flips:
        mutated[at] ^= mask
    cut = data.draw(st.one_of(st.none(), st.integers(0, len(blob))))
    if cut is not None:
        mutated = mutated[:cut]
    assume(flips or cut is not None)
    path = tmp_path / "mutated.mcap"
    path.write_bytes(bytes(mutated))
    try:
        reader, caught = _read_everything(path)
    except LogFormatError:
        event("LogFormatError")
        return
    event("read with a warning" if caught else "read, no warning")
    _assert_only_a_tail_or_nothing_silent(reader, caught, original, cut is not None and
                                          not flips)


@FUZZ
@given(cut=st.integers(0, 2**16))
def test_a_cut_log_keeps_a_prefix_of_every_topic(tmp_path, small_log, cut):
    blob, original = small_log
    cut = cut % (len(blob) + 1)
    path = tmp_path / "cut.mcap"
    path.write_bytes(blob[:cut])
    try:
        reader, caught = _read_everything(path)
    except LogFormatError:
        assert cut < 8 + 9 + 27  # only a cut inside the magic or the header record refuses
        return
    _assert_only_a_tail_or_nothing_silent(reader, caught, original, cut=True)


# -- CSV importers on random text ---------------------------------------------------------------
CELLS = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                  st.integers(-10**9, 10**9).map(str),
                  st.sampled_from(["", " ", "1e", "--1", "0x1", "1,", "nan", "NaN", "inf",
                                   "1_0", "١", "\x00", "#", "1e308", "1e309", "  3 "]))
ROWS = st.lists(st.lists(CELLS, min_size=0, max_size=9).map(",".join), max_size=12)
TEXTS = st.one_of(ROWS.map("\n".join), ROWS.map("\r\n".join), st.text(max_size=300),
                  st.binary(max_size=300).map(lambda b: b.decode("latin-1")))


@FUZZ
@given(text=TEXTS, columns=st.sampled_from([7, (2, 3), 11]))
def test_random_text_is_an_import_format_error_or_a_finite_table(tmp_path, text, columns):
    path = tmp_path / "random.csv"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        table = read_numeric_csv(path, columns)
    except ImportFormatError as error:
        assert str(path) in str(error) and "\n" not in str(error)
        event("ImportFormatError")
        return
    event("a table")
    allowed = {columns} if isinstance(columns, int) else set(columns)
    assert table.ndim == 2 and table.shape[1] in allowed and len(table) >= 1
    assert table.dtype == np.float64 and np.isfinite(table).all()


BASE_TAKE = np.random.default_rng(0).normal(size=(3, 161))
"""Three samples of 23 segments (position, quaternion): nonsense poses, a valid layout."""


@FUZZ
@given(rows=st.integers(1, 3),
       edits=st.lists(st.tuples(st.integers(0, 2), st.integers(0, 160), st.one_of(
           st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, 1e-300]))),
           max_size=8),
       zero_quaternion=st.booleans(), junk=st.sampled_from(["", "x", ",", "\n\n", ",,"]))
def test_random_segment_files_are_refused_or_give_unit_quaternions(tmp_path, rows, edits,
                                                                   zero_quaternion, junk):
    table = BASE_TAKE[:rows].copy()
    for row, column, value in edits:  # odd cells: any float, non-finite, zero
        table[row % rows, column] = value
    if zero_quaternion:
        table[0, 3:7] = 0.0
    rows = table.tolist()
    path = tmp_path / "p1.csv"
    path.write_text("\n".join(",".join(repr(v) for v in row) for row in rows) + junk)
    try:
        take = read_xsens_segments(path)
    except ImportFormatError:
        event("ImportFormatError")
        return
    event("a take")
    norms = np.linalg.norm(take.quaternions_wxyz, axis=2)
    np.testing.assert_allclose(norms, 1.0, rtol=1e-9)
    assert np.isfinite(take.positions).all() and np.all(np.diff(take.stamps_ns) > 0)


# -- the blend on any magnitudes ------------------------------------------------------------
@FUZZ
@given(gap=st.lists(st.floats(-1e4, 1e4), min_size=1, max_size=6),
       scale=st.sampled_from([1e-9, 1e-3, 1.0, 1e3]),
       min_ticks=st.integers(1, 30), extra=st.integers(0, 300), cartesian=st.booleans())
def test_blend_of_any_gap_goes_from_source_to_target_monotonically(gap, scale, min_ticks,
                                                                   extra, cartesian):
    """beta in [0, 1], non-decreasing, exactly 0 then exactly 1; the output stays between
    source and target and ends on the target (S27-S28), whatever the gap's magnitude."""
    target = np.array(gap) * scale
    source = np.zeros_like(target)
    blend = PolicyBlend(source, target, np.full(len(target), cartesian), min_ticks,
                        min_ticks + extra)
    assert np.all(blend.durations >= min_ticks) and np.all(blend.durations <= min_ticks + extra)
    betas = [blend.beta.copy()]
    while not blend.done:
        betas.append(blend.advance().copy())
        output = blend.mix(source, target)
        low, high = np.minimum(source, target), np.maximum(source, target)
        assert np.all(output >= low - 1e-12 * np.abs(target)) and np.all(output <= high + 1e-12
                                                                           * np.abs(target))
    betas = np.array(betas)
    assert np.all(betas[0] == 0) and np.all(betas[-1] == 1)
    assert np.all((betas >= 0) & (betas <= 1)) and np.all(np.diff(betas, axis=0) >= 0)
    np.testing.assert_array_equal(blend.mix(source, target), target)
    np.testing.assert_array_equal(blend.mix_ahead(source, target, 5), np.tile(target, (6, 1)))


# -- the recorder's packet bytes are rosbags' bytes ---------------------------------------------
@FUZZ
@given(names=st.lists(st.text(st.characters(codec="utf-8", exclude_characters="\x00"),
                              min_size=1, max_size=12), max_size=25, unique=True),
       seq=st.integers(0, 2**32 - 1), send=st.integers(-(2**63), 2**63 - 1),
       receive=st.integers(0, (2**31 - 1) * 10**9), data=st.data())
def test_the_packet_template_writes_exactly_what_rosbags_writes(names, seq, send, receive,
                                                                data):
    values = np.array(data.draw(st.lists(st.floats(allow_nan=False), min_size=len(names),
                                         max_size=len(names))), dtype=np.float64)
    template = PacketTemplate(names)
    expected = t.serialize(m.packet(seq, send, receive, names, values), t.PACKET)
    assert template.serialize(seq, send, receive, values) == expected


# -- the UDP wire parser on mutated real datagrams ---------------------------------------------
def _datagrams() -> list[bytes]:
    from teleoplog.channels import REFERENCE_CHANNELS
    from teleoplog.net.wire import encode_data, encode_hello

    names = tuple(REFERENCE_CHANNELS)
    values = np.linspace(-1.0, 1.0, len(names))
    return [encode_hello(7, 1_700_000_000 * 10**9, names),
            encode_data(7, 1_700_000_000 * 10**9, values, flags=1),
            encode_hello(0, 0, ("a",)), encode_data(2**32 - 1, -1, np.zeros(0))]


@FUZZ
@given(data=st.data())
def test_mutated_datagrams_decode_to_what_re_encodes_or_are_malformed(data):
    """Flipped, cut, spliced or grown real datagrams: ``decode_packet`` returns a packet
    whose encoding is the datagram itself, or raises MalformedPacket; nothing else."""
    from teleoplog.net.wire import (
        MAX_DATAGRAM_BYTES,
        DataPacket,
        MalformedPacket,
        decode_packet,
        encode_packet,
    )

    datagram = bytearray(data.draw(st.sampled_from(_datagrams())))
    for _ in range(data.draw(st.integers(1, 4))):
        action = data.draw(st.sampled_from(["flip", "cut", "grow", "splice"]))
        at = data.draw(st.integers(0, max(0, len(datagram) - 1)))
        if action == "flip" and datagram:
            datagram[at] ^= data.draw(st.integers(1, 255))
        elif action == "cut":
            del datagram[at:]
        elif action == "grow":
            datagram[at:at] = data.draw(st.binary(max_size=64))
        else:
            datagram[at:at + 8] = data.draw(st.binary(min_size=8, max_size=8))
    event(f"{len(datagram) > MAX_DATAGRAM_BYTES=}")
    try:
        packet = decode_packet(bytes(datagram))
    except MalformedPacket as error:
        event(f"malformed: {error.reason}")
        return
    event(type(packet).__name__)
    if isinstance(packet, DataPacket):
        assert np.isfinite(packet.values).all()
    assert encode_packet(packet) == bytes(datagram)
