"""The robot in the recording: real meshes, one joint transform per tick, placed as /tf says."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from teleoplog.log import topics as tp
from teleoplog.viz import entities as e
from teleoplog.viz.robot import urdf_path


def _visuals(model: str) -> dict[str, list[str]]:
    """Mesh files of each link's visual elements, from the URDF itself."""
    urdf = urdf_path(model)
    share = next(p for p in urdf.parents if p.name == "iCub").parent
    out: dict[str, list[str]] = {}
    for link in ET.parse(urdf).getroot().iter("link"):
        for visual in link.iter("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is not None:
                uri = mesh.get("filename")
                out.setdefault(link.get("name"), []).append(
                    str(share / uri.removeprefix("package://")))
    return out


def test_every_visual_mesh_of_the_urdf_is_logged_with_its_file(rrd_ik):
    visuals = _visuals("iCubGazeboV2_7")
    assert visuals, "the URDF has visual meshes"
    for link, files in visuals.items():
        for k, mesh_file in enumerate(files):
            entity = f"/world/iCub/visual_geometries/{link}/visual_{k}"
            blobs = rrd_ik.static(entity, "Asset3D:blob")
            assert len(blobs) == 1, entity
            assert bytes(blobs[0][0]) == Path(mesh_file).read_bytes(), entity
            assert rrd_ik.static(entity, "CoordinateFrame:frame") == [[link]]
    assert not rrd_ik.entities("/world/iCub/collision_geometries")


def test_each_driven_joint_has_one_transform_per_tick(rrd_ik, reader_ik):
    joints = reader_ik.columns(tp.ROBOT_JOINT_STATES)
    ticks = reader_ik.columns(tp.PREDICTOR_STATE).stamps_ns
    for name in joints.names:
        times, children = rrd_ik.temporal(f"{e.ROBOT_JOINTS}/{name}", "Transform3D:child_frame")
        assert len(times) == len(ticks) == len(joints.stamps_ns), name
        np.testing.assert_array_equal(times, joints.stamps_ns - ticks[0])
        assert len({c[0] for c in children}) == 1


def _edges_at(rrd, row: int) -> dict[str, tuple[str, np.ndarray, Rotation]]:
    """child frame -> (parent, translation, rotation) of every transform at one tick."""
    edges = {}
    parents = rrd.static(e.ROBOT_STATIC_TRANSFORMS, "Transform3D:parent_frame")
    children = rrd.static(e.ROBOT_STATIC_TRANSFORMS, "Transform3D:child_frame")
    xyz = rrd.static(e.ROBOT_STATIC_TRANSFORMS, "Transform3D:translation")
    quat = rrd.static(e.ROBOT_STATIC_TRANSFORMS, "Transform3D:quaternion")
    for p, c, t, q in zip(parents, children, xyz, quat, strict=True):
        edges[c[0]] = (p[0], np.array(t[0]), Rotation.from_quat(q[0]))
    for entity in rrd.entities(e.ROBOT_JOINTS + "/"):
        values = {name: rrd.temporal(entity, f"Transform3D:{name}")[1][row]
                  for name in ("parent_frame", "child_frame", "translation", "quaternion")}
        edges[values["child_frame"][0]] = (values["parent_frame"][0],
                                           np.array(values["translation"][0]),
                                           Rotation.from_quat(values["quaternion"][0]))
    return edges


def _world_pose(edges, frame: str) -> tuple[np.ndarray, Rotation]:
    position, rotation = np.zeros(3), Rotation.identity()
    while frame != e.WORLD_FRAME:
        parent, t, r = edges[frame]
        position, rotation = r.apply(position) + t, r * rotation
        frame = parent
    return position, rotation


def _log_world_pose(reader, row: int, frame: str) -> tuple[np.ndarray, Rotation]:
    """A frame's world pose in the log: /tf's row-th message composed with /tf_static."""
    links = {}
    for topic, index in ((tp.TF_STATIC, 0), (tp.TF, row)):
        message = reader.decode(topic, reader.raw(topic)[1][index])
        for tf in message.transforms:
            t, r = tf.transform.translation, tf.transform.rotation
            links[tf.child_frame_id] = (tf.header.frame_id, np.array([t.x, t.y, t.z]),
                                        Rotation.from_quat([r.x, r.y, r.z, r.w]))
    position, rotation = np.zeros(3), Rotation.identity()
    while frame in links:
        parent, t, r = links[frame]
        position, rotation = t + r.apply(position), r * rotation
        frame = parent
    return position, rotation


@pytest.mark.parametrize("row", [0, 500, 700])
def test_the_drawn_robot_puts_its_frames_where_tf_says(rrd_ik, reader_ik, row):
    """Composing the recording's transforms (fixed joints, driven joints, base) gives the
    log's link tree (/tf and /tf_static composed)."""
    edges = _edges_at(rrd_ik, row)
    for frame in ("r_hand", "l_hand", "head", "l_sole", "r_sole"):
        position, rotation = _world_pose(edges, frame)
        expected, expected_rotation = _log_world_pose(reader_ik, row, frame)
        np.testing.assert_allclose(position, expected, atol=2e-4, err_msg=frame)
        assert (rotation.inv() * expected_rotation).magnitude() < 1e-3, frame


def test_the_world_frame_is_the_scene_root(rrd_ik):
    assert rrd_ik.static(e.WORLD, "Transform3D:child_frame") == [[e.WORLD_FRAME]]
    assert rrd_ik.static(e.WORLD, "Transform3D:parent_frame") == [[f"tf#{e.WORLD}"]]


def test_without_tf_the_soles_are_put_on_the_ground():
    """The fallback base placement (no /tf) puts both soles at z = 0."""
    from teleoplog.control.robot import HOME_JOINTS, RobotModel
    from teleoplog.log import Columns
    from teleoplog.viz.robot import base_pose_on_ground

    names = tuple(HOME_JOINTS)
    rows = np.array([[HOME_JOINTS[n] for n in names],
                     [HOME_JOINTS[n] + (0.2 if n.endswith("knee") else 0.0) for n in names]])
    joints = Columns(np.array([0, 10], np.int64), rows, names, np.array([0, 10], np.int64))
    xyz, quat = base_pose_on_ground("iCubGazeboV2_7", joints)
    robot = RobotModel()
    for i, row in enumerate(rows):
        q = robot.configuration(dict(zip(names, row, strict=True)), on_ground=False)
        q[:3], q[3:7] = xyz[i], quat[i]
        for sole in ("l_sole", "r_sole"):
            assert abs(robot.frame_position(q, sole)[2]) < 1e-4  # 0.1 mm
