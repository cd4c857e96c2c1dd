"""S1: the whole-body inverse kinematics as one QP over the 38 joint velocities, at 100 Hz.

    min_qdot  sum_i w_i ||(J_i qdot - xdot_i) / L||^2 + sum_j w_j (qdot_j - qdot_j^r)^2
              + lambda ||qdot||^2                                                  (S1)
    s.t.      J_sole qdot = xdot_sole  (both soles, 6D, held where they were at reset)
              J_com,x qdot = xdot_com,x
              max(-vmax, k (q_min - q) / dt) <= qdot_joints <= min(vmax, k (q_max - q) / dt)
              N (c_xy + J_com,xy qdot dt) <= d - margin        (support polygon)
              [support_method "zmp": N zmp(qdot) <= d - margin, with the ZMP
               zmp = c_xy - c_z / g * (J_com,xy qdot - cdot_prev) / dt, and the capture
               point instead of the CoM in the support rows, held ZMP_COM_DEPTH further in:
               N (c_xy + J_com,xy qdot (dt + alpha)) <= d - margin - ZMP_COM_DEPTH]

The i terms are the hands, the waist height and com_y; the j terms the posture channels
and the untracked joints (toward home). Every reference velocity is the feed-forward
derivative plus a fraction ``gain`` of the position error per tick:
``xdot = ydot + gain (y - ydot dt - x) / dt``. The QP is solved by
:class:`~teleoplog.control.qp.DenseQP`: the previous tick's active set first (one KKT
solve, kept only if it meets the optimality conditions), else proxsuite (dense, box
constraints, warm-started). When it is infeasible (a com_x target outside the
support polygon, or beyond what the velocity bounds allow in one tick), the constraints
are relaxed in priority order, each level a QP over the same 38 velocities on its own
solver: (1) the com_x equality becomes a heavily weighted cost term (the CoM then goes
as close to its target as the polygon allows; the soles' 12 equality rows remain); (2)
in "zmp" mode, the ZMP rows are dropped as well (the capture point's rows become the
CoM's static ones); (3) the static support rows are dropped as well. In "zmp" mode the
relaxed com_x cost aims the capture point at the target (the CoM follows it without
overshoot) instead of the CoM in one tick. The relaxed constraints are reported; if
nothing is feasible the robot holds its configuration ("failed"). The IK never returns
NaN.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control.config import IKConfig
from teleoplog.control.kinematics import Kinematics
from teleoplog.control.limits import JointVelocityBoxes
from teleoplog.control.qp import DenseQP, QPSolution
from teleoplog.control.robot import REPORTED_FRAMES, RobotModel
from teleoplog.control.support_limit import SupportPolygonLimit
from teleoplog.control.support_polygon import SupportPolygon
from teleoplog.control.tasks import ChannelTask, FramePositionTask, S1Tasks, s1_tasks
from teleoplog.errors import ConfigError

RELAXATION_LEVELS: dict[str, tuple[tuple[str, ...], ...]] = {
    "com": (("com_x",), ("com_x", "support_polygon")),
    "zmp": (("com_x",), ("com_x", "zmp"), ("com_x", "zmp", "support_polygon")),
}
"""What each successive relaxation drops, per support method."""

RELAXED_EQUALITY = "com_x"
"""The equality channel that the first relaxation level moves into the cost."""

_sum = np.add.reduce


@dataclass(slots=True)
class IKResult:
    """One tick of the IK.

    ``q`` (nq) and ``qdot`` (nv) are the command and the velocity that led to it;
    ``joint_positions`` (computed on access: ``q[joint_q_indices]``) the 32 controlled
    joints in the order of ``joint_names``;
    ``reference`` and ``achieved`` (forward kinematics of ``q``) are on ``channels``
    (REFERENCE_CHANNELS); ``relaxed`` names the constraints that had to be relaxed
    ("com_x", "zmp", "support_polygon"); ``solve_status`` is "solved", "relaxed" or "failed"
    (then the robot held its configuration). ``task_errors`` (with the soles' drift from
    their placements at reset, ``sole_references``) and ``frames`` are computed on access.
    """

    q: np.ndarray
    qdot: np.ndarray
    joint_names: tuple[str, ...]
    joint_q_indices: np.ndarray
    channels: tuple[str, ...]
    reference: np.ndarray
    achieved: np.ndarray
    relaxed: tuple[str, ...]
    solve_status: str
    iterations: int
    sole_references: Sequence[pin.SE3]
    frame_names: tuple[str, ...]
    frame_placements: tuple[pin.SE3, ...]

    @property
    def joint_positions(self) -> np.ndarray:
        """The 32 controlled joint positions, in the order of ``joint_names`` (a new array)."""
        return self.q[self.joint_q_indices]

    @property
    def task_errors(self) -> dict[str, float]:
        """Reference minus achieved per task: m or rad; norms for the hands; soles' drift (m)."""
        error = dict(zip(self.channels, (self.reference - self.achieved).tolist(), strict=True))
        errors = {c: error.pop(c) for c in ("com_x", "com_y", "waist_z")}
        for side in ("r", "l"):
            axes = np.array([error.pop(f"{side}_hand_{a}") for a in "xyz"])
            errors[f"{side}_hand"] = float(np.linalg.norm(axes))
        errors.update(error)  # the postures
        placements = dict(zip(self.frame_names, self.frame_placements, strict=True))
        for name, reference in zip(("l_sole", "r_sole"), self.sole_references, strict=True):
            drift = placements[name].translation - reference.translation
            errors[name] = float(np.sqrt(drift @ drift))
        return errors

    @property
    def frames(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World pose (xyz, quaternion xyzw) of root_link, hands, head and soles."""
        return {
            name: (
                placement.translation.copy(),
                pin.Quaternion(placement.rotation).coeffs().copy(),
            )
            for name, placement in zip(self.frame_names, self.frame_placements, strict=True)
        }

    @property
    def joint_position_map(self) -> dict[str, float]:
        """The controlled joint positions by name."""
        return dict(zip(self.joint_names, self.joint_positions.tolist(), strict=True))

    def achieved_on(self, channels: Sequence[str]) -> np.ndarray:
        """The achieved values on the given channels, in that order."""
        position = {c: i for i, c in enumerate(self.channels)}
        return self.achieved[[position[c] for c in channels]]


def achieved_reference(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    """Forward kinematics of q on REFERENCE_CHANNELS, each channel read as S1's task on it
    reads it (the CoM, a frame's world position, a joint), on ``robot.data``."""
    model, data = robot.model, robot.data
    com = pin.centerOfMass(model, data, q)  # also runs forward kinematics
    pin.updateFramePlacements(model, data)
    values = []
    for source, index, axis in _reference_sources(robot):
        if source == "com":
            values.append(com[axis])
        elif source == "frame":
            values.append(data.oMf[index].translation[axis])
        else:
            values.append(q[index])
    return np.array(values)


@functools.lru_cache(maxsize=8)
def _reference_sources(robot: RobotModel) -> tuple[tuple[str, int, int], ...]:
    """(source, frame id or q index, axis) of each of REFERENCE_CHANNELS, from S1's tasks."""
    tasks = s1_tasks(robot, IKConfig())
    sources: dict[str, tuple[str, int, int]] = {}
    for task in (*tasks.equalities, *tasks.costs):
        for k, channel in enumerate(task.channels):
            axis = task.axes.start + k
            if isinstance(task, FramePositionTask):
                sources[channel] = ("frame", robot.frame_id(task.frame), axis)
            else:
                sources[channel] = ("com", 0, axis)
    for channel, index in zip(tasks.posture.channels, tasks.posture.q_indices, strict=True):
        sources[channel] = ("q", int(index), 0)
    return tuple(sources[c] for c in REFERENCE_CHANNELS)


def _blocks(sizes: Sequence[int], start: int = 0) -> list[slice]:
    """Consecutive row blocks of these sizes from ``start``."""
    bounds = np.cumsum([start, *sizes]).tolist()
    return [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def _positions(channels: Sequence[str], of: Sequence[str]) -> np.ndarray:
    """Positions of ``of`` in ``channels``."""
    return np.array([channels.index(c) for c in of], dtype=np.intp)


def _rows_of(
    channels: Sequence[str], of: Sequence[str], scalar: bool = False
) -> int | slice | np.ndarray:
    """Positions of ``of`` in ``channels``: a slice when they are consecutive (a view, no
    gather), else an index array; with ``scalar``, one channel's position as an int."""
    positions = _positions(channels, of)
    first = int(positions[0])
    if scalar and len(positions) == 1:
        return first
    if np.array_equal(positions, np.arange(first, first + len(positions))):
        return slice(first, first + len(positions))
    return positions


class WholeBodyIK:
    """The whole-body QP controller S1 on a :class:`RobotModel`; call :meth:`step` per tick.

    The QP is assembled from task and limit objects (:mod:`teleoplog.control.tasks`,
    :class:`~teleoplog.control.limits.JointVelocityBoxes`,
    :class:`~teleoplog.control.support_limit.SupportPolygonLimit`), each writing its rows
    into preallocated slices of one Hessian, one equality and one inequality matrix; the
    rows of each task are found by channel name once, here. Internally the joint-space
    arrays are in the model's order (``q[7:]``, ``v[6:]``), so a tick needs no
    gather/scatter; results are reported on the robot's ``joint_names``.
    """

    def __init__(
        self, robot: RobotModel, config: IKConfig | None = None, tasks: S1Tasks | None = None
    ) -> None:
        self.robot = robot
        self.config = config if config is not None else IKConfig()
        self.tasks = tasks if tasks is not None else s1_tasks(robot, self.config)
        channels = self.tasks.channels
        if sorted(channels) != sorted(REFERENCE_CHANNELS):
            raise ValueError(
                "the IK's tasks must track each of REFERENCE_CHANNELS once, got "
                + ", ".join(channels)
            )
        self._frame_names = (
            *REPORTED_FRAMES, *(f for f in self.tasks.frames if f not in REPORTED_FRAMES)
        )
        kinematics = self._kinematics = Kinematics(robot, self._frame_names)
        self._model = robot.model
        nv = self._nv = robot.nv
        # Channel tasks, in the order of the achieved vector's parts (= tasks.channels).
        self._channel_tasks: tuple[ChannelTask, ...] = (
            *self.tasks.equalities, *self.tasks.costs
        )
        for task in (*self._channel_tasks, *self.tasks.contacts):
            task.bind(kinematics)
        self._posture = self.tasks.posture
        self._posture_achieved = self._posture.achieved
        # achieved (in tasks.channels' order) to REFERENCE_CHANNELS: None when the same.
        self._achieved_order = (
            None if channels == REFERENCE_CHANNELS else _positions(channels, REFERENCE_CHANNELS)
        )
        # Cartesian cost rows: one block of Jt per task, rows scaled by sqrt(w) / L.
        costs = self.tasks.costs
        cost_channels = [c for t in costs for c in t.channels]
        self._Jt = np.zeros((len(cost_channels), nv))
        self._cost_positions = _rows_of(REFERENCE_CHANNELS, cost_channels)
        row_scale = np.sqrt(np.array([t.weight for t in costs for _ in t.channels]))
        row_scale /= self.config.cartesian_scale
        self._cost_row_scale = row_scale
        """sqrt(w) / L of each Cartesian cost row."""
        self._row_scale = np.repeat(row_scale[:, None], nv, axis=1)  # a same-shape product
        self._negative_row_scale = -row_scale
        self._weighted_error = np.zeros(len(cost_channels))
        # Postural term: the Hessian's diagonal with the damping lambda.
        self._diagonal = np.full(nv, self.config.damping)
        self._diagonal[6:] += self._posture.diagonal
        self._posture_positions = _rows_of(REFERENCE_CHANNELS, self._posture.channels)
        # Equalities: the contacts' rows first, then the channel equalities, the relaxable
        # one (com_x) last, so that a relaxed QP keeps a leading block of rows.
        equalities = sorted(self.tasks.equalities,
                            key=lambda t: t.channels == (RELAXED_EQUALITY,))
        if [t.channels for t in equalities].count((RELAXED_EQUALITY,)) != 1:
            raise ValueError(f"the IK needs exactly one {RELAXED_EQUALITY} equality")
        contact_rows = sum(c.rows for c in self.tasks.contacts)
        n_equalities = contact_rows + sum(len(t.channels) for t in equalities)
        self._A = np.zeros((n_equalities, nv))
        self._b = np.zeros(n_equalities)
        self._contact_error = np.zeros(contact_rows)
        self._b_contacts = self._b[:contact_rows]
        # Each task's rows: the channel tasks' in Jt (costs) or A (equalities), the
        # contacts' in A and in their error buffer (b = rate * error).
        contacts = self.tasks.contacts
        contact_slices = _blocks([c.rows for c in contacts])
        equality_slices = _blocks([len(t.channels) for t in equalities], contact_rows)
        cost_slices = _blocks([len(t.channels) for t in costs])
        rows_of_task = {
            **{id(t): self._Jt[at] for t, at in zip(costs, cost_slices, strict=True)},
            **{id(t): self._A[at] for t, at in zip(equalities, equality_slices, strict=True)},
        }
        self._channel_updates = tuple((t.update, rows_of_task[id(t)]) for t in self._channel_tasks)
        self._contact_updates = tuple(
            (c.update, self._A[at], self._contact_error[at])
            for c, at in zip(contacts, contact_slices, strict=True)
        )
        self._equality_blocks = tuple(
            (self._b[at], _rows_of(REFERENCE_CHANNELS, t.channels, scalar=True))
            for t, at in zip(equalities, equality_slices, strict=True)
        )
        self._com_x_row = n_equalities - 1
        self._kept_equalities = n_equalities - 1
        """The rows that remain when com_x is relaxed (every row before it)."""
        self._com_x_scale = math.sqrt(equalities[-1].weight) / self.config.cartesian_scale
        # Limits: the joints' box, the support polygon.
        to_model = np.array([robot.joint_names.index(j) for j in robot.model_order])
        self._joint_boxes = JointVelocityBoxes(
            robot.lower_position_limits[to_model], robot.upper_position_limits[to_model],
            robot.velocity_limits[to_model],
        )
        self._support = SupportPolygonLimit(
            self.config.support_method, self.config.support_margin, self.config.zmp_com_depth,
            self.config.gravity,
        )
        # Per-tick buffers, filled in place (a tick allocates only what it returns).
        self._H = np.zeros((nv, nv))
        self._H_diagonal = self._H.reshape(-1)[:: nv + 1]  # a view of H's diagonal
        self._g = np.zeros(nv)
        self._displacement = np.zeros(nv)
        self._lower_box = np.full(nv, -np.inf)  # the floating base is free
        self._upper_box = np.full(nv, np.inf)
        self._joint_lower, self._joint_upper = self._lower_box[6:], self._upper_box[6:]
        self._channel_maps: dict[tuple[str, ...], np.ndarray | None] = {}
        self._last_channels: Sequence[str] | None = None
        self._last_index: np.ndarray | None = None
        self._last_width = 0
        self.reset()

    # -- state ---------------------------------------------------------------------------

    def reset(self, q: np.ndarray | None = None) -> None:
        """Start from q (home by default); the soles are then held where they are in q."""
        if q is None:
            q = self.robot.home_configuration()
        q = np.array(q, dtype=np.float64)
        if q.shape != (self.robot.nq,) or not np.all(np.isfinite(q)):
            raise ConfigError(f"IK reset needs a finite configuration of size {self.robot.nq}")
        norm = np.linalg.norm(q[3:7])
        if norm < 1e-9:
            raise ConfigError("IK reset configuration has a zero base quaternion")
        q[3:7] /= norm
        self._q = q
        self._update_kinematics(q)
        for contact in self.tasks.contacts:
            contact.hold(self._kinematics)
        self._update_kinematics(q)  # the contacts' errors against what they now hold
        self._sole_references = [c.target for c in self.tasks.contacts]
        support, nv = self._support, self._nv
        rows = support.place(self.robot.support_polygon(q), nv)
        self.support_polygon: SupportPolygon = support.polygon
        self.shrunk_support_polygon: SupportPolygon = support.shrunk
        self.com_support_polygon: SupportPolygon = support.com_polygon
        self._C = np.zeros((rows, nv))
        self._lower_in = np.full(rows, -np.inf)
        self._upper_in = np.zeros(rows)
        eps, max_iter = self.config.solver_eps_abs, self.config.solver_max_iter
        step = self.config.active_set_step
        self._qp = DenseQP(nv, len(self._b), rows, eps, max_iter, step)
        self._relaxation_levels = [
            (level, DenseQP(nv, self._kept_equalities, rows, eps, max_iter, step))
            for level in RELAXATION_LEVELS[self.config.support_method]
        ]
        self._Hr = np.zeros((nv, nv))
        self._gr = np.zeros(nv)
        self._Cr = np.zeros((rows, nv))
        self._upper_in_r = np.zeros(rows)
        self._previous_reference: np.ndarray | None = None

    @property
    def q(self) -> np.ndarray:
        """The current configuration (the last command)."""
        return self._q.copy()

    def _update_kinematics(self, q: np.ndarray) -> None:
        """The tick's kinematics (:class:`Kinematics`), the achieved reference, and the tasks'
        Jacobians (into Jt and A) and the contacts' errors: every task is read once here."""
        kinematics = self._kinematics
        kinematics.update(q)
        achieved = np.concatenate(
            [update(kinematics, rows) for update, rows in self._channel_updates]
            + [self._posture_achieved(q)]
        )
        for update, rows, error in self._contact_updates:
            update(kinematics, rows, error)
        order = self._achieved_order
        self._achieved = achieved if order is None else achieved[order]

    def _canonical(self, values: np.ndarray, channels: Sequence[str], what: str) -> np.ndarray:
        """The values on REFERENCE_CHANNELS (a copy), checked for shape and finiteness."""
        values = np.asarray(values, dtype=np.float64)
        if channels is not self._last_channels or not isinstance(channels, tuple):
            key = tuple(channels)
            index = self._channel_maps.get(key)
            if index is None:
                position = {c: i for i, c in enumerate(key)}
                missing = [c for c in REFERENCE_CHANNELS if c not in position]
                if missing:
                    raise ConfigError(f"IK {what} lacks channels: {', '.join(missing)}")
                index = np.array([position[c] for c in REFERENCE_CHANNELS], dtype=np.intp)
                if key == REFERENCE_CHANNELS:
                    index = None  # already in order: no gather
                self._channel_maps[key] = index
            self._last_channels, self._last_index, self._last_width = channels, index, len(key)
        if values.shape != (self._last_width,):
            raise ConfigError(
                f"IK {what} has shape {values.shape}, expected ({self._last_width},) "
                "for its channels"
            )
        index = self._last_index
        canonical = values.copy() if index is None else values[index]
        if not math.isfinite(_sum(canonical)):
            pairs = zip(REFERENCE_CHANNELS, canonical.tolist(), strict=True)
            bad = [c for c, v in pairs if not math.isfinite(v)]
            raise ConfigError(f"IK {what} is not finite on: {', '.join(bad)}")
        return canonical

    # -- one tick ------------------------------------------------------------------------

    def step(
        self,
        reference: np.ndarray,
        channels: Sequence[str] = REFERENCE_CHANNELS,
        reference_velocity: np.ndarray | None = None,
        dt: float = 0.01,
    ) -> IKResult:
        """Track one reference sample for one tick of dt seconds (S1); returns the command.

        ``reference`` holds at least the 20 REFERENCE_CHANNELS, in the order of
        ``channels``; ``reference_velocity`` (same channels) is the feed-forward, by
        default the backward finite difference of the references (zero on the first tick).
        """
        if not (math.isfinite(dt) and dt > 0.0):
            raise ConfigError(f"IK time step must be > 0 s, got {dt}")
        r = self._canonical(reference, channels, "reference")
        if reference_velocity is not None:
            rdot = self._canonical(reference_velocity, channels, "reference velocity")
        elif self._previous_reference is None:
            rdot = np.zeros_like(r)
        else:
            rdot = (r - self._previous_reference) / dt
        self._previous_reference = r
        self._dt = dt
        cfg, kinematics, posture = self.config, self._kinematics, self._posture
        q, nv = self._q, self._nv
        # Reference velocities of every channel: feed-forward + gain * (error at the step's
        # start).
        start = r - rdot * dt
        gain = cfg.task_gain / dt
        desired = start - self._achieved
        desired *= gain
        desired += rdot
        # Cartesian terms f_i (com_y, waist height, hands), rows scaled by sqrt(w) / L:
        # H = Jt' Jt + diag(w_j + lambda), g = -Jt' (sqrt(w) / L xdot) - w_j qdot_j^r (S1).
        Jt = self._Jt  # the tasks' Jacobians, filled by _update_kinematics
        Jt *= self._row_scale
        H = np.matmul(Jt.T, Jt, out=self._H)
        self._H_diagonal += self._diagonal
        weighted = np.multiply(
            desired[self._cost_positions], self._negative_row_scale, out=self._weighted_error
        )
        g = np.matmul(weighted, Jt, out=self._g)
        # Postural terms g_j: the posture channels; the untracked joints pulled toward home.
        posture.add_to_linear(q, desired[self._posture_positions], gain, g[6:])
        # Equalities: both soles held (6D each), com_x.
        equality_gain = cfg.constraint_gain / dt
        np.multiply(self._contact_error, equality_gain, out=self._b_contacts)
        achieved = self._achieved
        for b_rows, at in self._equality_blocks:
            b_rows[:] = rdot[at] + equality_gain * (start[at] - achieved[at])
        # Support polygon: linearised CoM (and optionally the ZMP) inside the shrunk hull.
        support = self._support
        support.fill(kinematics, dt, self._C, self._upper_in)
        # Box: joint velocity bounds and position limits over the step.
        lower_box, upper_box = self._lower_box, self._upper_box
        self._joint_boxes.fill(q[7:], dt, cfg.limit_gain, self._joint_lower, self._joint_upper)
        # Solve; relax when infeasible (the com_x target outside the polygon skips the try).
        target_x = kinematics.com[0] + dt * self._b[self._com_x_row]
        solution: QPSolution | None = None
        if support.x_range[0] <= target_x <= support.x_range[1]:
            solution = self._qp.solve(
                H, g, self._A, self._b, self._C, self._lower_in, self._upper_in,
                lower_box, upper_box,
            )
        relaxed: tuple[str, ...] = ()
        if solution is not None and solution.ok:
            status = "solved"
            v = solution.x
        else:
            relaxed, solution = self._solve_relaxed(H, g)
            if solution.ok:
                v = solution.x
                status = "relaxed"
            else:
                v = np.zeros(nv)
                status = "failed"
        # The solver meets the bounds to its tolerance; make them exact (the base's are inf).
        np.minimum(v, upper_box, out=v)
        np.maximum(v, lower_box, out=v)
        q_next = pin.integrate(self._model, q, np.multiply(v, dt, out=self._displacement))
        support.record(kinematics, v)
        self._q = q_next
        self._update_kinematics(q_next)
        return self._result(q_next, v, r, relaxed, status, solution.iterations)

    def _solve_relaxed(self, H: np.ndarray, g: np.ndarray) -> tuple[tuple[str, ...], QPSolution]:
        """S1 relaxed level by level (RELAXATION_LEVELS) until a level is feasible.

        The com_x equality row becomes the cost term ``w ||(J_com,x qdot - xdot) / L||^2``
        (w = relaxed_com_x_weight); a dropped inequality row gets a zero row and no bound.
        """
        A, b, C = self._A, self._b, self._C
        Hr, gr, Cr = self._Hr, self._gr, self._Cr
        # The other equalities' rows only (a zero com_x row would make the KKT system of
        # DenseQP's active-set step singular).
        kept = self._kept_equalities
        Ar, br = A[:kept], b[:kept]
        upper = self._upper_in_r
        # The com_x target, brought into the support polygon's x extent, as a cost row.
        support = self._support
        com_x = self._kinematics.com[0]
        x_lo, x_hi = support.x_range
        dt = self._dt
        reachable = min(max(com_x + b[self._com_x_row] * dt, x_lo), x_hi)
        row = A[self._com_x_row] * self._com_x_scale
        # "com": the CoM there in one tick; "zmp": its capture point (the CoM then follows
        # without overshoot, the ZMP rows bounding how fast the capture point moves).
        target = (reachable - com_x) / support.horizon * self._com_x_scale
        np.add(H, np.outer(row, row), out=Hr)
        np.subtract(g, row * target, out=gr)
        solution: QPSolution | None = None
        for level, qp in self._relaxation_levels:
            Cr[:] = C
            upper[:] = self._upper_in
            support.relax(level, dt, Cr, upper)
            solution = qp.solve(
                Hr, gr, Ar, br, Cr, self._lower_in, upper, self._lower_box, self._upper_box
            )
            if solution.ok:
                return level, solution
        assert solution is not None
        return (), solution

    def _result(
        self, q: np.ndarray, v: np.ndarray, r: np.ndarray, relaxed: tuple[str, ...],
        status: str, iterations: int,
    ) -> IKResult:
        return IKResult(
            q.copy(), v, self.robot.joint_names, self.robot.q_indices, REFERENCE_CHANNELS,
            r, self._achieved, relaxed, status, iterations, self._sole_references,
            self._frame_names, self._kinematics.placements,
        )
