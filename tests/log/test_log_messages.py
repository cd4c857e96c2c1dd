"""Every message builder survives a write/read round trip, through two decoders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from teleoplog.log import LogReader, LogWriter
from teleoplog.log import messages as m
from teleoplog.log import types as t
from teleoplog.log.time_base import RECORDED_TIME_BASE
from teleoplog.timebase import NS_PER_S

STAMP = 1_234 * NS_PER_S + 567_000_001


def _predictor_state(stamp_ns: int):
    return t.message_class(t.PREDICTOR_STATE)(
        header=m.header(stamp_ns), mode="prescient", task="pick_low",
        task_names=["pick_low", "pick_mid"], task_distances=np.array([0.5, 2.5]),
        alpha=1.1, tau_f=0.75, tau_b=0.75, names=["com_x", "r_hand_z"],
        beta=np.array([0.25, 1.0]),
    )


def _robot_status(stamp_ns: int):
    return t.message_class(t.ROBOT_STATUS)(
        header=m.header(stamp_ns), fallen=True, left_contact_force=120.5,
        right_contact_force=99.25, relaxed_constraints=["com", "r_hand"],
    )


# (topic, type, message, fields to compare as (dotted path, expected value))
CASES = [
    ("/js", t.JOINT_STATE,
     m.joint_state(STAMP, ["a", "b", "c"], np.array([0.1, -0.2, 3.0]), np.array([1.0, 2, 3]),
                   np.array([-1.0, 0.0, 1e-9])),
     {"name": ["a", "b", "c"], "position": [0.1, -0.2, 3.0], "velocity": [1.0, 2.0, 3.0],
      "effort": [-1.0, 0.0, 1e-9]}),
    ("/ref", t.REFERENCE_VECTOR,
     m.reference_vector(STAMP, ["com_x", "neck_yaw"], np.array([0.01, -0.5])),
     {"names": ["com_x", "neck_yaw"], "values": [0.01, -0.5]}),
    ("/pkt", t.PACKET,
     m.packet(42, STAMP - 750_000_000, STAMP, ["com_x"], np.array([0.02])),
     {"seq": 42, "send_time_ns": STAMP - 750_000_000, "receive_time_ns": STAMP,
      "names": ["com_x"], "values": [0.02]}),
    ("/pt", t.POINT_STAMPED, m.point_stamped(STAMP, (1.0, -2.0, 0.5), "base"),
     {"header.frame_id": "base", "point.x": 1.0, "point.y": -2.0, "point.z": 0.5}),
    ("/tf", t.TF_MESSAGE,
     m.tf_message([m.transform_stamped(STAMP, "world", "r_hand", (0.1, 0.2, 0.3),
                                       (0.0, 0.0, 0.6, 0.8))]),
     {"transforms.0.child_frame_id": "r_hand", "transforms.0.header.frame_id": "world",
      "transforms.0.transform.translation.y": 0.2, "transforms.0.transform.rotation.z": 0.6,
      "transforms.0.transform.rotation.w": 0.8}),
    ("/pose", t.POSE_STAMPED, m.pose_stamped(STAMP, (3.0, 2.0, 1.0), (0.6, 0.0, 0.0, 0.8)),
     {"header.frame_id": "world", "pose.position.x": 3.0, "pose.orientation.x": 0.6,
      "pose.orientation.w": 0.8}),
    ("/img", t.COMPRESSED_IMAGE, m.compressed_image(STAMP, b"\x89PNG-bytes", "png", "cam"),
     {"format": "png", "header.frame_id": "cam", "data": list(b"\x89PNG-bytes")}),
    ("/pred", t.PREDICTOR_STATE, _predictor_state(STAMP),
     {"mode": "prescient", "task": "pick_low", "task_names": ["pick_low", "pick_mid"],
      "task_distances": [0.5, 2.5], "alpha": 1.1, "tau_f": 0.75, "names": ["com_x", "r_hand_z"],
      "beta": [0.25, 1.0]}),
    ("/status", t.ROBOT_STATUS, _robot_status(STAMP),
     {"fallen": True, "left_contact_force": 120.5, "relaxed_constraints": ["com", "r_hand"]}),
]


def _get(msg, dotted: str):
    for part in dotted.split("."):
        msg = msg[int(part)] if part.isdigit() else getattr(msg, part)
    return msg


def _same(actual, expected) -> bool:
    if isinstance(expected, list):
        return len(actual) == len(expected) and all(
            _same(a, e) for a, e in zip(actual, expected, strict=True))
    if isinstance(expected, float):
        return float(actual) == expected
    return actual == expected


def _stamp_of(msg) -> int:
    header = msg.transforms[0].header if hasattr(msg, "transforms") else msg.header
    return header.stamp.sec * NS_PER_S + header.stamp.nanosec


@pytest.fixture(scope="module")
def every_builder_log(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("builders") / "all.mcap"
    with LogWriter(path, time_base=RECORDED_TIME_BASE) as writer:  # stamps as given
        for i, (topic, typename, message, _) in enumerate(CASES):
            writer.write(topic, typename, message, STAMP + i)
    return path


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_builder_round_trip_with_the_log_reader(every_builder_log: Path, case) -> None:
    topic, typename, _, fields = case
    reader = LogReader(every_builder_log)
    assert reader.topic_type(topic) == typename
    [(name, _, msg)] = list(reader.messages([topic]))
    assert name == topic
    assert _stamp_of(msg) == STAMP
    for dotted, expected in fields.items():
        assert _same(_get(msg, dotted), expected), dotted


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_builder_round_trip_with_mcap_ros2_decoder(every_builder_log: Path, case) -> None:
    topic, typename, _, fields = case
    with open(every_builder_log, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages(topics=[topic]))
    [(schema, channel, _, msg)] = decoded
    assert schema.name == typename
    assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
    assert _stamp_of(msg) == STAMP
    for dotted, expected in fields.items():
        assert _same(_get(msg, dotted), expected), dotted


def test_log_profile_and_schema_text(every_builder_log: Path) -> None:
    with open(every_builder_log, "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
    schemas = {s.name: s.data.decode() for s in summary.schemas.values()}
    assert set(schemas) == {c[1] for c in CASES}
    assert "float64[] values" in schemas[t.REFERENCE_VECTOR]
    assert "MSG: std_msgs/Header" in schemas[t.REFERENCE_VECTOR]


@given(st.integers(min_value=-(2**31) * NS_PER_S, max_value=(2**31 - 1) * NS_PER_S))
def test_header_stamp_round_trips_every_int32_second(stamp_ns: int) -> None:
    header = m.header(stamp_ns)
    assert 0 <= header.stamp.nanosec < NS_PER_S
    assert m.stamp_to_ns(header.stamp) == stamp_ns
    decoded = t.deserialize(t.serialize(header, "std_msgs/msg/Header"), "std_msgs/msg/Header")
    assert m.stamp_to_ns(decoded.stamp) == stamp_ns
