"""Centre-of-mass task: components of the CoM c(q) (S1's com_x equality, the com_y cost)."""

from __future__ import annotations

import numpy as np

from teleoplog.control.kinematics import Kinematics
from teleoplog.control.tasks.base import ChannelTask

AXES = "xyz"


class ComTask(ChannelTask):
    """The CoM's components along world axes, ``x = c(q)[axes]``, ``J = J_com[axes]``.

    S1: ``com_x`` is the equality ``J_com,x qdot = xdot*_com,x``; ``com_y`` (not in the
    paper, which leaves it free) the cost ``w ||(J_com,y qdot - xdot*_com,y) / L||^2``.
    ``axes`` are contiguous ("x", "y", "xy"): the rows are slices, not gathers.
    """

    def __init__(self, axes: str, weight: float) -> None:
        first = AXES.index(axes[0])
        if axes != AXES[first : first + len(axes)]:
            raise ValueError(f"CoM task axes must be contiguous in xyz, got {axes!r}")
        self.axes = slice(first, first + len(axes))
        self.channels = tuple(f"com_{a}" for a in axes)
        self.weight = weight

    def achieved(self, kinematics: Kinematics) -> np.ndarray:
        return kinematics.com[self.axes]

    def jacobian_into(self, kinematics: Kinematics, out: np.ndarray) -> None:
        out[:] = kinematics.com_jacobian[self.axes]

    def update(self, kinematics: Kinematics, jacobian_out: np.ndarray) -> np.ndarray:
        jacobian_out[:] = kinematics.com_jacobian[self.axes]
        return kinematics.com[self.axes]
