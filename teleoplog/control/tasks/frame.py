"""Frame position task: a frame's world position (S1's hand terms and the waist height)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from teleoplog.control.kinematics import LOCAL_WORLD_ALIGNED, Kinematics
from teleoplog.control.tasks.base import ChannelTask
from teleoplog.control.tasks.com import AXES


class FramePositionTask(ChannelTask):
    """Components of a frame's origin in the world, ``x = p_frame(q)[axes]``.

    ``J`` is the translational part of the frame's Jacobian in the frame-origin,
    world-aligned frame (pinocchio's LOCAL_WORLD_ALIGNED): ``pdot = J qdot``. S1's terms
    ``f_i = w ||(J qdot - xdot*) / L||^2`` for the hands (x, y, z; w = 1) and the waist
    height (``root_link`` z; w = 0.65). The orientation is not tracked (the paper tracks
    positions only). ``axes`` are contiguous in xyz; ``channels`` default to
    ``{name}_{axis}``.
    """

    def __init__(
        self, frame: str, axes: str, weight: float, channels: tuple[str, ...] | None = None
    ) -> None:
        first = AXES.index(axes[0])
        if axes != AXES[first : first + len(axes)]:
            raise ValueError(f"frame task axes must be contiguous in xyz, got {axes!r}")
        self.frame = frame
        self.axes = slice(first, first + len(axes))
        self.channels = channels if channels is not None else tuple(f"{frame}_{a}" for a in axes)
        if len(self.channels) != len(axes):
            raise ValueError(
                f"frame task on {frame}: {len(axes)} axes, {len(self.channels)} channels"
            )
        self.weight = weight
        self._index = -1
        self._frame_id = -1

    def bind(self, kinematics: Kinematics) -> None:
        self._index = kinematics.frame_index(self.frame)
        self._frame_id = kinematics.frame_ids[self._index]

    def achieved(self, kinematics: Kinematics) -> np.ndarray:
        return kinematics.placements[self._index].translation[self.axes]

    def jacobian_into(self, kinematics: Kinematics, out: np.ndarray) -> None:
        out[:] = pin.getFrameJacobian(
            kinematics.model, kinematics.data, self._frame_id, LOCAL_WORLD_ALIGNED
        )[self.axes]

    def update(self, kinematics: Kinematics, jacobian_out: np.ndarray) -> np.ndarray:
        jacobian_out[:] = pin.getFrameJacobian(
            kinematics.model, kinematics.data, self._frame_id, LOCAL_WORLD_ALIGNED
        )[self.axes]
        return kinematics.placements[self._index].translation[self.axes]
