"""The kinematic state the IK's tasks and limits read, computed once per tick.

One :class:`Kinematics` is shared by a :class:`~teleoplog.control.ik.WholeBodyIK` and its
tasks: the IK calls :meth:`Kinematics.update` once per tick, the tasks read its fields
(no task recomputes a frame placement, a Jacobian of the CoM or the CoM itself).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from teleoplog.control.robot import RobotModel

LOCAL_WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
LOCAL = pin.ReferenceFrame.LOCAL


class Kinematics:
    """q, the CoM, its Jacobian and the placements of the used frames, at one tick.

    ``frame_names`` are the frames whose placements are updated per tick (in that order in
    ``placements``); a task finds its frame's position once, with :meth:`frame_index`.
    ``jacobianCenterOfMass`` with q runs the forward kinematics and fills the joint
    Jacobians (``data.J``) as ``computeJointJacobians`` would, to the bit, so that a
    frame's Jacobian is then only a read (``pin.getFrameJacobian``).
    """

    __slots__ = (
        "model", "data", "frame_names", "frame_ids", "q", "com", "com_jacobian", "placements",
        "_models", "_datas", "_data_com",
    )

    def __init__(self, robot: RobotModel, frame_names: Sequence[str]) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.frame_names: tuple[str, ...] = tuple(frame_names)
        self.frame_ids: tuple[int, ...] = tuple(robot.frame_id(f) for f in self.frame_names)
        self._models = (self.model,) * len(self.frame_ids)  # the arguments of one update each
        self._datas = (self.data,) * len(self.frame_ids)
        self._data_com = self.data.com[0]  # a live view of the CoM in data
        self.q = np.zeros(robot.nq)
        self.com = np.zeros(3)
        self.com_jacobian = np.zeros((3, robot.nv))
        self.placements: tuple[pin.SE3, ...] = ()

    def frame_index(self, frame: str) -> int:
        """The position of ``frame`` in ``frame_names`` and ``placements``."""
        return self.frame_names.index(frame)

    def update(self, q: np.ndarray) -> None:
        """Forward kinematics of q: placements, CoM and its Jacobian (the joint Jacobians)."""
        self.q = q
        model, data = self.model, self.data
        self.com_jacobian = pin.jacobianCenterOfMass(model, data, q, True)
        self.placements = tuple(
            map(pin.updateFramePlacement, self._models, self._datas, self.frame_ids)
        )
        self.com = self._data_com.copy()
