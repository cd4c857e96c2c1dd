"""The robot side of a replay: what executes the controller's references each tick.

- :class:`ReferenceRobot` (``--no-ik``): the robot achieves the reference exactly.
- :class:`KinematicRobot`: the whole-body IK (S1) on the iCub model; the robot is at the
  IK's command (perfect joint tracking).
- :class:`SimulatedRobot`: the IK's joint commands executed by the MuJoCo iCub.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from teleoplog.replay.process_cache import ProcessCache

FRAME_NAMES = ("root_link", "r_hand", "l_hand", "head", "l_sole", "r_sole")
SETTLED_RAD = 1e-6
"""The settling before a replay stops once no joint moves more than this in a tick."""
SETTLED_CACHE_SIZE = 64
_SETTLED: ProcessCache[tuple[np.ndarray, RobotTick]] = ProcessCache(SETTLED_CACHE_SIZE)
"""Settled configurations by (model, IK configuration, settle length, channels, first
reference): a replay and its undelayed pass, or the replays of one log under several
networks, settle identically."""


@dataclass
class RobotTick:
    """What the robot did at one tick."""

    achieved: np.ndarray
    """float64[C] the reference channels as achieved (what the operator will see)."""
    joint_names: tuple[str, ...] = ()
    joint_positions: np.ndarray | None = None
    frames: dict[str, np.ndarray] = field(default_factory=dict)
    """World poses of FRAME_NAMES as 4x4 homogeneous matrices (converted once, after the
    loop, into positions and quaternions)."""
    relaxed: tuple[str, ...] = ()
    fallen: bool = False
    contact_forces: tuple[float, float] = (0.0, 0.0)
    images: list[tuple[str, bytes, str]] = field(default_factory=list)
    """Camera frames taken this tick: (camera, encoded bytes, "jpeg" or "png")."""


def _copied(tick: RobotTick) -> RobotTick:
    """A copy of a tick that shares no mutable object with it (cached ticks stay intact)."""
    return replace(
        tick, achieved=tick.achieved.copy(),
        joint_positions=None if tick.joint_positions is None else tick.joint_positions.copy(),
        frames={name: matrix.copy() for name, matrix in tick.frames.items()},
        images=list(tick.images))


def pose_matrix(pose_xyz_xyzw: np.ndarray) -> np.ndarray:
    """4x4 homogeneous matrix of a pose (x y z qx qy qz qw)."""
    from scipy.spatial.transform import Rotation

    matrix = np.eye(4)
    matrix[:3, :3] = Rotation.from_quat(pose_xyz_xyzw[3:]).as_matrix()
    matrix[:3, 3] = pose_xyz_xyzw[:3]
    return matrix


@functools.lru_cache(maxsize=4)
def _loaded_robot_model(model_name: str):
    from teleoplog.control.robot import RobotModel

    return RobotModel(model_name)


def _robot_model(model_name: str):
    """A RobotModel of its own (own pinocchio data, so robot sides in threads do not
    share a workspace) whose URDF was loaded once per process (~5 ms per robot side)."""
    robot = copy.copy(_loaded_robot_model(model_name))
    robot.data = robot.model.createData()
    return robot


class ReferenceRobot:
    """No IK: the achieved state is the reference itself."""

    def __init__(self, channels: Sequence[str]) -> None:
        self.channels = tuple(channels)

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        return RobotTick(np.array(initial_reference, dtype=np.float64))

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        return RobotTick(np.array(reference, dtype=np.float64))

    def step_achieved(self, reference: np.ndarray, dt: float) -> np.ndarray:
        """One tick, returning only what was achieved (``step(...).achieved``)."""
        return np.array(reference, dtype=np.float64)


class KinematicRobot:
    """The whole-body IK of S1; the robot follows its joint commands exactly."""

    SETTLE_TICKS = 300
    """IK iterations that bring the home posture onto the first reference before the replay
    (the operator starts teleoperating with the robot in the matching posture)."""

    def __init__(self, channels: Sequence[str], model_name: str,
                 ik_options: dict | None = None) -> None:
        from teleoplog.control.config import IKConfig
        from teleoplog.control.ik import WholeBodyIK

        self.channels = tuple(channels)
        self.robot = _robot_model(model_name)
        self.ik = WholeBodyIK(self.robot, IKConfig(**ik_options) if ik_options else None)
        self._achieved_index: np.ndarray | None = None
        self._frame_slots: list[tuple[str, int]] | None = None

    def _achieved(self, result) -> np.ndarray:
        """The IK result's achieved values on this robot side's channels (a new array)."""
        if self._achieved_index is None:
            self._achieved_index = np.array([result.channels.index(c) for c in self.channels])
        return result.achieved[self._achieved_index]

    def _tick(self, result) -> RobotTick:
        achieved = self._achieved(result)
        if self._frame_slots is None:
            self._frame_slots = [(name, i) for i, name in enumerate(result.frame_names)
                                 if name in FRAME_NAMES]
        placements = result.frame_placements
        return RobotTick(
            achieved=achieved,
            joint_names=result.joint_names,
            joint_positions=result.joint_positions,  # a new array at each access
            frames={name: placements[i].homogeneous for name, i in self._frame_slots},
            relaxed=tuple(result.relaxed),
        )

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        key = (self.robot.name, repr(self.ik.config), self.SETTLE_TICKS, self.channels,
               np.asarray(initial_reference, np.float64).tobytes())
        settled_q, tick = _SETTLED.get_or_compute(key, lambda: self._settle(initial_reference))
        self.ik.reset(settled_q)  # copies it
        return _copied(tick)

    def _settle(self, initial_reference: np.ndarray) -> tuple[np.ndarray, RobotTick]:
        """The configuration the IK settles to from home on the first reference."""
        self.ik.reset()
        result, previous = None, None
        for _ in range(self.SETTLE_TICKS):
            result = self.ik.step(initial_reference, self.channels,
                                  np.zeros_like(initial_reference))
            if previous is not None and np.max(np.abs(result.q - previous)) < SETTLED_RAD:
                break
            previous = result.q.copy()
        return np.array(self.ik.q), self._tick(result)

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        return self._tick(self.ik.step(reference, self.channels, dt=dt))

    def step_achieved(self, reference: np.ndarray, dt: float) -> np.ndarray:
        """One tick, returning only what was achieved: no frames or joint states are
        gathered (the non-delayed pass of :mod:`teleoplog.replay.undelayed` needs no more)."""
        return self._achieved(self.ik.step(reference, self.channels, dt=dt))


class SimulatedRobot(KinematicRobot):
    """The IK's joint commands executed with physics by the MuJoCo iCub.

    The achieved reference is the forward kinematics of the measured joints at the
    simulated base pose, so a robot that sways or falls shows it in the feedback.
    """

    def __init__(self, channels: Sequence[str], model_name: str, cameras: bool = True,
                 ik_options: dict | None = None) -> None:
        super().__init__(channels, model_name, ik_options)
        from teleoplog.sim.simulator import RobotSimulator

        self.sim = RobotSimulator()
        self.cameras = cameras
        rate = self.sim.config.cameras.rate_hz
        self._camera_every = max(1, int(round(100.0 / rate)))
        self._ticks = 0

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        tick = super().reset(initial_reference)
        self.sim.reset(dict(zip(tick.joint_names, tick.joint_positions.tolist(), strict=True)))
        self._ticks = 0
        return self._measured(tick)

    def _camera_images(self) -> list[tuple[str, bytes, str]]:
        from teleoplog.sim.encoding import encode_frame

        if not (self.cameras and self.sim.cameras_available):
            return []
        image_format = self.sim.config.cameras.image_format
        return [(name, *encode_frame(frame, image_format))
                for name, frame in sorted(self.sim.render_cameras().items())]

    def _measured(self, tick: RobotTick) -> RobotTick:
        from teleoplog.channels import REFERENCE_CHANNELS
        from teleoplog.control.ik import achieved_reference

        state = self.sim.last_state
        q = self.robot.configuration(dict(zip(state.joint_names, state.q.tolist(), strict=True)),
                                     on_ground=False)
        q[:3] = state.base_position
        q[3:7] = state.base_quaternion_xyzw
        achieved = achieved_reference(self.robot, q)
        index = [REFERENCE_CHANNELS.index(c) for c in self.channels]
        tick.achieved = achieved[index]
        tick.joint_names = tuple(state.joint_names)
        tick.joint_positions = np.array(state.q)
        tick.fallen = bool(state.fallen)
        tick.contact_forces = state.foot_normal_forces
        if state.frame_poses is not None:
            tick.frames = {name: pose_matrix(pose) for name, pose in
                           zip(state.frame_names, state.frame_poses, strict=True)
                           if name in FRAME_NAMES}
        return tick

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        tick = super().step(reference, dt)
        self.sim.step(tick.joint_positions, tick.joint_names, dt)
        tick = self._measured(tick)
        if self._ticks % self._camera_every == 0:
            tick.images = self._camera_images()
        self._ticks += 1
        return tick

    def step_achieved(self, reference: np.ndarray, dt: float) -> np.ndarray:
        """One tick with physics, returning only what was measured as achieved."""
        return self.step(reference, dt).achieved


class LowPassedReferences:
    """A robot side whose references pass a causal first-order low-pass first.

    Under forward jitter the latest received sample (S8) is a staircase: it is held for
    several ticks, then jumps when a late packet lands. The IK's feed-forward (the
    references' backward difference) and its near dead-beat gains turn each jump into a
    one-tick joint velocity spike, which a kinematic robot follows but a simulated one
    cannot (docs/simulation.md: it hops, and can fall). ``y_k = y_(k-1) + a (r_k -
    y_(k-1))``, a = dt / (time_constant + dt), starting on the first reference.
    """

    def __init__(self, robot, time_constant_s: float) -> None:
        self.robot = robot
        self.channels = robot.channels
        self.time_constant_s = time_constant_s
        self._filtered: np.ndarray | None = None

    def reset(self, initial_reference: np.ndarray) -> RobotTick:  # noqa: D102
        self._filtered = np.array(initial_reference, dtype=np.float64)
        return self.robot.reset(initial_reference)

    def _filter(self, reference: np.ndarray, dt: float) -> np.ndarray:
        gain = dt / (self.time_constant_s + dt)
        self._filtered += gain * (np.asarray(reference, dtype=np.float64) - self._filtered)
        return self._filtered.copy()

    def step(self, reference: np.ndarray, dt: float) -> RobotTick:  # noqa: D102
        return self.robot.step(self._filter(reference, dt), dt)

    def step_achieved(self, reference: np.ndarray, dt: float) -> np.ndarray:  # noqa: D102
        return self.robot.step_achieved(self._filter(reference, dt), dt)


def make_robot_side(kind: str, ik: bool, channels: Sequence[str], model_name: str,
                    cameras: bool = True, reference_lowpass_s: float = 0.0,
                    ik_options: dict | None = None):
    """The robot side named by a replay configuration (``cameras``: the simulated one's;
    ``reference_lowpass_s`` > 0: its references low-passed first, :class:`LowPassedReferences`;
    ``ik_options``: :class:`~teleoplog.control.config.IKConfig` fields)."""
    if not ik:
        robot = ReferenceRobot(channels)
    elif kind == "simulated":
        robot = SimulatedRobot(channels, model_name, cameras, ik_options)
    else:
        robot = KinematicRobot(channels, model_name, ik_options)
    return LowPassedReferences(robot, reference_lowpass_s) if reference_lowpass_s > 0 else robot
