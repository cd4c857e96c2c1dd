"""What the simulated robot measures at one control tick."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RobotState:
    """The robot after one tick, in the project's world frame (x forward, y left, z up).

    Joint arrays follow ``joint_names`` (the 32 controlled joints). The base is the
    URDF's ``root_link`` (its own x axis points backward). Foot forces are the floor's
    force on each foot (N, world frame). ``tracking_error`` is command - measured (rad).
    ``effort`` is the servo torque (N m).
    """

    time_ns: int
    joint_names: tuple[str, ...]
    q: np.ndarray
    qdot: np.ndarray
    command: np.ndarray
    effort: np.ndarray
    base_position: np.ndarray
    base_quaternion_xyzw: np.ndarray
    com: np.ndarray
    left_foot_force: np.ndarray
    right_foot_force: np.ndarray
    fallen: bool
    frame_names: tuple[str, ...] = ()
    frame_poses: np.ndarray | None = None
    """(F, 7) poses x y z qx qy qz qw of ``frame_names`` (URDF frames) in the world."""

    @property
    def tracking_error(self) -> np.ndarray:
        """Commanded minus measured joint positions (rad)."""
        return self.command - self.q

    @property
    def foot_normal_forces(self) -> tuple[float, float]:
        """Vertical force under the (left, right) foot (N)."""
        return float(self.left_foot_force[2]), float(self.right_foot_force[2])
