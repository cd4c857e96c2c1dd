"""The simulated iCub: executes the whole-body controller's joint commands with physics.

Each control tick (10 ms at 100 Hz) the commanded positions are held (zero-order hold,
as a position-direct control board does) while MuJoCo integrates several fine physics
steps (2 ms by default); the joint PID servos, the floor contacts and gravity decide
what the robot really does.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.sim._mujoco import mujoco
from teleoplog.sim.cameras import CameraRig
from teleoplog.sim.config import SimConfig
from teleoplog.sim.joints import CONTROLLED_JOINTS, joint_indices, positions_vector
from teleoplog.sim.model import RobotModel, load_robot_model
from teleoplog.sim.state import RobotState
from teleoplog.timebase import NS_PER_S

_FEET = ("left", "right")
BODY_FRAMES = ("root_link", "r_hand", "l_hand", "head")
"""URDF links whose frames the state reports (MuJoCo bodies keep the link frames)."""
FRAME_NAMES = (*BODY_FRAMES, "l_sole", "r_sole")


def _quat_wxyz_to_xyzw(quat: np.ndarray) -> np.ndarray:
    return np.array([quat[1], quat[2], quat[3], quat[0]])


class RobotSimulator:
    """A MuJoCo iCub standing on a floor, driven by joint position commands.

    >>> sim = RobotSimulator(SimConfig())
    >>> state = sim.reset()                    # home posture, settled on the floor
    >>> state = sim.step(q_cmd, joint_names)   # one 10 ms tick
    """

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = config or SimConfig()
        self.robot: RobotModel = load_robot_model(self.config.model, self.config.cache_dir)
        self.model = self.robot.model
        self.data = mujoco.MjData(self.model)
        self._command = np.zeros(len(CONTROLLED_JOINTS))
        self._index_cache: dict[tuple[str, ...], np.ndarray] = {}
        self._timestep_ns = round(self.model.opt.timestep * NS_PER_S)
        self._foot_bodies = {
            side: int(self.model.geom_bodyid[self.robot.foot_geom[side]]) for side in _FEET
        }
        self._cameras: CameraRig | None = None
        self._time_ns = 0
        self._settled_sole_height = 0.0
        self._no_contact_ns = 0
        self._fallen = False
        self._state: RobotState | None = None
        self._ranges = self.robot.joint_ranges
        self._frame_bodies = {name: self.model.body(name).id for name in BODY_FRAMES}

    # ----------------------------------------------------------------------------- reset
    def reset(
        self, joint_positions: Mapping[str, float] | None = None, time_ns: int = 0
    ) -> RobotState:
        """Stand the robot in a posture (home, overridden by ``joint_positions``).

        The base is placed so that the soles are level, midway between them at the
        world origin, x forward; then the robot settles for ``settle_time_s`` holding
        the posture. The clock then reads ``time_ns``. ConfigError if a position is
        outside its joint's limits or the posture cannot stand.
        """
        positions = positions_vector(joint_positions)
        limits = self._ranges
        outside = [name for name, value, (low, high) in zip(CONTROLLED_JOINTS, positions, limits,
                                                             strict=True)
                   if not (low - 1e-9 <= value <= high + 1e-9)]
        if outside:
            raise ConfigError(f"initial positions outside the joint limits: {', '.join(outside)}")
        model, data, robot = self.model, self.data, self.robot
        mujoco.mj_resetData(model, data)
        data.qpos[robot.joint_qpos] = positions
        self._place_base_on_floor()
        self._command = positions.copy()
        data.ctrl[robot.actuator] = positions
        settle_steps = round(self.config.settle_time_s / model.opt.timestep)
        if settle_steps:
            mujoco.mj_step(model, data, nstep=settle_steps)
        mujoco.mj_forward(model, data)
        data.time = 0.0
        self._time_ns = int(time_ns)
        self._settled_sole_height = float(np.mean(
            [data.site_xpos[robot.sole_site[side]][2] for side in _FEET]))
        self._no_contact_ns = 0
        self._fallen = False
        state = self._measure()
        if state.fallen:
            raise ConfigError(
                "the robot cannot stand in the initial posture (it fell while settling)"
            )
        return state

    def _place_base_on_floor(self) -> None:
        """Base pose such that the mid-sole frame is the world origin, soles on z = 0."""
        model, data, robot = self.model, self.data, self.robot
        base = robot.base_qpos
        data.qpos[base:base + 3] = 0.0
        data.qpos[base + 3:base + 7] = [1.0, 0.0, 0.0, 0.0]
        mujoco.mj_kinematics(model, data)
        sole_quats = []
        for side in _FEET:
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, data.site_xmat[robot.sole_site[side]])
            sole_quats.append(quat)
        if np.dot(sole_quats[0], sole_quats[1]) < 0:
            sole_quats[1] = -sole_quats[1]
        mid_quat = sole_quats[0] + sole_quats[1]
        mid_quat /= np.linalg.norm(mid_quat)  # the half-way rotation between the soles
        mid_position = np.mean([data.site_xpos[robot.sole_site[s]] for s in _FEET], axis=0)
        # X_world_base = X_base_mid^-1, with X_world_mid the identity.
        base_quat = np.zeros(4)
        mujoco.mju_negQuat(base_quat, mid_quat)
        base_position = np.zeros(3)
        mujoco.mju_rotVecQuat(base_position, -mid_position, base_quat)
        data.qpos[base:base + 3] = base_position
        data.qpos[base + 3:base + 7] = base_quat
        mujoco.mj_kinematics(model, data)
        lowest = min(float(data.site_xpos[robot.sole_site[s]][2]) for s in _FEET)
        data.qpos[base + 2] -= lowest

    # ------------------------------------------------------------------------------ step
    def _indices(self, joint_names: Sequence[str]) -> np.ndarray:
        key = tuple(joint_names)
        indices = self._index_cache.get(key)
        if indices is None:
            indices = joint_indices(key)
            self._index_cache[key] = indices
        return indices

    def substeps(self, dt: float) -> int:
        """Physics steps in a tick of ``dt`` seconds; ConfigError unless a whole number."""
        timestep = self.model.opt.timestep
        count = round(dt / timestep)
        if count < 1 or abs(count * timestep - dt) > 1e-9:
            raise ConfigError(
                f"a tick of {dt} s is not a whole number of {timestep} s physics steps"
            )
        return count

    def step(
        self, command_positions: np.ndarray, joint_names: Sequence[str], dt: float = 0.01
    ) -> RobotState:
        """Hold the commanded positions for ``dt`` seconds of physics; the state after it.

        Joints are matched by name; joints not named keep their previous command.
        Commands beyond a joint's limits are clamped to them by the servo.
        """
        command = np.asarray(command_positions, dtype=float)
        indices = self._indices(joint_names)
        if command.shape != (len(indices),):
            raise ConfigError(
                f"{command.shape[0] if command.ndim == 1 else command.shape} command positions "
                f"for {len(indices)} joint names"
            )
        if not np.all(np.isfinite(command)):
            raise ConfigError("joint commands contain NaN or infinite values")
        return self.step_substeps(command, indices, self.substeps(dt))

    def step_substeps(self, command: np.ndarray, indices: np.ndarray, substeps: int) -> RobotState:
        """:meth:`step` with already resolved joint indices and a physics step count."""
        if self._state is None:
            raise ConfigError("reset the simulator before stepping it")
        self._command[indices] = command
        self.data.ctrl[self.robot.actuator] = self._command
        mujoco.mj_step(self.model, self.data, nstep=substeps)
        mujoco.mj_forward(self.model, self.data)  # contacts and CoM at the new state
        elapsed_ns = substeps * self._timestep_ns
        self._time_ns += elapsed_ns
        return self._measure(elapsed_ns)

    # ------------------------------------------------------------------------ measuring
    def _foot_forces(self) -> tuple[dict[str, np.ndarray], bool]:
        """The floor's force on each foot (world frame) and whether another part touches it."""
        model, data = self.model, self.data
        forces = {side: np.zeros(3) for side in _FEET}
        other_contact = False
        floor = self.robot.floor_geom
        wrench = np.zeros(6)
        for i in range(data.ncon):
            contact = data.contact[i]
            if floor not in (contact.geom1, contact.geom2):
                continue
            robot_geom = contact.geom2 if contact.geom1 == floor else contact.geom1
            body = int(model.geom_bodyid[robot_geom])
            side = next((s for s in _FEET if self._foot_bodies[s] == body), None)
            if side is None:
                other_contact = True
                continue
            mujoco.mj_contactForce(model, data, i, wrench)
            # The contact frame's first row is the normal, from geom1 towards geom2;
            # the force is geom1's on geom2.
            force = contact.frame.reshape(3, 3).T @ wrench[:3]
            forces[side] += force if contact.geom1 == floor else -force
        return forces, other_contact

    def height_below_standing(self) -> float:
        """How far (m) the base is below where its joints would hold it, standing on a sole.

        For each sole: the base's height in that sole's frame, plus the height the soles
        had when settled, is where the base would be with that sole flat on the floor;
        the smaller shortfall of the two soles is returned. It is ~0 while either foot
        stands flat, however deep the robot crouches (the joints lower the base, not a
        fall), and grows as the whole robot tips over its feet (about 0.2 m at ~60 deg
        for the home posture).
        """
        data, robot = self.data, self.robot
        base_position = data.qpos[robot.base_qpos:robot.base_qpos + 3]
        shortfalls = []
        for side in _FEET:
            site = robot.sole_site[side]
            sole_rotation = data.site_xmat[site].reshape(3, 3)
            base_in_sole = sole_rotation.T @ (base_position - data.site_xpos[site])
            standing_height = self._settled_sole_height + base_in_sole[2]
            shortfalls.append(standing_height - float(base_position[2]))
        return min(shortfalls)

    def _measure(self, elapsed_ns: int = 0) -> RobotState:
        data, robot, config = self.data, self.robot, self.config
        forces, other_contact = self._foot_forces()
        base = robot.base_qpos
        threshold = config.contact_force_threshold_n
        if max(forces[s][2] for s in _FEET) > threshold:
            self._no_contact_ns = 0
        else:
            self._no_contact_ns += elapsed_ns
        if (other_contact
                or self.height_below_standing() > config.fall_height_drop_m
                or self._no_contact_ns > round(config.contact_loss_s * NS_PER_S)):
            self._fallen = True
        q = data.qpos[robot.joint_qpos].copy()
        frame_poses = np.zeros((len(FRAME_NAMES), 7))
        for row, body in enumerate(self._frame_bodies.values()):
            frame_poses[row, :3] = data.xpos[body]
            frame_poses[row, 3:] = _quat_wxyz_to_xyzw(data.xquat[body])
        for row, side in enumerate(_FEET, start=len(BODY_FRAMES)):
            site = robot.sole_site[side]
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, data.site_xmat[site])
            frame_poses[row, :3] = data.site_xpos[site]
            frame_poses[row, 3:] = _quat_wxyz_to_xyzw(quat)
        self._state = RobotState(
            time_ns=self._time_ns,
            joint_names=CONTROLLED_JOINTS,
            q=q,
            qdot=data.qvel[robot.joint_dof].copy(),
            command=np.clip(self._command, self._ranges[:, 0], self._ranges[:, 1]),
            effort=data.actuator_force[robot.actuator].copy(),
            base_position=data.qpos[base:base + 3].copy(),
            base_quaternion_xyzw=_quat_wxyz_to_xyzw(data.qpos[base + 3:base + 7]),
            com=data.subtree_com[robot.root_body].copy(),
            left_foot_force=forces["left"],
            right_foot_force=forces["right"],
            fallen=self._fallen,
            frame_names=FRAME_NAMES,
            frame_poses=frame_poses,
        )
        return self._state

    @property
    def last_state(self) -> RobotState:
        """The latest state (after the last reset or step)."""
        if self._state is None:
            raise ConfigError("the simulator has not been reset yet")
        return self._state

    @property
    def time_ns(self) -> int:
        """The simulation clock (ns)."""
        return self._time_ns

    # -------------------------------------------------------------------------- cameras
    @property
    def cameras_available(self) -> bool:
        """False when offscreen rendering is impossible here (frames are then skipped)."""
        return self._camera_rig().available

    @property
    def cameras_unavailable_reason(self) -> str | None:
        """Why cameras cannot render here (None when they can)."""
        return self._camera_rig().unavailable_reason

    def _camera_rig(self) -> CameraRig:
        if self._cameras is None:
            cameras = self.config.cameras
            self._cameras = CameraRig(self.model, cameras.width, cameras.height)
        return self._cameras

    def render_cameras(self) -> dict[str, np.ndarray]:
        """HxWx3 uint8 frames of the 'head' and 'third_person' cameras (empty if unavailable)."""
        return self._camera_rig().render(self.data)

    def close(self) -> None:
        """Release the renderer's OpenGL context."""
        if self._cameras is not None:
            self._cameras.close()
            self._cameras = None

    def __enter__(self) -> RobotSimulator:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()
