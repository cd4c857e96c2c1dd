"""Joint limits of S1's inequalities: velocity bounds and position limits as velocity bounds.

The iCub URDFs' upper-body velocity limits are placeholders (50000 rad/s), so the
controller uses realistic values close to what iCub's motor firmware allows for
position-direct control. The legs keep the URDF's values (5.1-7.64 rad/s), capped.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

UPPER_BODY_VELOCITY_LIMITS: dict[str, float] = {
    "torso_pitch": 1.5, "torso_roll": 1.5, "torso_yaw": 1.5,
    "neck_pitch": 2.0, "neck_roll": 2.0, "neck_yaw": 2.0,
} | {
    f"{side}_{joint}": limit
    for side in ("l", "r")
    for joint, limit in (
        ("shoulder_pitch", 2.5), ("shoulder_roll", 2.5), ("shoulder_yaw", 2.5),
        ("elbow", 3.0), ("wrist_prosup", 3.0), ("wrist_pitch", 3.0), ("wrist_yaw", 3.0),
    )
}
"""Velocity bounds (rad/s) of the torso, neck and arms, replacing the URDF placeholders."""

CONTROL_POSITION_LIMITS: dict[str, tuple[float | None, float | None]] = {
    "l_knee": (None, -0.1), "r_knee": (None, -0.1),
}
"""(lower, upper) position limits (rad) tighter than the URDF's, None keeping the URDF's.

The knees stop 0.1 rad short of straight: the URDF lets them reach +0.07 rad, across the
straight-leg singularity, where the waist height's Jacobian changes sign and the IK chatters.
"""

LEG_VELOCITY_CAP = 5.0
"""Upper cap (rad/s) on the legs' URDF velocity limits."""

PLACEHOLDER_VELOCITY = 1000.0
"""A URDF velocity limit above this (rad/s) is taken as a placeholder, not a real bound."""


def velocity_limits(joint_names: Sequence[str], urdf_limits: Mapping[str, float]) -> np.ndarray:
    """Velocity bound (rad/s) of each joint: the table above, else the URDF's value, capped."""
    limits = []
    for joint in joint_names:
        if joint in UPPER_BODY_VELOCITY_LIMITS:
            limits.append(UPPER_BODY_VELOCITY_LIMITS[joint])
            continue
        urdf = float(urdf_limits.get(joint, 0.0))
        if not 0.0 < urdf < PLACEHOLDER_VELOCITY:
            urdf = LEG_VELOCITY_CAP
        limits.append(min(urdf, LEG_VELOCITY_CAP))
    return np.array(limits, dtype=np.float64)


def position_limits(
    joint_names: Sequence[str], urdf_lower: np.ndarray, urdf_upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The URDF position limits with :data:`CONTROL_POSITION_LIMITS` applied."""
    lower, upper = np.array(urdf_lower, dtype=np.float64), np.array(urdf_upper, dtype=np.float64)
    for i, joint in enumerate(joint_names):
        low, high = CONTROL_POSITION_LIMITS.get(joint, (None, None))
        if low is not None:
            lower[i] = max(lower[i], low)
        if high is not None:
            upper[i] = min(upper[i], high)
    return lower, upper


class JointVelocityBoxes:
    """Box on the joint velocities for one step of ``dt`` (S1's ``A qdot <= b`` part).

    ``max(-vmax, gain (q_min - q) / dt) <= qdot <= min(vmax, gain (q_max - q) / dt)``:
    the velocity bound and the position limit, approached geometrically (``gain`` of the
    remaining distance per step). A joint already outside its limits is allowed to move
    back at full speed, so the box is never empty. The limits are fixed at construction;
    :meth:`fill` writes a step's bounds into preallocated arrays without temporaries
    (the IK calls it every tick).
    """

    def __init__(
        self, lower: np.ndarray, upper: np.ndarray, velocity_limit: np.ndarray
    ) -> None:
        self._lower = np.array(lower, dtype=np.float64)
        self._upper = np.array(upper, dtype=np.float64)
        self._velocity_limit = np.array(velocity_limit, dtype=np.float64)
        self._negative_velocity_limit = -self._velocity_limit

    def fill(
        self, joint_positions: np.ndarray, dt: float, gain: float,
        out_lower: np.ndarray, out_upper: np.ndarray,
    ) -> None:
        """Write the lower and upper velocity bounds for one step of ``dt``."""
        rate = gain / dt
        np.subtract(self._lower, joint_positions, out=out_lower)
        np.multiply(out_lower, rate, out=out_lower)
        np.maximum(out_lower, self._negative_velocity_limit, out=out_lower)
        np.minimum(out_lower, self._velocity_limit, out=out_lower)
        np.subtract(self._upper, joint_positions, out=out_upper)
        np.multiply(out_upper, rate, out=out_upper)
        np.minimum(out_upper, self._velocity_limit, out=out_upper)
        np.maximum(out_upper, out_lower, out=out_upper)

