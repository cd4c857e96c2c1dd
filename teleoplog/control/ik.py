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

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from teleoplog.channels import POSTURE_CHANNELS, REFERENCE_CHANNELS
from teleoplog.control.config import IKConfig
from teleoplog.control.limits import JointVelocityBoxes
from teleoplog.control.qp import DenseQP, QPSolution
from teleoplog.control.robot import (
    BASE_FRAME,
    HEAD_FRAME,
    SOLE_FRAMES,
    RobotModel,
)
from teleoplog.control.support_polygon import SupportPolygon
from teleoplog.control.tasks import HAND_TASK_FRAMES, build_task_layout
from teleoplog.errors import ConfigError

N_EQUALITIES = 13
"""Rows of S1's equality: 6 per sole, 1 for com_x."""
N_SOLE_EQUALITIES = 12
"""The soles' rows (first): what remains of the equality once com_x is relaxed."""

RELAXATION_LEVELS: dict[str, tuple[tuple[str, ...], ...]] = {
    "com": (("com_x",), ("com_x", "support_polygon")),
    "zmp": (("com_x",), ("com_x", "zmp"), ("com_x", "zmp", "support_polygon")),
}
"""What each successive relaxation drops, per support method."""

ZMP_COM_DEPTH = IKConfig.zmp_com_depth
"""The default of ``IKConfig.zmp_com_depth``: in "zmp" mode, how far (m) inside the ZMP's
polygon the CoM's projection is held.

Cart-table: c_ddot = g / c_z (c - zmp). A CoM at rest on the ZMP polygon's edge can only be
accelerated outward (or held): the ZMP rows allow it at most g / c_z times its depth
inward, so from depth 0 it never comes back. Held ZMP_COM_DEPTH inside, it can always be
accelerated back by g ZMP_COM_DEPTH / c_z (0.18 m/s^2 on the iCub at home)."""


def capture_lead(com_height: float, gravity: float, dt: float) -> float:
    """alpha of the discrete capture point ``xi_k = c_k + alpha cdot_(k-1)`` (s).

    With the ZMP rows' finite-difference cart-table model, ``cdot_k = cdot_(k-1) +
    omega^2 dt (c_k - zmp_k)`` (omega^2 = g / c_z) and ``c_(k+1) = c_k + cdot_k dt``, this
    alpha (the positive root of ``omega^2 alpha^2 + omega^2 dt alpha - 1 = 0``, about
    1/omega - dt/2) makes ``xi_(k+1) - zmp_k = lambda (xi_k - zmp_k)``, lambda =
    1 / (1 - alpha omega^2 dt) > 1: the capture point diverges from the ZMP, the CoM
    converges to it. So while xi stays in a polygon, a ZMP in that polygon (zmp = xi) keeps
    it there and the CoM with it: the state stays viable; a CoM moving toward an edge too
    fast to be stopped with the ZMP inside has its xi beyond it.
    """
    return 0.5 * (math.sqrt(dt * dt + 4.0 * com_height / gravity) - dt)


_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL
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
        error = self.reference - self.achieved
        errors = {
            "com_x": float(error[0]), "com_y": float(error[1]), "waist_z": float(error[2]),
            "r_hand": float(np.linalg.norm(error[3:6])),
            "l_hand": float(np.linalg.norm(error[6:9])),
        }
        errors.update(zip(POSTURE_CHANNELS, error[9:].tolist(), strict=True))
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
    """Forward kinematics of q on REFERENCE_CHANNELS (com_x, com_y, waist_z, hands, postures)."""
    model, data = robot.model, robot.data
    com = pin.centerOfMass(model, data, q)  # also runs forward kinematics
    pin.updateFramePlacements(model, data)
    hands = [data.oMf[robot.frame_id(f)].translation for f in HAND_TASK_FRAMES]
    waist_z = data.oMf[robot.frame_id(BASE_FRAME)].translation[2]
    postures = [q[robot.q_index[c]] for c in POSTURE_CHANNELS]
    return np.concatenate([com[:2], [waist_z], hands[0], hands[1], postures])


class WholeBodyIK:
    """The whole-body QP controller S1 on a :class:`RobotModel`; call :meth:`step` per tick.

    Internally the joint-space arrays are in the model's order (``q[7:]``, ``v[6:]``), so
    a tick needs no gather/scatter; results are reported on the robot's ``joint_names``.
    """

    def __init__(self, robot: RobotModel, config: IKConfig | None = None) -> None:
        self.robot = robot
        self.config = config if config is not None else IKConfig()
        self.layout = build_task_layout(robot, self.config)
        model = robot.model
        self._model = model
        self._data = model.createData()
        self._data_com = self._data.com[0]  # a live view of the CoM in data (read per tick)
        # Frame order of every per-tick list: root_link, r_hand, l_hand, head, l_sole, r_sole.
        self._frame_names = (
            BASE_FRAME, *HAND_TASK_FRAMES, HEAD_FRAME, SOLE_FRAMES["l"], SOLE_FRAMES["r"]
        )
        self._fids = [robot.frame_id(f) for f in self._frame_names]
        self._models = (model,) * len(self._fids)  # the arguments of one frame update each
        self._datas = (self._data,) * len(self._fids)
        self._posture_q = self.layout.posture_q
        self._channel_maps: dict[tuple[str, ...], np.ndarray | None] = {}
        self._last_channels: Sequence[str] | None = None
        self._last_index: np.ndarray | None = None
        self._last_width = 0
        nv = model.nv
        self._nv = nv
        to_model = np.array([robot.joint_names.index(j) for j in robot.model_order])
        self._joint_boxes = JointVelocityBoxes(
            robot.lower_position_limits[to_model], robot.upper_position_limits[to_model],
            robot.velocity_limits[to_model],
        )
        # Per-tick buffers, filled in place (a tick allocates only what it returns).
        self._Jt = np.zeros((len(self.layout.cartesian_channels), nv))
        # sqrt(w) / L of each row, over the whole row (a same-shape product is cheaper).
        self._row_scale = np.repeat(self.layout.cartesian_row_scale[:, None], nv, axis=1)
        self._negative_row_scale = -self.layout.cartesian_row_scale
        self._weighted_error = np.zeros(len(self.layout.cartesian_channels))
        self._H = np.zeros((nv, nv))
        self._H_diagonal = self._H.reshape(-1)[:: nv + 1]  # a view of H's diagonal
        self._g = np.zeros(nv)
        self._joint_velocity = np.zeros(nv - 6)
        self._displacement = np.zeros(nv)
        self._zmp = self.config.support_method == "zmp"
        self._A = np.zeros((N_EQUALITIES, nv))
        self._b = np.zeros(N_EQUALITIES)
        self._lower_box = np.full(nv, -np.inf)  # the floating base is free
        self._upper_box = np.full(nv, np.inf)
        self._joint_lower, self._joint_upper = self._lower_box[6:], self._upper_box[6:]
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
        self._sole_references = [self._placements[4].copy(), self._placements[5].copy()]
        polygon = self.robot.support_polygon(q)
        shrunk = polygon.shrunk(self.config.support_margin)
        if not shrunk.is_valid():
            raise ConfigError(
                f"support margin {self.config.support_margin} m is larger than the feet allow"
            )
        # The CoM's own polygon: the ZMP's shrunk by zmp_com_depth in "zmp" mode (a CoM at
        # rest on the ZMP's edge could not be brought back), the same polygon otherwise.
        depth = self.config.zmp_com_depth
        com_polygon = shrunk.shrunk(depth) if self._zmp else shrunk
        if not com_polygon.is_valid():
            raise ConfigError(
                f"support margin {self.config.support_margin} m plus the CoM's "
                f"{depth} m inside the ZMP's polygon is larger than the feet allow"
            )
        self.support_polygon: SupportPolygon = polygon
        self.shrunk_support_polygon: SupportPolygon = shrunk
        self.com_support_polygon: SupportPolygon = com_polygon
        self._support_x_range = (
            com_polygon.vertices[:, 0].min(), com_polygon.vertices[:, 0].max()
        )
        self._support_normals = com_polygon.normals.copy()
        self._support_offsets = com_polygon.offsets.copy()
        self._zmp_offsets = shrunk.offsets.copy()
        rows = len(shrunk.offsets) * (2 if self._zmp else 1)
        nv = self._nv
        self._NJ = np.zeros((len(shrunk.offsets), nv))
        self._C = np.zeros((rows, nv))
        self._lower_in = np.full(rows, -np.inf)
        self._upper_in = np.zeros(rows)
        eps, max_iter = self.config.solver_eps_abs, self.config.solver_max_iter
        step = self.config.active_set_step
        self._qp = DenseQP(nv, N_EQUALITIES, rows, eps, max_iter, step)
        self._relaxation_levels = [
            (level, DenseQP(nv, N_SOLE_EQUALITIES, rows, eps, max_iter, step))
            for level in RELAXATION_LEVELS[self.config.support_method]
        ]
        self._Hr = np.zeros((nv, nv))
        self._gr = np.zeros(nv)
        self._Cr = np.zeros((rows, nv))
        self._upper_in_r = np.zeros(rows)
        self._com_x_scale = (
            math.sqrt(self.config.relaxed_com_x_weight) / self.config.cartesian_scale
        )
        self._previous_reference: np.ndarray | None = None
        self._com_velocity = np.zeros(3)

    @property
    def q(self) -> np.ndarray:
        """The current configuration (the last command)."""
        return self._q.copy()

    def _update_kinematics(self, q: np.ndarray) -> None:
        """Joint Jacobians, the used frames' placements, CoM and its Jacobian: once per tick.

        ``jacobianCenterOfMass`` with q runs the forward kinematics and fills the joint
        Jacobians (``data.J``) as ``computeJointJacobians`` would, to the bit.
        """
        model, data = self._model, self._data
        self._Jcom = pin.jacobianCenterOfMass(model, data, q, True)
        placements = tuple(map(pin.updateFramePlacement, self._models, self._datas, self._fids))
        self._placements = placements
        com = self._com = self._data_com.copy()
        # The forward kinematics on REFERENCE_CHANNELS (what the references are compared to).
        self._achieved = np.concatenate((
            com[:2], placements[0].translation[2:], placements[1].translation,
            placements[2].translation, q[self._posture_q],
        ))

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
        cfg, lay = self.config, self.layout
        model, data, q, nv = self._model, self._data, self._q, self._nv
        Jcom, com, placements, fids = self._Jcom, self._com, self._placements, self._fids
        # Reference velocities of every channel: feed-forward + gain * (error at the step's
        # start); the channels are com_x, the Cartesian cost rows (1:9), the postures (9:).
        start = r - rdot * dt
        gain = cfg.task_gain / dt
        desired = start - self._achieved
        desired *= gain
        desired += rdot
        # Cartesian terms f_i (com_y, waist height, hands), rows scaled by sqrt(w) / L:
        # H = Jt' Jt + diag(w_j + lambda), g = -Jt' (sqrt(w) / L xdot) - w_j qdot_j^r (S1).
        Jt, jacobian = self._Jt, pin.getFrameJacobian
        Jt[0] = Jcom[1]
        Jt[1] = jacobian(model, data, fids[0], _LWA)[2]
        Jt[2:5] = jacobian(model, data, fids[1], _LWA)[:3]
        Jt[5:8] = jacobian(model, data, fids[2], _LWA)[:3]
        Jt *= self._row_scale
        H = np.matmul(Jt.T, Jt, out=self._H)
        self._H_diagonal += lay.diagonal
        weighted = np.multiply(desired[1:9], self._negative_row_scale, out=self._weighted_error)
        g = np.matmul(weighted, Jt, out=self._g)
        # Postural terms g_j: the posture channels; the untracked joints pulled toward home.
        joint_velocity = np.subtract(lay.joint_home, q[7:], out=self._joint_velocity)
        joint_velocity *= gain
        joint_velocity[lay.posture_slots] = desired[9:]
        joint_velocity *= lay.joint_weight
        g[6:] -= joint_velocity
        # Equalities: both soles held (6D each), com_x.
        A, b = self._A, self._b
        equality_gain = cfg.constraint_gain / dt
        A[0:6] = jacobian(model, data, fids[4], _LOCAL)
        A[6:12] = jacobian(model, data, fids[5], _LOCAL)
        references = self._sole_references
        log6 = pin.log6
        np.multiply(log6(placements[4].actInv(references[0])).vector, equality_gain, out=b[0:6])
        np.multiply(log6(placements[5].actInv(references[1])).vector, equality_gain, out=b[6:12])
        ci = lay.com_x_channel
        A[12] = Jcom[0]
        b[12] = rdot[ci] + equality_gain * (start[ci] - com[0])
        # Support polygon: linearised CoM (and optionally the ZMP) inside the shrunk hull.
        normals = self._support_normals
        m = len(self._support_offsets)
        NJ = np.matmul(normals, Jcom[:2], out=self._NJ)
        C, upper_in = self._C, self._upper_in
        np.subtract(self._support_offsets, normals @ com[:2], out=upper_in[:m])
        # _com_horizon: how far ahead (s) the support rows and the relaxed com_x look.
        if not self._zmp:
            np.multiply(NJ, dt, out=C[:m])
            self._com_horizon = dt
        else:
            # Capture point xi = c + alpha cdot instead of c + cdot dt (see capture_lead).
            horizon = self._com_horizon = dt + capture_lead(com[2], cfg.gravity, dt)
            np.multiply(NJ, horizon, out=C[:m])
            lever = com[2] / (cfg.gravity * dt)
            np.multiply(NJ, -lever, out=C[m:])
            zmp_depth = self._zmp_offsets - normals @ com[:2]
            upper_in[m:] = zmp_depth - lever * (normals @ self._com_velocity[:2])
        # Box: joint velocity bounds and position limits over the step.
        lower_box, upper_box = self._lower_box, self._upper_box
        self._joint_boxes.fill(q[7:], dt, cfg.limit_gain, self._joint_lower, self._joint_upper)
        # Solve; relax when infeasible (the com_x target outside the polygon skips the try).
        target_x = com[0] + dt * b[12]
        solution: QPSolution | None = None
        if self._support_x_range[0] <= target_x <= self._support_x_range[1]:
            solution = self._qp.solve(
                H, g, A, b, C, self._lower_in, upper_in, lower_box, upper_box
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
        q_next = pin.integrate(model, q, np.multiply(v, dt, out=self._displacement))
        if self._zmp:
            self._com_velocity = Jcom @ v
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
        # The soles' rows only (a zero com_x row would make the KKT system of DenseQP's
        # active-set step singular).
        Ar, br = A[:N_SOLE_EQUALITIES], b[:N_SOLE_EQUALITIES]
        upper = self._upper_in_r
        # The com_x target, brought into the support polygon's x extent, as a cost row.
        com_x = self._com[0]
        x_lo, x_hi = self._support_x_range
        dt = self._dt
        reachable = min(max(com_x + b[12] * dt, x_lo), x_hi)
        row = A[12] * self._com_x_scale
        # "com": the CoM there in one tick; "zmp": its capture point (the CoM then follows
        # without overshoot, the ZMP rows bounding how fast the capture point moves).
        target = (reachable - com_x) / self._com_horizon * self._com_x_scale
        np.add(H, np.outer(row, row), out=Hr)
        np.subtract(g, row * target, out=gr)
        m = len(self._support_offsets)
        solution: QPSolution | None = None
        for level, qp in self._relaxation_levels:
            Cr[:] = C
            upper[:] = self._upper_in
            if "zmp" in level:  # the ZMP rows dropped, the capture point's made static
                np.multiply(self._NJ, dt, out=Cr[:m])
                Cr[m:] = 0.0
                upper[m:] = np.inf
            if "support_polygon" in level:
                Cr[:m] = 0.0
                upper[:m] = np.inf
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
            self._frame_names, self._placements,
        )
