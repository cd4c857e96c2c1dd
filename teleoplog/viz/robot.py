"""The iCub in the 3D view: its URDF meshes, animated by the replay's joint states.

Rerun's URDF importer (``rerun.urdf.UrdfTree``) logs every link's visual meshes (the
icub-models STL files, resolved from ``package://iCub/...``) in the link's named frame,
and computes each joint's transform from its value. The joints driven by
/robot/joint_states are logged per tick; every other joint (fingers, eyes, sensor
frames) keeps its URDF value of 0. The floating base ``root_link`` is placed in the
world frame from /tf (the replay's IK placement); without /tf, the base is placed by
pinocchio so that the soles lie on the ground (RobotModel.configuration).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import rerun as rr

from teleoplog.errors import ConfigError, ModelError
from teleoplog.log import Columns
from teleoplog.viz import entities as e
from teleoplog.viz.timeline import Timebase

ROOT_LINK = "root_link"
PACKAGE_PATH_VARIABLES = ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")


def urdf_path(model_name: str) -> Path:
    """The icub-models URDF of a robot; ConfigError for a name icub-models does not have."""
    import icub_models

    names = tuple(sorted(icub_models.get_robot_names()))
    if model_name not in names:
        raise ConfigError(f"unknown robot model {model_name!r}; icub-models has: "
                          f"{', '.join(names)}")
    return Path(icub_models.get_model_file(model_name))


def _package_root(urdf: Path) -> Path:
    """The folder holding the ``iCub`` package that ``package://iCub/...`` URIs refer to."""
    for parent in urdf.parents:
        if parent.name == "iCub" and (parent / "meshes").is_dir():
            return parent.parent
    raise ModelError(f"cannot find the iCub meshes folder above {urdf}")


@contextmanager
def _package_path(root: Path) -> Iterator[None]:
    """Let Rerun's URDF importer resolve ``package://`` mesh URIs (it reads ROS_PACKAGE_PATH)."""
    saved = os.environ.get("ROS_PACKAGE_PATH")
    os.environ["ROS_PACKAGE_PATH"] = os.pathsep.join(
        [str(root)] + ([saved] if saved else []))
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop("ROS_PACKAGE_PATH", None)
        else:
            os.environ["ROS_PACKAGE_PATH"] = saved


def _robot_entity(tree: rr.urdf.UrdfTree) -> str:
    """The entity the URDF importer logs the robot under (``<prefix>/<robot name>``)."""
    links = [tree.root_link().name] + [j.child_link for j in tree.joints()]
    for link in links:
        for path in tree.get_visual_geometry_paths(link):
            return path.split("/visual_geometries/")[0]
    raise ModelError("the robot model has no visual geometry to draw")


class RobotScene:
    """One robot model's meshes and joints, ready to be logged into a recording."""

    def __init__(self, model_name: str) -> None:
        self.model_name = model_name
        self.urdf = urdf_path(model_name)
        root = _package_root(self.urdf)
        with _package_path(root):
            try:
                self.tree = rr.urdf.UrdfTree.from_file_path(
                    self.urdf, entity_path_prefix=e.WORLD.strip("/"))
            except Exception as error:  # the importer raises its own exception types
                raise ModelError(f"cannot load the URDF of {model_name}: {error}") from error
            self.joints = {joint.name: joint for joint in self.tree.joints()}
            self.entity = _robot_entity(self.tree)
            stream = self.tree.stream(include_joint_transforms=False)
            self._geometry = stream.drop(
                content=f"{self.entity}/collision_geometries/**").to_chunks()

    def log_model(self, recording: rr.RecordingStream, animated: set[str]) -> None:
        """Meshes (static) and the transforms of the joints that are not animated."""
        rr.send_chunks(self._geometry, recording=recording)
        fixed = [j for name, j in sorted(self.joints.items()) if name not in animated]
        if not fixed:
            return
        transforms = [j.compute_transform(0.0, clamp=False) for j in fixed]
        # One transform per row (Rerun resolves one parent per row), static: no index.
        columns = rr.Transform3D.columns(
            translation=[t.translation.pa_array.to_pylist()[0] for t in transforms],
            quaternion=[t.quaternion.pa_array.to_pylist()[0] for t in transforms],
            parent_frame=[j.parent_link for j in fixed],
            child_frame=[j.child_link for j in fixed],
        )
        recording.send_columns(e.ROBOT_STATIC_TRANSFORMS, indexes=[], columns=columns)

    def log_joints(self, recording: rr.RecordingStream, joints: Columns, time: Timebase) -> None:
        """Each driven joint's transform at every tick (columnar)."""
        indexes = time.indexes(joints.stamps_ns)
        for name in joints.names:
            joint = self.joints.get(name)
            if joint is None:
                continue
            values = joints.column(name).astype(np.float64)
            recording.send_columns(f"{e.ROBOT_JOINTS}/{name}", indexes=indexes,
                                   columns=joint.compute_transform_columns(values, clamp=False))

    def log_base(self, recording: rr.RecordingStream, stamps_ns: np.ndarray, xyz: np.ndarray,
                 quat_xyzw: np.ndarray, time: Timebase) -> None:
        """The floating base's pose in the world frame at every tick."""
        n = len(stamps_ns)
        recording.send_columns(f"{e.ROBOT_JOINTS}/root", indexes=time.indexes(stamps_ns),
                               columns=rr.Transform3D.columns(
                                   translation=xyz, quaternion=quat_xyzw,
                                   parent_frame=[e.WORLD_FRAME] * n,
                                   child_frame=[self.tree.root_link().name] * n))


def base_pose_from_tf(frames: Columns) -> tuple[np.ndarray, np.ndarray]:
    """root_link's world position and quaternion (xyzw) per /tf message."""
    axes = ("x", "y", "z", "qx", "qy", "qz", "qw")
    try:
        pose = frames.select([f"{ROOT_LINK}.{a}" for a in axes])
    except KeyError:
        raise ModelError(f"/tf has no {ROOT_LINK} frame to place the robot") from None
    return pose[:, :3], pose[:, 3:]


def base_pose_on_ground(model_name: str, joints: Columns) -> tuple[np.ndarray, np.ndarray]:
    """root_link's pose that puts the soles on the ground, per joint-state row (no /tf)."""
    from teleoplog.control.robot import RobotModel

    robot = RobotModel(model_name)
    known = [n for n in joints.names if n in robot.q_index]
    xyz = np.empty((len(joints.stamps_ns), 3))
    quat = np.empty((len(joints.stamps_ns), 4))
    for i, row in enumerate(joints.select(known)):
        q = robot.configuration(dict(zip(known, row.tolist(), strict=True)))
        xyz[i], quat[i] = q[:3], q[3:7]  # pinocchio's free-flyer: x y z, quaternion x y z w
    return xyz, quat
