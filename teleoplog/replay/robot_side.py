"""The robot side of a replay: what executes the controller's references each tick.

- :class:`ReferenceRobot` (``--no-ik``): the robot achieves the reference exactly.
- :class:`KinematicRobot`: the whole-body IK (S1) on the iCub model; the robot is at the
  IK's command (perfect joint tracking).
- :class:`SimulatedRobot`: the IK's joint commands executed by the MuJoCo iCub.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

FRAME_NAMES = ("root_link", "r_hand", "l_hand", "head", "l_sole", "r_sole")


@dataclass
class RobotTick:
    """What the robot did at one tick."""

    achieved: np.ndarray
    """float64[C] the reference channels as achieved (what the operator will see)."""
    joint_names: tuple[str, ...] = ()
    joint_positions: np.ndarray | None = None
    frames: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    relaxed: tuple[str, ...] = ()
    fallen: bool = False
    contact_forces: tuple[float, float] = (0.0, 0.0)


class ReferenceRobot:
    """No IK: the achieved state is the reference itself."""

    def __init__(self, channels: Sequence[str]) -> None:
        self.channels = tuple(channels)

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        return RobotTick(np.array(initial_reference, dtype=np.float64))

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        return RobotTick(np.array(reference, dtype=np.float64))


class KinematicRobot:
    """The whole-body IK of S1; the robot follows its joint commands exactly."""

    SETTLE_TICKS = 300
    """IK iterations that bring the home posture onto the first reference before the replay
    (the operator starts teleoperating with the robot in the matching posture)."""

    def __init__(self, channels: Sequence[str], model_name: str) -> None:
        from teleoplog.control.ik import WholeBodyIK
        from teleoplog.control.robot import RobotModel

        self.channels = tuple(channels)
        self.robot = RobotModel(model_name)
        self.ik = WholeBodyIK(self.robot)

    def _tick(self, result) -> RobotTick:
        return RobotTick(
            achieved=result.achieved_on(self.channels),
            joint_names=tuple(result.joint_names),
            joint_positions=np.array(result.joint_positions),
            frames={k: v for k, v in result.frames.items() if k in FRAME_NAMES},
            relaxed=tuple(result.relaxed),
        )

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        self.ik.reset()
        result = None
        for _ in range(self.SETTLE_TICKS):
            result = self.ik.step(initial_reference, self.channels,
                                  np.zeros_like(initial_reference))
        self._settled_q = np.array(self.ik.q)
        self.ik.reset(self._settled_q)
        return self._tick(result)

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        return self._tick(self.ik.step(reference, self.channels, dt=dt))


class SimulatedRobot(KinematicRobot):
    """The IK's joint commands executed with physics by the MuJoCo iCub."""

    def __init__(self, channels: Sequence[str], model_name: str) -> None:
        super().__init__(channels, model_name)
        from teleoplog.sim.simulator import RobotSimulator

        self.sim = RobotSimulator()

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        tick = super().reset(initial_reference)
        self.sim.reset(dict(zip(tick.joint_names, tick.joint_positions.tolist(), strict=True)))
        return self._measured(tick)

    def _measured(self, tick: RobotTick) -> RobotTick:
        from teleoplog.control.ik import achieved_reference

        state = self.sim.last_state
        q = self.robot.configuration(dict(zip(state.joint_names, state.q.tolist(), strict=True)))
        achieved = achieved_reference(self.robot, q)
        tick.achieved = achieved[[self._channel_index[c] for c in self.channels]]
        tick.fallen = bool(state.fallen)
        return tick

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        tick = super().step(reference, dt)
        self.sim.step(tick.joint_positions, tick.joint_names, dt)
        return self._measured(tick)


def make_robot_side(kind: str, ik: bool, channels: Sequence[str], model_name: str):
    """The robot side named by a replay configuration."""
    if not ik:
        return ReferenceRobot(channels)
    if kind == "simulated":
        return SimulatedRobot(channels, model_name)
    return KinematicRobot(channels, model_name)
