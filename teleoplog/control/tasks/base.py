"""What a task of S1 is: reference channels, their forward kinematics x(q), its Jacobian.

A channel task drives the rows ``x(q)`` (one per reference channel, named by the channel)
toward the references ``y``. Each tick it is given the velocity

    xdot* = ydot + gain (y - ydot dt - x(q)) / dt

(the feed-forward plus ``gain`` of the error at the step's start, :mod:`teleoplog.control.ik`),
and S1 uses it either as a cost term ``w ||(J qdot - xdot*) / L||^2`` (L the Cartesian
scale) or as an equality ``J qdot = xdot*``. ``J = dx/dq`` over the nv velocities.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from teleoplog.control.kinematics import Kinematics


class ChannelTask(ABC):
    """Rows x(q) on named reference channels, their Jacobian, and the weight w of the cost.

    ``weight``: the cost term's w (as an equality, the weight of its relaxed cost term).
    ``achieved`` and ``jacobian_into`` read the tick's :class:`Kinematics`;
    ``jacobian_into`` writes into a preallocated (rows x nv) array, so the IK stacks the
    tasks' Jacobians into one matrix without temporaries. :meth:`update` does both in one
    call (what the IK calls once per tick, after the forward kinematics).
    """

    channels: tuple[str, ...]
    weight: float

    def bind(self, kinematics: Kinematics) -> None:  # noqa: B027 (optional hook)
        """Find the frames this task reads in ``kinematics`` (once, at construction)."""

    @abstractmethod
    def achieved(self, kinematics: Kinematics) -> np.ndarray:
        """x(q) on ``channels`` at the tick's configuration."""

    @abstractmethod
    def jacobian_into(self, kinematics: Kinematics, out: np.ndarray) -> None:
        """Write J = dx/dq (len(channels) x nv) into ``out``."""

    def update(self, kinematics: Kinematics, jacobian_out: np.ndarray) -> np.ndarray:
        """:meth:`jacobian_into` ``jacobian_out``, and return :meth:`achieved`."""
        self.jacobian_into(kinematics, jacobian_out)
        return self.achieved(kinematics)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(self.channels)}, w={self.weight})"
