"""A replay output alone shows the robot and named plots in other tools (issue #17.5)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pinocchio as pin
import pytest
import rerun as rr
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control.link_tree import LinkTree, link_tree
from teleoplog.control.robot import RobotModel
from teleoplog.log import topics as tp


def _decoded(path: Path, topics: list[str] | None = None):
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        yield from reader.iter_decoded_messages(topics=topics)


def _matrix(xyz, quat_xyzw) -> np.ndarray:
    return pin.XYZQUATToSE3(np.concatenate([xyz, quat_xyzw])).homogeneous


def test_the_fast_link_tree_is_pinocchios_forward_kinematics() -> None:
    tree = link_tree()
    rng = np.random.default_rng(4)
    base, quat = rng.normal(size=(5, 3)), rng.normal(size=(5, 4))
    joints = rng.uniform(-1, 1, size=(5, len(tree.robot.joint_names)))
    xyz, rotation = tree.trajectory(base, quat, tree.robot.joint_names, joints)
    for i in range(5):
        ref_xyz, ref_quat = tree.placements(base[i], quat[i], tree.robot.joint_names, joints[i])
        np.testing.assert_allclose(xyz[i], ref_xyz, atol=1e-12)
        same_sign = np.sign(np.sum(ref_quat * rotation[i], axis=1))[:, None]
        np.testing.assert_allclose(rotation[i] * same_sign, ref_quat, atol=1e-12)


def test_each_transform_is_its_urdf_joint() -> None:
    """At q = 0 a joint's parent -> child transform is its URDF <origin>."""
    tree = LinkTree()
    origins = {}
    for joint in ET.parse(tree.urdf).getroot().findall("joint"):
        origin = joint.find("origin")
        xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()]
        rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
        origins[joint.find("child").get("link")] = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))
    static = tree.static_transforms()
    xyz, quat = tree.trajectory(np.zeros(3), [0, 0, 0, 1], (), np.zeros((1, 0)))
    moving = [(p, c, xyz[0, k], quat[0, k]) for k, (p, c) in enumerate(tree.frame_pairs())][1:]
    assert len(static) + len(moving) == len(origins) > 200
    for _, child, t, q in static + moving:
        np.testing.assert_allclose(_matrix(t, q), origins[child].homogeneous, atol=1e-9)


def _tree(path: Path) -> tuple[dict, dict, str]:
    """(first /tf transforms, /tf_static transforms, by child: (parent, 4x4); URDF text)."""
    first, static, urdf = {}, {}, ""
    for _, channel, _, msg in _decoded(path, [tp.TF, tp.TF_STATIC, tp.ROBOT_DESCRIPTION]):
        if channel.topic == tp.ROBOT_DESCRIPTION:
            urdf = msg.data
            continue
        if channel.topic == tp.TF and first:
            continue
        target = first if channel.topic == tp.TF else static
        for tf in msg.transforms:
            r, t = tf.transform.rotation, tf.transform.translation
            target[tf.child_frame_id] = (tf.header.frame_id,
                                         _matrix([t.x, t.y, t.z], [r.x, r.y, r.z, r.w]))
    return first, static, urdf


def test_tf_is_the_link_tree_and_composes_to_the_iks_robot(replay_ik, reader_ik) -> None:
    moving, static, _ = _tree(replay_ik)
    links = {**static, **moving}
    assert moving["root_link"][0] == "world"
    assert {parent for parent, _ in links.values()} - {"world"}  # a tree, not a star
    assert len(moving) == 33 and len(static) > 150

    def world(link: str) -> np.ndarray:
        parent, matrix = links[link]
        return matrix if parent == "world" else world(parent) @ matrix

    joints = reader_ik.columns(tp.ROBOT_JOINT_STATES)
    robot = RobotModel()
    q = pin.neutral(robot.model)
    base = world("root_link")
    q[0:3], q[3:7] = base[:3, 3], pin.Quaternion(base[:3, :3]).coeffs()
    for name, value in zip(joints.names, joints.values[0], strict=True):
        q[robot.q_index[name]] = value
    for link in ("r_hand", "l_hand", "head", "l_sole", "r_sole"):
        np.testing.assert_allclose(world(link), robot.frame_placement(q, link).homogeneous,
                                   atol=1e-9, err_msg=link)


def test_the_robot_description_resolves_its_meshes(replay_ik) -> None:
    _, _, urdf = _tree(replay_ik)
    meshes = [m.get("filename") for m in ET.fromstring(urdf).iter("mesh")]
    assert len(meshes) > 30
    for uri in meshes:
        parsed = urlparse(uri)
        assert parsed.scheme == "file", uri
        assert Path(unquote(parsed.path)).is_file(), uri


def test_package_mesh_uris_keep_every_path_of_this_machine_out(tmp_path, test_motion) -> None:
    """--mesh-uris package (the goldens'): the URDF's own package:// URIs, so the output's
    bytes hold no path of the machine that made it."""
    from teleoplog.errors import ConfigError
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    out = tmp_path / "package.mcap"
    replay_log(test_motion, out, None, ReplayConfig(predictor="delayed", seed=4,
                                                    mesh_uris="package", tail_s=0.0))
    _, _, urdf = _tree(out)
    meshes = [m.get("filename") for m in ET.fromstring(urdf).iter("mesh")]
    assert len(meshes) > 30 and all(uri.startswith("package://") for uri in meshes)
    assert b"file://" not in out.read_bytes()
    assert str(Path(sys.prefix).resolve()).encode() not in out.read_bytes()
    with pytest.raises(ConfigError, match="mesh URIs"):
        ReplayConfig(mesh_uris="http")


def test_every_topic_decodes_with_mcap_ros2_and_rosbags(replay_ik, reader_ik) -> None:
    counts: dict[str, int] = {}
    for _, channel, _, msg in _decoded(replay_ik):
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        assert msg is not None
    expected = {name: info.count for name, info in reader_ik.topics().items()}
    assert counts == expected
    seen: dict[str, int] = {}
    with AnyReader([replay_ik]) as bag:
        for connection, _, raw in bag.messages():
            bag.deserialize(raw, connection.msgtype)
            seen[connection.topic] = seen.get(connection.topic, 0) + 1
    assert seen == expected


def _rerun_cli() -> str:
    beside = Path(sys.executable).with_name("rerun")
    found = str(beside) if beside.exists() else shutil.which("rerun")
    if not found:
        pytest.skip("the rerun CLI is not installed")
    return found


def test_rerun_mcap_convert_draws_the_robot_and_named_series(replay_ik, tmp_path) -> None:
    rrd = tmp_path / "out.rrd"
    subprocess.run([_rerun_cli(), "mcap", "convert", str(replay_ik), "-o", str(rrd)],
                   check=True, capture_output=True, timeout=300)
    meshes, names, parents = 0, {}, set()
    for chunk in rr.chunk.RrdReader(rrd).store().stream().to_chunks():
        batch = chunk.to_record_batch()
        columns = set(batch.schema.names)
        if "Asset3D:blob" in columns and "/visual_geometries/" in chunk.entity_path:
            meshes += sum(1 for blob in batch.column("Asset3D:blob").to_pylist() if blob)
        if "SeriesLines:names" in columns:
            names[chunk.entity_path] = batch.column("SeriesLines:names").to_pylist()[0]
        if chunk.entity_path == tp.TF and "Transform3D:parent_frame" in columns:
            parents.update(p[0] for p in batch.column("Transform3D:parent_frame").to_pylist()
                           if p)
    assert meshes >= 30
    for topic in (tp.OPERATOR_REFERENCE, tp.PREDICTOR_PREDICTED, tp.CONTROLLER_REFERENCE,
                  tp.ROBOT_ACHIEVED, tp.OPERATOR_FEEDBACK, tp.ROBOT_UNDELAYED):
        assert tuple(names[f"{topic}/position"]) == tuple(REFERENCE_CHANNELS), topic
    assert {"world", "root_link"} <= parents and len(parents) > 5


def test_the_foxglove_layout_is_current_and_addresses_the_right_channels(replay_ik) -> None:
    import json
    import re

    from teleoplog.viz.foxglove_layout import layout_json

    committed = Path(__file__).resolve().parents[2] / "docs" / "foxglove-layout.json"
    assert committed.read_text() == layout_json()
    layout = json.loads(committed.read_text())
    first = {}
    for _, channel, _, msg in _decoded(replay_ik):
        first.setdefault(channel.topic, msg)
    urdf = layout["configById"]["3D!robot"]["layers"]["icub"]
    assert urdf["sourceType"] == "topic" and urdf["topic"] in first
    for key, panel in layout["configById"].items():
        if not key.startswith("Plot!") or key == "Plot!delays":
            continue
        for path in panel["paths"]:
            topic, index = re.fullmatch(r"(.+)\.position\[(\d+)\]", path["value"]).groups()
            assert first[topic].name[int(index)] == panel["title"], path
    for path in layout["configById"]["Plot!delays"]["paths"]:
        topic, field = path["value"].rsplit(".", 1)
        assert hasattr(first[topic], field)
