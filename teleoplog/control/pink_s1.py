"""S1 in pink (PyPI ``pin-pink``, the ``bench`` extra): the project's exact rows, for comparison.

The same problem as :class:`~teleoplog.control.ik.WholeBodyIK` with ``support_method="com"``
(the benchmark's and the tests' peer), written with pink's tasks, limits and
constraints. pink's QP is over the displacement ``dq = qdot dt`` and a task contributes
``1/2 ||W (J dq + gain e)||^2``; with ``gain = 1``, a target ``x* = x + xdot* dt`` (so
``e = x - x* = -xdot* dt``) and ``W = sqrt(w) / (L dt)``, that is S1's
``1/2 w ||(J qdot - xdot*) / L||^2``. Row by row:

- hands (x, y, z) and waist height (root_link z), world axes: :class:`WorldPositionTask`
  (pink's FrameTask tracks a 6D log error in the frame, not world-axis positions);
- com_y: pink's ``ComTask`` with the cost (0, W, 0);
- the postures and the home pull of the other joints (``w_j`` per joint): pink's
  ``PostureTask`` with a cost vector;
- the damping ``lambda ||qdot||^2``: pink's Tikhonov damping ``lambda / dt^2``;
- both soles held (6D, LOCAL): pink's ``FrameTask`` as constraints (``gain`` =
  constraint_gain; its ``Jlog6`` factor is the identity at the held placement);
- the com_x equality: :class:`ComAxisTask` as a constraint;
- the joints' velocity and position bounds: pink's ``VelocityLimit`` and
  ``ConfigurationLimit`` (gain = limit_gain) on the control limits;
- the support polygon ``N (c + J_com qdot dt) <= d - margin``: :class:`SupportPolygonLimit`.

Differences that the benchmark's motion does not reach: pink has no relaxation (an
infeasible com_x target raises ``NoSolutionFound``), and a joint outside its limits
makes pink's box empty where ours lets it come back at full speed.
"""

from __future__ import annotations

import logging

import numpy as np
import pink
import pinocchio as pin
from pink.limits import ConfigurationLimit, Limit, VelocityLimit
from pink.tasks import ComTask, FrameTask, PostureTask, Task

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.control.config import IKConfig
from teleoplog.control.robot import BASE_FRAME, HAND_FRAMES, HOME_JOINTS, SOLE_FRAMES, RobotModel
from teleoplog.control.tasks import POSTURE_WEIGHT_OF

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class WorldPositionTask(Task):
    """Components of a frame's origin in world axes: ``e = p(q)[axes] - p*``, ``J`` the
    translational rows of its LOCAL_WORLD_ALIGNED Jacobian (S1's hand and waist rows)."""

    def __init__(self, frame: str, axes: slice, cost: np.ndarray) -> None:
        super().__init__(cost=cost)
        self.frame, self.axes = frame, axes
        self.target = np.zeros(axes.stop - axes.start)

    def compute_error(self, configuration: pink.Configuration) -> np.ndarray:
        position = configuration.get_transform_frame_to_world(self.frame).translation
        return position[self.axes] - self.target

    def compute_jacobian(self, configuration: pink.Configuration) -> np.ndarray:
        frame = configuration.model.getFrameId(self.frame)
        jacobian = pin.getFrameJacobian(configuration.model, configuration.data, frame, _LWA)
        return jacobian[self.axes]

    def __repr__(self) -> str:
        return f"WorldPositionTask({self.frame}, {self.axes})"


class ComAxisTask(Task):
    """One component of the CoM: ``e = c(q)[axis] - c*``, ``J = J_com[axis]`` (com_x)."""

    def __init__(self, axis: int, gain: float = 1.0) -> None:
        super().__init__(cost=1.0, gain=gain)
        self.axis = axis
        self.target = 0.0

    def compute_error(self, configuration: pink.Configuration) -> np.ndarray:
        com = pin.centerOfMass(configuration.model, configuration.data, configuration.q)
        return np.array([com[self.axis] - self.target])

    def compute_jacobian(self, configuration: pink.Configuration) -> np.ndarray:
        jacobian = pin.jacobianCenterOfMass(
            configuration.model, configuration.data, configuration.q
        )
        return jacobian[self.axis : self.axis + 1]

    def __repr__(self) -> str:
        return f"ComAxisTask({'xyz'[self.axis]})"


class SupportPolygonLimit(Limit):
    """The linearised CoM in a polygon: ``N J_com,xy dq <= d - N c_xy`` (S1, "com")."""

    def __init__(self, normals: np.ndarray, offsets: np.ndarray) -> None:
        self.normals, self.offsets = normals, offsets

    def compute_qp_inequalities(
        self, configuration: pink.Configuration, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        model, data = configuration.model, configuration.data
        jacobian = pin.jacobianCenterOfMass(model, data, configuration.q)
        com = data.com[0]
        return self.normals @ jacobian[:2], self.offsets - self.normals @ com[:2]


class PinkS1:
    """S1 ("com" support) as a pink problem on the robot; :meth:`solve` gives one tick's
    velocity at the current configuration, :meth:`step` also integrates it.

    ``solver``: a qpsolvers name ("proxqp", "daqp", ...), ``solver_options`` passed on.
    """

    def __init__(
        self, robot: RobotModel, config: IKConfig | None = None, solver: str = "proxqp",
        **solver_options: float,
    ) -> None:
        config = config if config is not None else IKConfig()
        if config.support_method != "com":
            raise ValueError("PinkS1 models the 'com' support method only")
        self.robot, self.config, self.solver = robot, config, solver
        self.solver_options = solver_options
        model = robot.model.copy()
        model.lowerPositionLimit[robot.q_indices] = robot.lower_position_limits
        model.upperPositionLimit[robot.q_indices] = robot.upper_position_limits
        velocity = np.full(model.nv, np.inf)  # the floating base is free
        velocity[robot.v_indices] = robot.velocity_limits
        self.configuration = pink.Configuration(
            model, model.createData(), robot.home_configuration()
        )
        self._channel = {c: i for i, c in enumerate(REFERENCE_CHANNELS)}
        self._hands = {
            side: WorldPositionTask(HAND_FRAMES[side], slice(0, 3), np.zeros(3)) for side in "rl"
        }
        self._waist = WorldPositionTask(BASE_FRAME, slice(2, 3), np.zeros(1))
        self._com_y = ComTask(cost=np.zeros(3))
        self._posture = PostureTask(cost=np.zeros(model.nv - 6))
        self._joints = robot.model_order  # q[7:], v[6:]
        self._joint_weight = np.array([
            getattr(config, POSTURE_WEIGHT_OF[j]) if j in POSTURE_CHANNELS
            else config.home_posture_weight for j in self._joints
        ])
        self._home = np.array([HOME_JOINTS[j] for j in self._joints])
        self._posture_slots = np.array([self._joints.index(c) for c in POSTURE_CHANNELS])
        self._soles = [
            FrameTask(SOLE_FRAMES[s], position_cost=1.0, orientation_cost=1.0,
                      gain=config.constraint_gain)
            for s in "lr"
        ]
        self._com_x = ComAxisTask(0)
        self._joint_limits = [
            ConfigurationLimit(model, config_limit_gain=config.limit_gain),
            VelocityLimit(model, velocity),
        ]
        self.tasks = [self._hands["r"], self._hands["l"], self._waist, self._com_y, self._posture]
        self.constraints = [*self._soles, self._com_x]
        self._dt = 0.0
        self.reset()

    def reset(self, q: np.ndarray | None = None) -> None:
        """Start from q (home by default), the soles held where they are in it."""
        q = self.robot.home_configuration() if q is None else np.array(q, dtype=np.float64)
        self.configuration.update(q)
        for sole in self._soles:
            sole.set_target_from_configuration(self.configuration)
        polygon = self.robot.support_polygon(q).shrunk(self.config.support_margin)
        self.limits = [*self._joint_limits, SupportPolygonLimit(polygon.normals, polygon.offsets)]
        self._previous_reference: np.ndarray | None = None

    def set_configuration(self, q: np.ndarray) -> None:
        """Solve the next tick from q (the soles' and polygon's holds are kept)."""
        self.configuration.update(np.array(q, dtype=np.float64))

    def _set_costs(self, dt: float) -> None:
        scale = 1.0 / (self.config.cartesian_scale * dt)
        cfg = self.config
        for hand in self._hands.values():
            hand.cost = np.full(3, np.sqrt(cfg.hand_weight) * scale)
        self._waist.cost = np.array([np.sqrt(cfg.waist_height_weight) * scale])
        self._com_y.cost = np.array([0.0, np.sqrt(cfg.com_y_weight) * scale, 0.0])
        self._posture.cost = np.sqrt(self._joint_weight) / dt
        self._damping = cfg.damping / (dt * dt)
        self._dt = dt

    def solve(
        self, reference: np.ndarray, reference_velocity: np.ndarray | None = None,
        dt: float = 0.01,
    ) -> np.ndarray:
        """The tick's velocity (nv) for a reference on REFERENCE_CHANNELS (S1)."""
        if dt != self._dt:
            self._set_costs(dt)
        r = np.asarray(reference, dtype=np.float64)
        if reference_velocity is not None:
            rdot = np.asarray(reference_velocity, dtype=np.float64)
        elif self._previous_reference is None:
            rdot = np.zeros_like(r)
        else:
            rdot = (r - self._previous_reference) / dt
        self._previous_reference = r
        configuration, cfg, at = self.configuration, self.config, self._channel
        model, data, q = configuration.model, configuration.data, configuration.q
        start = r - rdot * dt
        com = pin.centerOfMass(model, data, q)

        def step_target(channel: str, value: float, gain: float) -> float:
            """x + xdot* dt: where the channel is to be after the tick."""
            i = at[channel]
            return value + (rdot[i] * dt + gain * (start[i] - value))

        gain = cfg.task_gain
        for side, hand in self._hands.items():
            position = configuration.get_transform_frame_to_world(HAND_FRAMES[side]).translation
            hand.target = np.array([
                step_target(f"{side}_hand_{a}", position[k], gain) for k, a in enumerate("xyz")
            ])
        waist = configuration.get_transform_frame_to_world(BASE_FRAME).translation[2]
        self._waist.target = np.array([step_target("waist_z", waist, gain)])
        self._com_y.set_target(np.array([com[0], step_target("com_y", com[1], gain), com[2]]))
        posture = q.copy()
        joints = posture[7:]
        joints += gain * (self._home - q[7:])
        for slot, channel in zip(self._posture_slots, POSTURE_CHANNELS, strict=True):
            joints[slot] = step_target(channel, q[7 + slot], gain)
        self._posture.set_target(posture)
        self._com_x.target = step_target("com_x", com[0], cfg.constraint_gain)
        return pink.solve_ik(
            configuration, self.tasks, dt, solver=self.solver, damping=self._damping,
            limits=self.limits, constraints=self.constraints, safety_break=False,
            **self.solver_options,
        )

    def step(
        self, reference: np.ndarray, reference_velocity: np.ndarray | None = None,
        dt: float = 0.01,
    ) -> np.ndarray:
        """:meth:`solve`, then integrate the velocity; returns it."""
        velocity = self.solve(reference, reference_velocity, dt)
        self.configuration.update(self.configuration.integrate(velocity, dt))
        return velocity


def quiet_pink() -> None:
    """pink logs a warning at every limit it touches: keep only errors."""
    logging.getLogger().setLevel(logging.ERROR)
