"""The tasks of S1, as objects: which reference channels drive which rows, with which weights.

Cartesian terms ``f_i = w_i ||(J_i qdot - xdot_i) / L||^2``: the two hands' positions
(world frame), the waist height (``root_link`` z) and, not in the paper, com_y
(:class:`FramePositionTask`, :class:`ComTask`). Postural terms ``g_j = w_j (qdot_j -
qdot_j^r)^2``: the 11 posture channels, each named after the iCub joint it drives, plus
every untracked joint pulled weakly toward its home value (:class:`PostureTask`).
Equalities: both soles' 6D placements, held where they were at reset
(:class:`ContactTask`), and com_x (a :class:`ComTask` used as an equality).

Every task names its channels; the IK finds their positions in the reference vector by
name, once, at construction (no row is tied to the order of REFERENCE_CHANNELS).
"""

from __future__ import annotations

from dataclasses import dataclass

from teleoplog.channels import POSTURE_CHANNELS
from teleoplog.control.config import IKConfig
from teleoplog.control.robot import BASE_FRAME, HAND_FRAMES, HOME_JOINTS, SOLE_FRAMES, RobotModel
from teleoplog.control.tasks.base import ChannelTask
from teleoplog.control.tasks.com import ComTask
from teleoplog.control.tasks.contact import ContactTask
from teleoplog.control.tasks.frame import FramePositionTask
from teleoplog.control.tasks.posture import PostureTask

POSTURE_WEIGHT_OF: dict[str, str] = {
    "neck_pitch": "neck_weight", "neck_yaw": "neck_weight",
    "torso_pitch": "torso_weight", "torso_roll": "torso_weight", "torso_yaw": "torso_weight",
    "r_shoulder_yaw": "shoulder_yaw_weight", "l_shoulder_yaw": "shoulder_yaw_weight",
    "r_elbow": "elbow_wrist_weight", "l_elbow": "elbow_wrist_weight",
    "r_wrist_prosup": "elbow_wrist_weight", "l_wrist_prosup": "elbow_wrist_weight",
}
"""The IKConfig weight of each posture channel's term g_j."""

HAND_TASK_FRAMES: tuple[str, ...] = (HAND_FRAMES["r"], HAND_FRAMES["l"])
WAIST_FRAME = BASE_FRAME


@dataclass(frozen=True)
class S1Tasks:
    """The task set of S1: cost terms, the postural term, equalities, contacts.

    ``equalities`` are channel tasks held exactly (com_x; each one's ``weight`` is that of
    its cost term once relaxed); ``contacts`` are frames held where they were at reset.
    """

    costs: tuple[ChannelTask, ...]
    posture: PostureTask
    equalities: tuple[ChannelTask, ...]
    contacts: tuple[ContactTask, ...]

    @property
    def channels(self) -> tuple[str, ...]:
        """Every channel the tasks track: equalities', costs', then the posture's."""
        return (
            *(c for t in self.equalities for c in t.channels),
            *(c for t in self.costs for c in t.channels),
            *self.posture.channels,
        )

    @property
    def frames(self) -> tuple[str, ...]:
        """The frames the tasks read."""
        tasks = (*self.costs, *self.equalities)
        return tuple(dict.fromkeys(
            [t.frame for t in tasks if isinstance(t, FramePositionTask)]
            + [c.frame for c in self.contacts]
        ))


def s1_tasks(robot: RobotModel, config: IKConfig) -> S1Tasks:
    """S1's tasks for a robot under a configuration (weights from the config, App. I-B)."""
    hand_channels = {side: tuple(f"{side}_hand_{a}" for a in "xyz") for side in "rl"}
    costs = (
        ComTask("y", config.com_y_weight),
        FramePositionTask(WAIST_FRAME, "z", config.waist_height_weight, ("waist_z",)),
        *(FramePositionTask(HAND_FRAMES[s], "xyz", config.hand_weight, hand_channels[s])
          for s in "rl"),
    )
    posture = PostureTask(
        robot, {c: getattr(config, POSTURE_WEIGHT_OF[c]) for c in POSTURE_CHANNELS},
        config.home_posture_weight, HOME_JOINTS,
    )
    equalities = (ComTask("x", config.relaxed_com_x_weight),)
    contacts = (ContactTask(SOLE_FRAMES["l"]), ContactTask(SOLE_FRAMES["r"]))
    return S1Tasks(costs, posture, equalities, contacts)


__all__ = [
    "HAND_TASK_FRAMES", "POSTURE_WEIGHT_OF", "WAIST_FRAME", "ChannelTask", "ComTask",
    "ContactTask", "FramePositionTask", "PostureTask", "S1Tasks", "s1_tasks",
]
