"""Contact task: a frame held at a placement (S1's sole equalities)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from teleoplog.control.kinematics import LOCAL, Kinematics


class ContactTask:
    """A frame's 6D placement held where it was: ``J_frame qdot = (gain / dt) log6(T^-1 T*)``.

    ``T`` is the frame's placement, ``T*`` the held one (:meth:`hold`, at the IK's reset);
    the error ``log6(T^-1 T*)`` (a twist in the frame, pinocchio's ``log6``) and the
    Jacobian are in the LOCAL frame. S1's six equality rows per sole; ``gain`` is the
    constraint gain, so the drift is corrected by that fraction per tick.
    """

    rows = 6

    def __init__(self, frame: str) -> None:
        self.frame = frame
        self.target = pin.SE3.Identity()
        self._index = -1
        self._frame_id = -1

    def bind(self, kinematics: Kinematics) -> None:
        """Find the frame in ``kinematics`` (once, at construction)."""
        self._index = kinematics.frame_index(self.frame)
        self._frame_id = kinematics.frame_ids[self._index]

    def hold(self, kinematics: Kinematics) -> None:
        """Hold the frame where it is now."""
        self.target = kinematics.placements[self._index].copy()

    def update(self, kinematics: Kinematics, A_rows: np.ndarray, error_out: np.ndarray) -> None:
        """Write the frame's LOCAL Jacobian (6 x nv) into ``A_rows``, its error
        ``log6(T^-1 T*)`` into ``error_out``: the equality is ``J qdot = rate error`` with
        ``rate`` the constraint gain / dt."""
        A_rows[:] = pin.getFrameJacobian(kinematics.model, kinematics.data, self._frame_id, LOCAL)
        error_out[:] = pin.log6(kinematics.placements[self._index].actInv(self.target)).vector

    def __repr__(self) -> str:
        return f"ContactTask({self.frame})"
