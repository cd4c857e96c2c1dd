"""The tasks of S1: which reference channels drive which rows, with which weights.

Cartesian terms ``f_i = ||J_i qdot - xdot_i||^2``: the two hands' positions (world
frame), the waist height (``root_link`` z) and, not in the paper, com_y. Postural terms
``g_j = ||qdot_j - qdot_j^r||^2``: the 11 posture channels, each named after the iCub
joint it drives, plus every untracked joint pulled weakly toward its home value.
Equalities: both soles' 6D placements (held where they were at reset) and com_x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.control.config import IKConfig
from teleoplog.control.robot import BASE_FRAME, HAND_FRAMES, HOME_JOINTS, RobotModel

POSTURE_WEIGHT_OF: dict[str, str] = {
    "neck_pitch": "neck_weight", "neck_yaw": "neck_weight",
    "torso_pitch": "torso_weight", "torso_roll": "torso_weight", "torso_yaw": "torso_weight",
    "r_shoulder_yaw": "shoulder_yaw_weight", "l_shoulder_yaw": "shoulder_yaw_weight",
    "r_elbow": "elbow_wrist_weight", "l_elbow": "elbow_wrist_weight",
    "r_wrist_prosup": "elbow_wrist_weight", "l_wrist_prosup": "elbow_wrist_weight",
}
"""The IKConfig weight of each posture channel's term g_j."""

CARTESIAN_COST_CHANNELS: tuple[str, ...] = (
    "com_y", "waist_z", "r_hand_x", "r_hand_y", "r_hand_z", "l_hand_x", "l_hand_y", "l_hand_z",
)
"""The channels of the Cartesian cost rows, in row order: REFERENCE_CHANNELS[1:9]."""

HAND_TASK_FRAMES: tuple[str, ...] = (HAND_FRAMES["r"], HAND_FRAMES["l"])
WAIST_FRAME = BASE_FRAME


@dataclass(frozen=True)
class TaskLayout:
    """Index maps and weights of the cost rows, precomputed once per (robot, config).

    ``cartesian_channels``: positions in REFERENCE_CHANNELS of the 8 Cartesian cost rows
    (the slice 1:9, and the posture channels are 9:20, which the IK relies on);
    ``cartesian_row_scale``: sqrt(w) / cartesian_scale of each row. Joint-space arrays
    are in the model's joint order (``q[7:]``, ``v[6:]``, see RobotModel.model_order):
    ``joint_weight`` the weight w_j of each joint's postural term (a posture channel's,
    or the home pull for the untracked joints), ``joint_home`` their home values, and
    ``posture_slots`` where each posture channel (``posture_channels``) goes.
    ``diagonal``: the Hessian's diagonal contribution (postural weights + damping).
    """

    cartesian_channels: np.ndarray
    cartesian_row_scale: np.ndarray
    com_x_channel: int
    posture_channels: np.ndarray
    posture_slots: np.ndarray
    posture_q: np.ndarray
    joint_weight: np.ndarray
    joint_home: np.ndarray
    diagonal: np.ndarray


def build_task_layout(robot: RobotModel, config: IKConfig) -> TaskLayout:
    """The cost's index maps and weights for a robot under a configuration (S1)."""
    channel_position = {c: i for i, c in enumerate(REFERENCE_CHANNELS)}
    weights = [config.com_y_weight, config.waist_height_weight] + [config.hand_weight] * 6
    row_scale = np.sqrt(np.array(weights)) / config.cartesian_scale
    slot = {j: i for i, j in enumerate(robot.model_order)}
    joint_weight = np.full(len(slot), config.home_posture_weight)
    for channel in POSTURE_CHANNELS:
        joint_weight[slot[channel]] = getattr(config, POSTURE_WEIGHT_OF[channel])
    if (REFERENCE_CHANNELS[1:9] != CARTESIAN_COST_CHANNELS
            or REFERENCE_CHANNELS[9:] != POSTURE_CHANNELS):
        raise AssertionError("the IK expects REFERENCE_CHANNELS = com_x, cost rows, postures")
    diagonal = np.full(robot.nv, config.damping)
    diagonal[6:] += joint_weight
    return TaskLayout(
        cartesian_channels=np.array(
            [channel_position[c] for c in CARTESIAN_COST_CHANNELS], dtype=np.intp
        ),
        cartesian_row_scale=row_scale,
        com_x_channel=channel_position["com_x"],
        posture_channels=np.array([channel_position[c] for c in POSTURE_CHANNELS], dtype=np.intp),
        posture_slots=np.array([slot[c] for c in POSTURE_CHANNELS], dtype=np.intp),
        posture_q=np.array([robot.q_index[c] for c in POSTURE_CHANNELS], dtype=np.intp),
        joint_weight=joint_weight,
        joint_home=np.array([HOME_JOINTS[j] for j in robot.model_order]),
        diagonal=diagonal,
    )
