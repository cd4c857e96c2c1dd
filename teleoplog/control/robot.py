"""The iCub kinematic model: an icub-models URDF on a pinocchio free-flyer (Appendix I-A).

The 32 controlled joints (no fingers, no eyes) are addressed by name. The world frame is
the project's: origin on the ground midway between the soles, x forward, y left, z up.
iCub's ``root_link`` has x pointing backward, so the home configuration places the
free-flyer base with a yaw of pi (generically: the rotation that makes the soles' frames
the world's) and at the height that puts the soles at z = 0.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import icub_models
import numpy as np
import pinocchio as pin

from teleoplog.control.limits import position_limits, velocity_limits
from teleoplog.control.support_polygon import SupportPolygon, foot_footprint, polygon_from_points
from teleoplog.errors import ConfigError, ModelError
from teleoplog.home import CONTROLLED_JOINTS, HOME_JOINTS

DEFAULT_MODEL = "iCubGazeboV2_7"
"""The icub-models robot used when none is named."""

BASE_FRAME = "root_link"
HAND_FRAMES = {"r": "r_hand", "l": "l_hand"}
SOLE_FRAMES = {"l": "l_sole", "r": "r_sole"}
FOOT_LINKS = {"l": "l_foot", "r": "r_foot"}
HEAD_FRAME = "head"
REPORTED_FRAMES: tuple[str, ...] = ("root_link", "r_hand", "l_hand", "head", "l_sole", "r_sole")
"""The frames whose placements each IK result reports."""


def available_models() -> tuple[str, ...]:
    """Names of the robots icub-models ships (not all are whole humanoids)."""
    return tuple(sorted(icub_models.get_robot_names()))


@functools.cache
def urdf_effort_limits(name: str = DEFAULT_MODEL) -> dict[str, float]:
    """The URDF's effort limit (N m) of each controlled joint, as pinocchio reads it
    (``model.effortLimit``): the one source of the effort limits (the simulator's servos
    take theirs from here)."""
    if name not in available_models():
        raise ConfigError(f"unknown robot model {name!r}")
    try:
        model = pin.buildModelFromUrdf(str(icub_models.get_model_file(name)))
    except (RuntimeError, ValueError) as error:
        raise ModelError(f"cannot load the URDF of {name}: {error}") from error
    return {
        joint: float(model.effortLimit[model.idx_vs[model.getJointId(joint)]])
        for joint in CONTROLLED_JOINTS if model.existJointName(joint)
    }


class RobotModel:
    """An iCub from icub-models on a free-flyer, with the 32 controlled joints by name.

    ``model``/``data`` are the pinocchio objects (nq = 39, nv = 38 for the iCub v2.x
    models). ``q_index``/``v_index`` map a joint name to its index in q and in v; the
    arrays ``q_indices``/``v_indices`` do the same in the order of ``joint_names``.
    """

    def __init__(self, name: str = DEFAULT_MODEL) -> None:
        names = available_models()
        if name not in names:
            raise ConfigError(f"unknown robot model {name!r}; icub-models has: {', '.join(names)}")
        self.name = name
        self.urdf_path = str(icub_models.get_model_file(name))
        try:
            self.model: pin.Model = pin.buildModelFromUrdf(
                self.urdf_path, pin.JointModelFreeFlyer()
            )
        except (RuntimeError, ValueError) as error:
            raise ModelError(f"cannot load the URDF of {name}: {error}") from error
        missing = [j for j in CONTROLLED_JOINTS if not self.model.existJointName(j)]
        if missing:
            raise ModelError(f"robot model {name} lacks controlled joints: {', '.join(missing)}")
        for frame in REPORTED_FRAMES:
            if not self.model.existFrame(frame):
                raise ModelError(f"robot model {name} lacks the frame {frame!r}")
        self.data: pin.Data = self.model.createData()
        self.joint_names: tuple[str, ...] = CONTROLLED_JOINTS
        self.nq: int = self.model.nq
        self.nv: int = self.model.nv
        joint_ids = [self.model.getJointId(j) for j in CONTROLLED_JOINTS]
        self.q_index: dict[str, int] = {
            j: int(self.model.idx_qs[i]) for j, i in zip(CONTROLLED_JOINTS, joint_ids, strict=True)
        }
        self.v_index: dict[str, int] = {
            j: int(self.model.idx_vs[i]) for j, i in zip(CONTROLLED_JOINTS, joint_ids, strict=True)
        }
        self.q_indices = np.array([self.q_index[j] for j in CONTROLLED_JOINTS], dtype=np.intp)
        self.v_indices = np.array([self.v_index[j] for j in CONTROLLED_JOINTS], dtype=np.intp)
        order = np.argsort(self.v_indices)
        self.model_order: tuple[str, ...] = tuple(CONTROLLED_JOINTS[i] for i in order)
        """The controlled joints in pinocchio's order: ``q[7:]`` and ``v[6:]``."""
        if not (
            self.nq == 7 + len(CONTROLLED_JOINTS) and self.nv == 6 + len(CONTROLLED_JOINTS)
            and np.array_equal(self.v_indices[order], np.arange(6, self.nv))
            and np.array_equal(self.q_indices, self.v_indices + 1)
        ):
            raise ModelError(
                f"robot model {name} has joints beyond the 32 controlled one-dof joints"
            )
        self.urdf_lower_position_limits = self.model.lowerPositionLimit[self.q_indices].copy()
        self.urdf_upper_position_limits = self.model.upperPositionLimit[self.q_indices].copy()
        self.lower_position_limits, self.upper_position_limits = position_limits(
            CONTROLLED_JOINTS, self.urdf_lower_position_limits, self.urdf_upper_position_limits
        )
        urdf_velocity = dict(
            zip(CONTROLLED_JOINTS, self.model.velocityLimit[self.v_indices], strict=True)
        )
        self.velocity_limits = velocity_limits(CONTROLLED_JOINTS, urdf_velocity)
        self.total_mass = float(pin.computeTotalMass(self.model))
        self._home = self._place_on_ground(self._joints_to_q(HOME_JOINTS))

    # -- configurations ------------------------------------------------------------------

    def _joints_to_q(self, joints: Mapping[str, float]) -> np.ndarray:
        q = pin.neutral(self.model)
        unknown = [j for j in joints if j not in self.q_index]
        if unknown:
            raise ConfigError(f"not controlled joints of {self.name}: {', '.join(unknown)}")
        for joint, value in joints.items():
            q[self.q_index[joint]] = value
        return q

    def _place_on_ground(self, q: np.ndarray) -> np.ndarray:
        """Move the base so that the soles' frames are the world's: yaw, midway, z = 0."""
        q = q.copy()
        q[:7] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        soles = [self.frame_placement(q, SOLE_FRAMES[s]) for s in ("l", "r")]
        u, _, vt = np.linalg.svd(soles[0].rotation + soles[1].rotation)
        base_rotation = (u @ vt).T  # the inverse of the soles' mean orientation
        midpoint = base_rotation @ (0.5 * (soles[0].translation + soles[1].translation))
        q[:3] = -midpoint
        q[3:7] = pin.Quaternion(base_rotation).normalized().coeffs()
        return q

    def home_configuration(self) -> np.ndarray:
        """q (nq) of HOME_JOINTS with the base placed so the soles are the world frame."""
        return self._home.copy()

    def configuration(self, joints: Mapping[str, float], on_ground: bool = True) -> np.ndarray:
        """q from joint values by name (others at 0); placed on the ground unless told."""
        q = self._joints_to_q(joints)
        return self._place_on_ground(q) if on_ground else q

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """The 32 controlled joint positions of q, in the order of ``joint_names``."""
        return np.asarray(q)[self.q_indices]

    def joint_position_map(self, q: np.ndarray) -> dict[str, float]:
        """The controlled joint positions of q by name."""
        return {j: float(q[i]) for j, i in self.q_index.items()}

    # -- kinematics ----------------------------------------------------------------------

    def frame_id(self, frame: str) -> int:
        """pinocchio's frame index; ModelError for a frame the model does not have."""
        if not self.model.existFrame(frame):
            raise ModelError(f"robot model {self.name} has no frame {frame!r}")
        return int(self.model.getFrameId(frame))

    def frame_placement(self, q: np.ndarray, frame: str) -> pin.SE3:
        """World placement of a frame at q (runs forward kinematics)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_id(frame)].copy()

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        """World position (3,) of a frame at q."""
        return self.frame_placement(q, frame).translation.copy()

    def frame_pose(self, q: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose of a frame at q as (xyz, quaternion xyzw)."""
        placement = self.frame_placement(q, frame)
        return placement.translation.copy(), pin.Quaternion(placement.rotation).coeffs().copy()

    def center_of_mass(self, q: np.ndarray) -> np.ndarray:
        """World position (3,) of the whole-body centre of mass at q."""
        return np.array(pin.centerOfMass(self.model, self.data, q))

    def foot_corners(self, q: np.ndarray) -> np.ndarray:
        """World corners (8 x 3) of both feet's footprints at q (left foot first)."""
        corners = []
        for side in ("l", "r"):
            sole = self.frame_placement(q, SOLE_FRAMES[side])
            if self.model.existFrame(FOOT_LINKS[side]):
                foot = self.frame_placement(q, FOOT_LINKS[side])
                sole_from_foot = sole.actInv(foot)
            else:
                sole_from_foot = pin.SE3.Identity()
            local = foot_footprint(self.urdf_path, FOOT_LINKS[side], sole_from_foot)
            corners.append((sole.rotation @ local.T).T + sole.translation)
        return np.vstack(corners)

    def support_polygon(self, q: np.ndarray) -> SupportPolygon:
        """Convex hull of both feet's footprints on the ground at q (double support)."""
        return polygon_from_points(self.foot_corners(q)[:, :2])
