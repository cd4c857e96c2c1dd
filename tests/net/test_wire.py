"""The UDP wire format: round trips, strict validation of malformed datagrams."""

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.errors import ConfigError
from teleoplog.net import MAX_DATAGRAM_BYTES, DataPacket, HelloPacket, MalformedPacket
from teleoplog.net.wire import (
    HEADER_BYTES,
    MAX_CHANNELS,
    decode_packet,
    encode_data,
    encode_hello,
    encode_packet,
)

finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=100, derandomize=True, deadline=None)
@given(seq=st.integers(0, 2**32 - 1), send=st.integers(-(2**63), 2**63 - 1),
       values=st.lists(finite, max_size=MAX_CHANNELS))
def test_data_round_trip(seq, send, values):
    datagram = encode_data(seq, send, np.array(values))
    assert len(datagram) == HEADER_BYTES + 8 * len(values) <= MAX_DATAGRAM_BYTES
    packet = decode_packet(datagram)
    assert isinstance(packet, DataPacket)
    assert (packet.seq, packet.send_ns) == (seq, send)
    np.testing.assert_array_equal(packet.values, values)


def test_hello_round_trip_with_the_reference_channels():
    datagram = encode_packet(HelloPacket(7, 123, REFERENCE_CHANNELS))
    packet = decode_packet(datagram)
    assert packet == HelloPacket(7, 123, REFERENCE_CHANNELS)
    unicode = decode_packet(encode_hello(0, 0, ["épaule", "coude"]))
    assert unicode.names == ("épaule", "coude")


def test_flags_round_trip():
    packet = decode_packet(encode_data(1, 2, np.ones(3), flags=1))
    assert packet.flags == 1


GOOD = encode_data(5, 10**18, np.arange(4.0))


@pytest.mark.parametrize(("datagram", "reason"), [
    (b"", "truncated"),
    (GOOD[:HEADER_BYTES - 1], "truncated"),
    (b"XXXX" + GOOD[4:], "magic"),
    (GOOD[:4] + bytes([2]) + GOOD[5:], "version"),
    (GOOD[:5] + bytes([9]) + GOOD[6:], "type"),
    (GOOD[:-1], "length"),
    (GOOD + b"\0", "length"),
    (GOOD[:-8] + struct.pack("!d", float("nan")), "values"),
    (b"\0" * (MAX_DATAGRAM_BYTES + 1), "oversized"),
    (encode_hello(0, 0, ["a", "b"])[:-1], "names"),
    (encode_hello(0, 0, ["a", "b"]) + b"x", "length"),
    (encode_hello(0, 0, ["a", "b"])[:-2], "length"),
    (encode_hello(0, 0, ["a", "bb"]).replace(b"\x02bb", b"\x01a"), "names"),
    (encode_hello(0, 0, ["ab"]).replace(b"ab", b"\xff\xfe"), "names"),
])
def test_malformed_datagrams_are_rejected(datagram, reason):
    with pytest.raises(MalformedPacket) as info:
        decode_packet(datagram)
    assert info.value.reason == reason


@settings(max_examples=300, derandomize=True, deadline=None)
@given(head=st.sampled_from([b"", GOOD[:6], GOOD[:HEADER_BYTES - 2],
                             encode_hello(0, 0, ["a", "b"])[:HEADER_BYTES]]),
       tail=st.binary(max_size=2 * MAX_DATAGRAM_BYTES))
def test_random_bytes_never_crash_the_decoder(head, tail):
    try:
        packet = decode_packet(head + tail)
    except MalformedPacket:
        return
    assert isinstance(packet, DataPacket | HelloPacket)


def test_encoder_refuses_what_cannot_fit():
    with pytest.raises(ConfigError):
        encode_data(0, 0, np.zeros(MAX_CHANNELS + 1))
    with pytest.raises(ConfigError):
        encode_data(0, 0, np.array([np.inf]))
    with pytest.raises(ConfigError):
        encode_hello(0, 0, ["x" * 200] * 10)
    with pytest.raises(ConfigError):
        encode_hello(0, 0, ["a", "a"])
    with pytest.raises(ValueError):
        encode_data(2**32, 0, np.zeros(1))
