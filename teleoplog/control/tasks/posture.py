"""Postural task: S1's terms g_j on the joint velocities, and the pull of the others home."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from teleoplog.control.robot import RobotModel


class PostureTask:
    """``sum_j w_j (qdot_j - qdot_j^r)^2`` over every controlled joint (S1's g_j).

    The posture channels are each named after the joint they drive (``qdot_j^r`` their
    reference velocity ``xdot*``, as for any channel task); every other controlled joint is
    pulled toward its home value with ``qdot_j^r = gain (q_home - q_j) / dt`` and the weight
    ``home_weight`` (not in the paper: it keeps the untracked joints from drifting).

    In the QP's terms, with the joint velocities ``v[6:]`` in the model's order: the
    Hessian's diagonal gets ``w_j`` (:attr:`diagonal`), the linear term ``-w_j qdot_j^r``
    (:meth:`add_to_linear`). ``x = q[joint]``, ``J = e_joint``.
    """

    def __init__(
        self, robot: RobotModel, weights: Mapping[str, float], home_weight: float,
        home: Mapping[str, float],
    ) -> None:
        self.channels: tuple[str, ...] = tuple(weights)
        slot = {j: i for i, j in enumerate(robot.model_order)}
        unknown = [c for c in self.channels if c not in slot]
        if unknown:
            raise ValueError(f"posture channels that are not joints: {', '.join(unknown)}")
        self.weights = dict(weights)
        self.joint_weight = np.full(len(slot), home_weight)
        """w_j of each joint, in the model's order (q[7:], v[6:])."""
        for channel, weight in weights.items():
            self.joint_weight[slot[channel]] = weight
        self.joint_home = np.array([home[j] for j in robot.model_order])
        self.slots = np.array([slot[c] for c in self.channels], dtype=np.intp)
        """Where each posture channel's joint is in the model's joint order."""
        self.q_indices = np.array([robot.q_index[c] for c in self.channels], dtype=np.intp)
        self._joint_velocity = np.zeros(len(slot))

    @property
    def diagonal(self) -> np.ndarray:
        """The Hessian's diagonal over the joints' velocities: w_j."""
        return self.joint_weight

    def achieved(self, q: np.ndarray) -> np.ndarray:
        """The posture channels' joint positions in q."""
        return q[self.q_indices]

    def add_to_linear(
        self, q: np.ndarray, channel_velocity: np.ndarray, gain: float, g_joints: np.ndarray
    ) -> None:
        """Subtract ``w_j qdot_j^r`` from the joints' linear term ``g_joints`` (= g[6:]).

        ``channel_velocity``: ``xdot*`` on :attr:`channels`; ``gain``: the task gain / dt.
        """
        joint_velocity = np.subtract(self.joint_home, q[7:], out=self._joint_velocity)
        joint_velocity *= gain
        joint_velocity[self.slots] = channel_velocity
        joint_velocity *= self.joint_weight
        g_joints -= joint_velocity

    def __repr__(self) -> str:
        return f"PostureTask({', '.join(f'{c}={w}' for c, w in self.weights.items())})"

