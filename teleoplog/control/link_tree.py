"""The robot's link tree as ROS publishes it: the URDF, /tf_static and /tf (pinocchio).

Every joint of the URDF is a parent-link -> child-link transform. The fixed joints, and the
movable joints that no joint state drives (none for the iCub's 32 controlled joints), are
constant: ``/tf_static``. The joints the IK (or the simulated robot) drives, and the
floating base (``world`` -> ``root_link``), move: ``/tf`` at each tick. The transforms are
``oMf[parent]^-1 oMf[child]`` of the links' body frames after pinocchio's forward
kinematics, so a viewer that composes them (Foxglove's 3D panel, Rerun's MCAP loader)
puts every link, and its meshes, where the IK had it.

The URDF of ``/robot_description`` refers to its meshes by ``file://`` URIs of the
icub-models install that wrote the log: Rerun's MCAP loader draws only meshes whose
references resolve (``package://`` ones do not), and Foxglove reads ``file://`` too. It
holds the visual geometry only (no ``<collision>``), which is what a viewer draws.
A log moved to a machine without that install shows the link frames without meshes
(docs/log-format.md, "The robot").
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from teleoplog.control.robot import BASE_FRAME, DEFAULT_MODEL, RobotModel
from teleoplog.errors import ModelError

WORLD_FRAME = "world"
PACKAGE_PREFIX = "package://"


@functools.cache
def link_tree(model_name: str = DEFAULT_MODEL) -> LinkTree:
    """The link tree of a robot model, built once per process."""
    return LinkTree(model_name)


@dataclass(frozen=True)
class UrdfJoint:
    """One joint of the URDF: its type and the links it connects."""

    name: str
    kind: str
    parent: str
    child: str


Transform = tuple[str, str, np.ndarray, np.ndarray]
"""(parent frame, child frame, translation xyz, rotation quaternion xyzw)."""


def _package_root(urdf: Path, package: str) -> Path:
    """The folder that holds ``package`` (the ``package://<package>/`` URIs' root)."""
    for parent in urdf.parents:
        if parent.name == package and (parent / "meshes").is_dir():
            return parent
    raise ModelError(f"cannot find the {package} meshes folder above {urdf}")


def resolvable_urdf(urdf: Path, resolve: bool = True) -> str:
    """The URDF for viewers: every ``package://pkg/...`` mesh URI made a ``file://`` URI
    (unless not ``resolve``), and the links' ``<collision>`` geometry left out (Rerun's
    loader draws it over the visual meshes; the IK reads its own URDF from icub-models)."""
    root = ET.parse(urdf).getroot()
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            link.remove(collision)
    text = ET.tostring(root, encoding="unicode") + "\n"
    if not resolve:
        return text
    packages = {m.get("filename", "")[len(PACKAGE_PREFIX):].split("/", 1)[0]
                for m in root.iter("mesh") if m.get("filename", "").startswith(PACKAGE_PREFIX)}
    for package in sorted(packages):
        where = _package_root(urdf, package).resolve().as_uri()
        text = text.replace(f"{PACKAGE_PREFIX}{package}/", f"{where}/")
    return text


class LinkTree:
    """The parent -> child transforms of a robot model's URDF joints."""

    def __init__(self, model_name: str = DEFAULT_MODEL,
                 driven: Sequence[str] | None = None) -> None:
        self.robot = RobotModel(model_name)
        model = self.robot.model
        self.urdf = Path(self.robot.urdf_path)
        root = ET.parse(self.urdf).getroot()
        self.joints = tuple(UrdfJoint(j.get("name", ""), j.get("type", ""),
                                      j.find("parent").get("link", ""),
                                      j.find("child").get("link", ""))
                            for j in root.findall("joint"))
        driven = set(self.robot.joint_names if driven is None else driven)
        self.moving = tuple(j for j in self.joints if j.kind != "fixed" and j.name in driven)
        self.fixed = tuple(j for j in self.joints if j not in self.moving)
        self._frame = {link: model.getFrameId(link, pin.BODY)
                       for j in self.joints for link in (j.parent, j.child)}
        self._frame[BASE_FRAME] = model.getFrameId(BASE_FRAME, pin.BODY)
        self._data = model.createData()

    @functools.cached_property
    def description(self) -> str:
        """The URDF for ``/robot_description``, meshes by ``file://`` URIs."""
        return resolvable_urdf(self.urdf)

    @functools.cached_property
    def package_description(self) -> str:
        """The same URDF with the meshes by their ``package://`` URIs (no machine path)."""
        return resolvable_urdf(self.urdf, resolve=False)

    def _relative(self, joints: Sequence[UrdfJoint]) -> tuple[np.ndarray, np.ndarray]:
        """Translations (K, 3) and quaternions xyzw (K, 4) of ``joints``' parent -> child
        transforms, from the current link placements (pinocchio's ``oMf``)."""
        out = [self._data.oMf[self._frame[j.parent]].actInv(self._data.oMf[self._frame[j.child]])
               for j in joints]
        xyz = np.array([m.translation for m in out]).reshape(len(joints), 3)
        quat = np.array([pin.Quaternion(m.rotation).coeffs() for m in out]).reshape(-1, 4)
        return xyz, quat

    def static_transforms(self) -> list[Transform]:
        """The constant transforms (``/tf_static``), at the joints' value 0."""
        pin.framesForwardKinematics(self.robot.model, self._data, pin.neutral(self.robot.model))
        xyz, quat = self._relative(self.fixed)
        return [(j.parent, j.child, xyz[k], quat[k]) for k, j in enumerate(self.fixed)]

    def placements(self, base_xyz: np.ndarray, base_quat_xyzw: np.ndarray,
                   names: Sequence[str], positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What :meth:`trajectory` gives at one instant, by pinocchio's forward kinematics
        of every frame (the reference the fast path is tested against)."""
        model = self.robot.model
        q = pin.neutral(model)
        q[0:3] = base_xyz
        q[3:7] = np.asarray(base_quat_xyzw) / np.linalg.norm(base_quat_xyzw)
        for name, value in zip(names, positions, strict=True):
            if model.existJointName(name):
                q[model.joints[model.getJointId(name)].idx_q] = value
        pin.framesForwardKinematics(model, self._data, q)
        xyz, quat = self._relative(self.moving)
        return (np.vstack([q[0:3], xyz]), np.vstack([q[3:7], quat]))

    def frame_pairs(self) -> list[tuple[str, str]]:
        """(parent, child) of the moving transforms, in the order of :meth:`trajectory`."""
        return [(WORLD_FRAME, BASE_FRAME)] + [(j.parent, j.child) for j in self.moving]

    @functools.cached_property
    def _joint_factors(self) -> tuple[np.ndarray, ...]:
        """Per moving joint, ``parent -> child = L * rotation(axis, q) * R``: L and R as
        (translation, quaternion) and the unit axis, from pinocchio's model at q = 0, 1."""
        model, data = self.robot.model, self._data
        left_t, left_q, right_t, right_q, axes = [], [], [], [], []
        for joint in self.moving:
            index = model.getJointId(joint.name)
            parent, child = (model.frames[self._frame[joint.parent]],
                             model.frames[self._frame[joint.child]])
            if parent.parentJoint != model.parents[index] or child.parentJoint != index:
                raise ModelError(f"joint {joint.name}: its links are not on its pinocchio "
                                 "joints (a URDF teleoplog cannot lay out as a tree)")
            left = parent.placement.actInv(model.jointPlacements[index])
            q = pin.neutral(model)
            q[model.joints[index].idx_q] = 1.0
            pin.forwardKinematics(model, data, q)
            motion = model.jointPlacements[index].actInv(data.liMi[index])
            axes.append(pin.log3(motion.rotation))  # a unit axis times 1 rad
            left_t.append(left.translation.copy())
            left_q.append(pin.Quaternion(left.rotation).coeffs().copy())
            right_t.append(child.placement.translation.copy())
            right_q.append(pin.Quaternion(child.placement.rotation).coeffs().copy())
        return (np.array(left_t), np.array(left_q), np.array(right_t), np.array(right_q),
                np.array(axes))

    def trajectory(self, base_xyz: np.ndarray, base_quat_xyzw: np.ndarray,
                   names: Sequence[str], positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The moving transforms at T instants (``/tf``): translations (T, K, 3) and
        quaternions xyzw (T, K, 4), K as :meth:`frame_pairs`: world -> root_link (the
        floating base), then every driven joint's parent link -> child link (the joint's
        URDF origin, its rotation by the joint's value, as pinocchio lays them out)."""
        base_xyz = np.asarray(base_xyz, dtype=np.float64).reshape(-1, 3)
        base_quat = np.asarray(base_quat_xyzw, dtype=np.float64).reshape(-1, 4)
        base_quat = base_quat / np.linalg.norm(base_quat, axis=1, keepdims=True)
        positions = np.asarray(positions, dtype=np.float64).reshape(len(base_xyz), -1)
        column = {name: i for i, name in enumerate(names)}
        angles = np.stack([positions[:, column[j.name]] if j.name in column
                           else np.zeros(len(base_xyz)) for j in self.moving], axis=1)
        left_t, left_q, right_t, right_q, axes = self._joint_factors
        half = angles[..., None] / 2  # (T, J, 1)
        turn = np.concatenate([axes * np.sin(half), np.cos(half)], axis=-1)  # (T, J, 4)
        rotation = _quat_mul(_quat_mul(left_q, turn), right_q)
        xyz = left_t + _rotate(left_q, _rotate(turn, right_t))
        return (np.concatenate([base_xyz[:, None], xyz], axis=1),
                np.concatenate([base_quat[:, None], rotation], axis=1))


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of quaternions xyzw (broadcast)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` rotated by unit quaternions ``q`` (xyzw, broadcast)."""
    u, w = q[..., :3], q[..., 3:]
    t = 2 * np.cross(u, v)
    return v + w * t + np.cross(u, t)
