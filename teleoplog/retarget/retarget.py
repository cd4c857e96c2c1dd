"""Human motion to robot references on REFERENCE_CHANNELS (Appendix I-C, S2).

- Postures (S2): ``q_R(t) = q_0R + s (q_H(t) - q_0H)`` per mapped joint, q_0R the robot's
  home value, s = +-1 the sign that maps the operator's geometric angle onto the iCub
  joint (from the robot model), clipped to the robot's position limits.
- Hands: ``robot hand = robot home hand + 0.4 (human hand - human initial hand)``,
  displacements expressed in the robot's world frame; waist height likewise (same scale).
- Centre of mass: the normalised offset ``o`` along the feet line and the orthogonal
  displacement normalised by the maximum forward/backward displacement, rebuilt on the
  robot's feet; by default relative to the first sample (the robot starts at its home
  CoM, as S2 does for joints), and kept inside the robot's shrunk support polygon.

Frames: the Xsens world is z up; the robot's x (forward) is the operator's initial
facing direction, the heading of the Pelvis segment's x axis at the first sample.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.control.ik import achieved_reference
from teleoplog.control.robot import SOLE_FRAMES, RobotModel
from teleoplog.errors import ConfigError, ModelError
from teleoplog.retarget.com import feet_offsets, human_center_of_mass, normalised_displacement
from teleoplog.retarget.human import HumanMotion
from teleoplog.retarget.human_posture import human_joint_angles

END_EFFECTOR_SCALE = 0.4
"""The paper's fixed scaling of the end-effectors' translations (App. I-C)."""

COM_ANCHORS = ("initial", "absolute")


@dataclass(frozen=True)
class RetargetConfig:
    """Parameters of the retargeting (App. I-C); the defaults are the paper's or documented.

    ``hand_scale``/``waist_scale``: translation scalings (the paper's 0.4 for both).
    ``human_com_forward_max``/``backward_max``: the operator's maximum CoM displacement
    in front of / behind the line between the ankles (m): about the balls of the feet and
    the heels. ``support_margin``: the robot's support polygon is shrunk by this (m), as
    in the IK. ``com_anchor``: "initial" rebuilds the CoM relative to the first sample
    (the robot starts at its home CoM), "absolute" uses the offsets as they are.
    ``posture_limit_margin``: postures are kept this far (rad) inside the joint limits.
    """

    hand_scale: float = END_EFFECTOR_SCALE
    waist_scale: float = END_EFFECTOR_SCALE
    human_com_forward_max: float = 0.16
    human_com_backward_max: float = 0.06
    support_margin: float = 0.02
    com_anchor: str = "initial"
    posture_limit_margin: float = 0.02

    def __post_init__(self) -> None:
        for name in ("hand_scale", "waist_scale", "human_com_forward_max",
                     "human_com_backward_max"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"retarget {name} must be > 0, got {value}")
        for name in ("support_margin", "posture_limit_margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigError(f"retarget {name} must be >= 0, got {value}")
        if self.com_anchor not in COM_ANCHORS:
            raise ConfigError(
                f"retarget com_anchor must be one of {', '.join(COM_ANCHORS)}, "
                f"got {self.com_anchor!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain dict, for the provenance metadata of output logs."""
        return asdict(self)


@dataclass(frozen=True)
class ReferenceTrajectory:
    """Robot references: ``values`` float64[T, len(channels)] at ``stamps_ns`` int64[T]."""

    stamps_ns: np.ndarray
    channels: tuple[str, ...]
    values: np.ndarray

    def channel(self, name: str) -> np.ndarray:
        """The T values of one channel."""
        return self.values[:, self.channels.index(name)]


def heading_rotation(motion: HumanMotion) -> np.ndarray:
    """The rotation (3 x 3) from the Xsens world to the robot's: yaw of the initial heading."""
    pelvis = Rotation.from_quat(motion.orientation("Pelvis")[0], scalar_first=True)
    forward = pelvis.apply([1.0, 0.0, 0.0])
    if math.hypot(forward[0], forward[1]) < 1e-6:
        raise ConfigError("the operator's initial pelvis heading is vertical, cannot face it")
    yaw = math.atan2(forward[1], forward[0])
    return Rotation.from_euler("z", -yaw).as_matrix()


def posture_signs(robot: RobotModel) -> dict[str, float]:
    """The sign mapping each operator angle onto its iCub joint, from the model at home.

    Torso and neck: the joint axis projected on the world axis of the angle (pitch y,
    roll x, yaw z). Shoulder yaw and wrist prosupination: the axis projected on the
    limb's distal direction. Elbow: whether the joint flexes the arm (finite difference).
    """
    q = robot.home_configuration()
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)

    def axis(joint: str) -> np.ndarray:
        column = pin.getJointJacobian(model, data, model.getJointId(joint), pin.WORLD)
        return column[3:, robot.v_index[joint]]

    def origin(joint: str) -> np.ndarray:
        return data.oMi[model.getJointId(joint)].translation.copy()

    signs: dict[str, float] = {}
    world_axis = {"pitch": np.array([0.0, 1.0, 0.0]), "roll": np.array([1.0, 0.0, 0.0]),
                  "yaw": np.array([0.0, 0.0, 1.0])}
    for part in ("torso", "neck"):
        for rotation, direction in world_axis.items():
            signs[f"{part}_{rotation}"] = float(axis(f"{part}_{rotation}") @ direction)
    for side in ("r", "l"):
        shoulder, elbow = origin(f"{side}_shoulder_yaw"), origin(f"{side}_elbow")
        wrist = data.oMf[robot.frame_id(f"{side}_hand")].translation.copy()
        upper = (elbow - shoulder) / np.linalg.norm(elbow - shoulder)
        fore = (wrist - elbow) / np.linalg.norm(wrist - elbow)
        signs[f"{side}_shoulder_yaw"] = float(axis(f"{side}_shoulder_yaw") @ upper)
        signs[f"{side}_wrist_prosup"] = float(axis(f"{side}_wrist_prosup") @ fore)
        signs[f"{side}_elbow"] = _flexion_sign(robot, q, side)
    for channel, value in signs.items():
        if abs(value) < 0.5:
            raise ModelError(f"robot model {robot.name}: cannot map {channel} (axis {value:.2f})")
        signs[channel] = math.copysign(1.0, value)
    return signs


def _flexion_sign(robot: RobotModel, q: np.ndarray, side: str) -> float:
    def flexion(configuration: np.ndarray) -> float:
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, configuration)
        joints = [data.oMi[robot.model.getJointId(f"{side}_{j}")].translation
                  for j in ("shoulder_yaw", "elbow")]
        wrist = data.oMf[robot.frame_id(f"{side}_hand")].translation
        upper, fore = joints[1] - joints[0], wrist - joints[1]
        return math.acos(float(upper @ fore / np.linalg.norm(upper) / np.linalg.norm(fore)))

    bent = q.copy()
    bent[robot.q_index[f"{side}_elbow"]] += 1e-3
    return math.copysign(1.0, flexion(bent) - flexion(q))


def retarget(
    human: HumanMotion, robot: RobotModel | None = None, config: RetargetConfig | None = None
) -> ReferenceTrajectory:
    """The robot references (T x 20, REFERENCE_CHANNELS) of a human motion (App. I-C, S2)."""
    robot = robot if robot is not None else RobotModel()
    config = config if config is not None else RetargetConfig()
    q_home = robot.home_configuration()
    home = dict(zip(REFERENCE_CHANNELS, achieved_reference(robot, q_home), strict=True))
    to_robot = heading_rotation(human)
    values = np.empty((len(human), len(REFERENCE_CHANNELS)))
    column = {c: i for i, c in enumerate(REFERENCE_CHANNELS)}

    # Hands and waist height: home + scale * displacement since the first sample.
    for side, segment in (("r", "RightHand"), ("l", "LeftHand")):
        hand = human.position(segment)
        moved = (hand - hand[0]) @ to_robot.T
        for k, axis in enumerate("xyz"):
            channel = f"{side}_hand_{axis}"
            values[:, column[channel]] = home[channel] + config.hand_scale * moved[:, k]
    pelvis_z = human.position("Pelvis")[:, 2]
    values[:, column["waist_z"]] = home["waist_z"] + config.waist_scale * (pelvis_z - pelvis_z[0])

    # Centre of mass: normalised offset along and across the feet line (App. I-C).
    values[:, [column["com_x"], column["com_y"]]] = _retarget_com(
        human, robot, q_home, to_robot, config, np.array([home["com_x"], home["com_y"]])
    )

    # Postures (S2), clipped into the joint limits.
    angles = human_joint_angles(human)
    signs = posture_signs(robot)
    limits = dict(zip(robot.joint_names, zip(robot.lower_position_limits,
                                             robot.upper_position_limits, strict=True),
                      strict=True))
    for channel in POSTURE_CHANNELS:
        angle = angles[channel]
        posture = home[channel] + signs[channel] * (angle - angle[0])
        lower, upper = limits[channel]
        margin = min(config.posture_limit_margin, 0.25 * (upper - lower))
        values[:, column[channel]] = np.clip(posture, lower + margin, upper - margin)
    if not np.all(np.isfinite(values)):
        raise ConfigError("retargeting produced non-finite references (degenerate human pose)")
    return ReferenceTrajectory(human.stamps_ns.copy(), REFERENCE_CHANNELS, values)


def _retarget_com(
    human: HumanMotion, robot: RobotModel, q_home: np.ndarray, to_robot: np.ndarray,
    config: RetargetConfig, home_com: np.ndarray,
) -> np.ndarray:
    """(T x 2) robot CoM ground projections from the operator's offsets."""
    forward = to_robot.T @ np.array([1.0, 0.0, 0.0])  # the robot's x in the Xsens world
    com = human_center_of_mass(human)
    offset, displacement = feet_offsets(
        com, human.position("LeftFoot"), human.position("RightFoot"), forward
    )
    offset = np.clip(offset, 0.0, 1.0)
    across = normalised_displacement(
        displacement, config.human_com_forward_max, config.human_com_backward_max
    )
    left = robot.frame_position(q_home, SOLE_FRAMES["l"])[:2]
    right = robot.frame_position(q_home, SOLE_FRAMES["r"])[:2]
    polygon = robot.support_polygon(q_home).shrunk(config.support_margin)
    if not polygon.is_valid():
        raise ConfigError(f"support margin {config.support_margin} m is larger than the feet")
    line = right - left
    normal = np.array([-line[1], line[0]]) / np.linalg.norm(line)
    if normal[0] < 0.0:
        normal = -normal
    reach = polygon.vertices @ normal - left @ normal
    forward_max, backward_max = float(reach.max()), float(-reach.min())
    robot_across = np.where(across >= 0.0, across * forward_max, across * backward_max)
    rebuilt = left + offset[:, None] * line + robot_across[:, None] * normal
    if config.com_anchor == "initial":
        rebuilt = home_com + (rebuilt - rebuilt[0])
    # Inside the shrunk polygon (its bounding box: the hull of two side-by-side feet).
    lower, upper = polygon.vertices.min(axis=0), polygon.vertices.max(axis=0)
    return np.clip(rebuilt, lower, upper)
