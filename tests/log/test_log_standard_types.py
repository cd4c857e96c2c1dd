"""Replay outputs use standard types where they exist (issue #17, deliverable 4)."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.log import LogReader
from teleoplog.log import topics as tp
from teleoplog.log import types as t
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "schemas" / "teleoplog_msgs"
OLD = ROOT / "tests" / "data" / "old_format"
SAMPLE = ROOT / "sample_logs" / "multiple-tasks" / "test" / "pick_low" / "1.mcap"
NAMED_VECTORS = (tp.OPERATOR_REFERENCE, tp.PREDICTOR_DELAYED, tp.PREDICTOR_PREDICTED,
                 tp.CONTROLLER_REFERENCE, tp.ROBOT_ACHIEVED, tp.OPERATOR_FEEDBACK)


@pytest.fixture(scope="module")
def replay_output(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("types") / "out.mcap"
    replay_log(SAMPLE, out, None, ReplayConfig(predictor="constant-velocity", ik=False,
                                               seed=1))
    return out


def _decoded(path: Path, topics: list[str]):
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        yield from reader.iter_decoded_messages(topics=topics)


def test_named_vectors_are_joint_states_with_channel_names(replay_output: Path) -> None:
    reader = LogReader(replay_output)
    for topic in NAMED_VECTORS:
        assert reader.topic_type(topic) == t.JOINT_STATE, topic
    seen = set()
    for schema, channel, _, msg in _decoded(replay_output, list(NAMED_VECTORS)):
        seen.add(channel.topic)
        assert schema.name == "sensor_msgs/msg/JointState"
        assert list(msg.name) == list(REFERENCE_CHANNELS)
        assert len(msg.position) == len(REFERENCE_CHANNELS)
        assert msg.header.frame_id == "world"
    assert seen == set(NAMED_VECTORS)
    # teleoplog itself reads them as before
    np.testing.assert_array_equal(reader.columns(tp.OPERATOR_REFERENCE).values,
                                  LogReader(SAMPLE).columns(tp.OPERATOR_REFERENCE).values)


def test_hands_and_com_are_frames_in_world(replay_output: Path) -> None:
    reader = LogReader(replay_output)
    ideal = reader.columns(tp.OPERATOR_REFERENCE)
    first = {}
    for _, _, message, msg in _decoded(replay_output, [tp.MARKERS_TF]):
        for tf in msg.transforms:
            assert tf.header.frame_id == "world"
            first.setdefault(tf.child_frame_id, (message.log_time, tf.transform.translation))
    assert {f"{s}/{p}" for s in ("ideal", "predicted", "seen")
            for p in ("r_hand", "l_hand", "com")} == set(first)
    log_time, xyz = first["ideal/r_hand"]
    assert log_time - reader.epoch_ns == ideal.stamps_ns[0]
    np.testing.assert_allclose([xyz.x, xyz.y, xyz.z],
                               ideal.select(["r_hand_x", "r_hand_y", "r_hand_z"])[0])


def test_custom_schemas_keep_their_comments(replay_output: Path) -> None:
    with replay_output.open("rb") as stream:
        schemas = {s.name: s.data.decode()
                   for s in make_reader(stream).get_summary().schemas.values()}
    state = schemas[t.PREDICTOR_STATE]
    assert "# idle | delayed | recognising | prescient | fallback" in state
    assert state.startswith((PACKAGE / "msg" / "PredictorState.msg").read_text().rstrip())
    assert "MSG: std_msgs/Header" in state


def test_the_interface_package_lists_every_message() -> None:
    package = ET.parse(PACKAGE / "package.xml").getroot()
    assert package.get("format") == "3"
    assert package.findtext("name") == "teleoplog_msgs"
    assert package.findtext("member_of_group") == "rosidl_interface_packages"
    assert package.find("export/build_type").text == "ament_cmake"
    depends = {e.text for e in package if e.tag.endswith("depend")}
    assert {"ament_cmake", "rosidl_default_generators", "std_msgs",
            "rosidl_default_runtime"} <= depends
    cmake = (PACKAGE / "CMakeLists.txt").read_text()
    assert "project(teleoplog_msgs)" in cmake
    block = re.search(r"rosidl_generate_interfaces\(\$\{PROJECT_NAME\}(.*?)\)", cmake, re.S)
    listed = set(re.findall(r'"(msg/\w+\.msg)"', block.group(1)))
    assert listed == {f"msg/{p.name}" for p in (PACKAGE / "msg").glob("*.msg")}
    assert "DEPENDENCIES std_msgs" in block.group(1)


def test_old_reference_vector_logs_still_read() -> None:
    for name in ("replay_noik.mcap", "demonstration.mcap"):
        reader = LogReader(OLD / name)
        assert reader.topic_type(tp.OPERATOR_REFERENCE) == t.REFERENCE_VECTOR
        columns = reader.columns(tp.OPERATOR_REFERENCE)
        assert columns.names == tuple(REFERENCE_CHANNELS) and len(columns.stamps_ns) > 100


def test_an_old_format_log_replays(tmp_path: Path) -> None:
    out = tmp_path / "out.mcap"
    _, summary = replay_log(OLD / "demonstration.mcap", out, None,
                            ReplayConfig(predictor="delayed", ik=False, seed=1))
    assert summary["ticks"] > 100
    assert LogReader(out).topic_type(tp.OPERATOR_FEEDBACK) == t.JOINT_STATE
