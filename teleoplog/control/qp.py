"""proxsuite's dense QP, kept alive between ticks, with an exact active-set step first.

Solves ``min 1/2 x'Hx + g'x  s.t.  Ax = b,  l <= Cx <= u,  l_box <= x <= u_box``; S1 is
put in that form by :mod:`teleoplog.control.ik`.

From one tick to the next the problem changes a little and its active set (the
inequality rows and box bounds met with equality) seldom does. So each solve first tries
the previous solution's active set: the equality-constrained QP with those constraints
held as equalities is one KKT system,

    [H   G'] [x     ]   [-g]        G = [A; C_active; I_active] (rows of the identity for
    [G   0 ] [lambda] = [ h],       the active box bounds), h = [b; their bounds],

solved by LU (LAPACK ``dgesv``). Its solution is the QP's optimum when it is feasible
(every inequality and bound met to ``eps_abs``), the multipliers of the active
constraints have their sign (>= 0 on an upper bound, <= 0 on a lower bound) and the
system's residual is below ``eps_abs`` (and no multiplier is huge, which would mean a
nearly singular system): then it is returned (status ``ACTIVE_SET``, 0
iterations), exact where proxsuite would stop at its tolerance. Otherwise proxsuite
solves: the first solve initialises it (and its preconditioner), later ones call
``update`` and start from its previous result; its solution's active set (the dual
variables that are not zero, :data:`DUAL_ZERO`) is the one tried next.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from teleoplog.control.proxsuite_backend import proxsuite

_sum = np.add.reduce
_min = np.minimum.reduce  # ndarray.min without its Python-level wrapper (the same ufunc)
_max = np.maximum.reduce
_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
_MAX_ITER = proxsuite.proxqp.QPSolverOutput.PROXQP_MAX_ITER_REACHED
_INFEASIBLE = proxsuite.proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE
_STATUS_NAMES = {status: status.name for status in proxsuite.proxqp.QPSolverOutput}
"""The name of each proxsuite status (an enum's ``.name`` is slow to look up per tick)."""

ACTIVE_SET = "ACTIVE_SET"
"""Status of a solution found by the active-set step (proxsuite's are its status names)."""
DUAL_ZERO = 1e-12
"""proxsuite's dual variables below this (relative to the largest, at least 1 in scale) are
zeros: a warm start leaves values such as 1e-70 on bounds no longer active."""
MAX_MULTIPLIER = 1e6
"""An active-set solution with a larger multiplier (a nearly dependent active set, whose
KKT system is nearly singular) is left to proxsuite; S1's are below 30 on the benchmark."""


@dataclass(slots=True)
class QPSolution:
    """x, whether it is usable (solved, or stopped at max_iter with a tiny residual), status.

    ``status`` is proxsuite's status name, or :data:`ACTIVE_SET` (``iterations`` 0) for a
    solution of the active-set step.
    """

    x: np.ndarray
    ok: bool
    status: str
    iterations: int
    primal_residual: float


@dataclass(frozen=True)
class _ActiveSet:
    """The active constraints of a solution: rows of C and box bounds, upper or lower."""

    rows: np.ndarray
    rows_upper: np.ndarray
    box: np.ndarray
    box_upper: np.ndarray

    @functools.cached_property
    def sign(self) -> np.ndarray:
        """+1 where a held constraint (rows, then box bounds) is an upper bound, else -1:
        the sign its multiplier must have."""
        return np.where(np.concatenate((self.rows_upper, self.box_upper)), 1.0, -1.0)


class DenseQP:
    """One proxsuite dense QP of fixed size, reused tick after tick.

    ``active_set_step`` (default on) tries the previous solution's active set first (see
    the module's docstring).
    """

    def __init__(
        self, n: int, n_eq: int, n_in: int, eps_abs: float, max_iter: int,
        active_set_step: bool = True,
    ) -> None:
        self.n, self.n_eq, self.n_in = n, n_eq, n_in
        self._eps_abs = eps_abs
        self._max_iter = max_iter
        self._active_set_step_on = active_set_step
        self._active: _ActiveSet | None = None
        self._kkt_for: _ActiveSet | None = None  # the active set self._kkt is laid out for
        self._kkt = self._kkt_rhs = np.zeros(0)
        self._qp = self._new_solver()
        self._initialised = False

    def _new_solver(self) -> proxsuite.proxqp.dense.QP:
        qp = proxsuite.proxqp.dense.QP(self.n, self.n_eq, self.n_in, True)
        self._results = qp.results  # the solver's own results, updated by each solve
        qp.settings.eps_abs = self._eps_abs
        qp.settings.eps_rel = 0.0
        qp.settings.max_iter = self._max_iter
        # The default (1e-4) flags feasible problems of this scaling as infeasible.
        qp.settings.eps_primal_inf = 1e-8
        qp.settings.verbose = False
        qp.settings.initial_guess = (
            proxsuite.proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        )
        return qp

    def reset(self) -> None:
        """Forget the previous solution (the next solve starts cold, re-preconditioned)."""
        self._qp = self._new_solver()
        self._initialised = False
        self._active = None

    def solve(
        self,
        H: np.ndarray, g: np.ndarray,
        A: np.ndarray, b: np.ndarray,
        C: np.ndarray, lower: np.ndarray, upper: np.ndarray,
        lower_box: np.ndarray, upper_box: np.ndarray,
    ) -> QPSolution:
        """Solve with the given matrices: the active-set step, else proxsuite warm-started.

        A warm-started proxsuite solve declared infeasible (proxsuite may say so of a
        feasible problem from a poor starting point) is retried once from a cold start.
        """
        if self._active is not None:
            solution = self._solve_on_active_set(
                self._active, H, g, A, b, C, lower, upper, lower_box, upper_box
            )
            if solution is not None:
                return solution
        if self._initialised:
            # By keyword: measured 0.7 us cheaper than positionally (overload resolution).
            self._qp.update(
                H=H, g=g, A=A, b=b, C=C, l=lower, u=upper, l_box=lower_box, u_box=upper_box
            )
            solution = self._run()
            if solution.ok or solution.status != _INFEASIBLE.name:
                if not solution.ok:
                    self.reset()
                return solution
            self.reset()
        self._qp.init(H, g, A, b, C, lower, upper, lower_box, upper_box)
        self._initialised = True
        solution = self._run()
        if not solution.ok:
            # A failed solve leaves an iterate that would poison the next warm start.
            self.reset()
        return solution

    def _run(self) -> QPSolution:
        self._qp.solve()
        results = self._results
        info = results.info
        x = results.x.copy()  # results.x is a view of the solver's memory
        status = info.status
        residual = info.pri_res
        ok = math.isfinite(_sum(x)) and (
            status == _SOLVED or (status == _MAX_ITER and residual <= 1e-6)
        )
        self._active = None
        if ok and self._active_set_step_on:
            z = results.z  # > 0 on an active upper bound, < 0 on a lower one
            active = np.abs(z) > DUAL_ZERO * max(1.0, float(np.abs(z).max(initial=0.0)))
            rows, box = np.flatnonzero(active[: self.n_in]), np.flatnonzero(active[self.n_in :])
            self._active = _ActiveSet(rows, z[rows] > 0.0, box, z[self.n_in + box] > 0.0)
        return QPSolution(x, ok, _STATUS_NAMES[status], info.iter, residual)

    def _solve_on_active_set(
        self, active: _ActiveSet,
        H: np.ndarray, g: np.ndarray,
        A: np.ndarray, b: np.ndarray,
        C: np.ndarray, lower: np.ndarray, upper: np.ndarray,
        lower_box: np.ndarray, upper_box: np.ndarray,
    ) -> QPSolution | None:
        """The optimum if ``active`` is its active set (checked), else None."""
        n, n_eq = self.n, self.n_eq
        rows, box = active.rows, active.box
        held_rows, held_box = n + n_eq + len(rows), n + n_eq + len(rows) + len(box)
        if active is not self._kkt_for:  # a new layout: zeros, and the box rows' unit entries
            self._kkt = np.zeros((held_box, held_box))
            self._kkt[np.arange(held_rows, held_box), box] = 1.0
            self._kkt_rhs = np.zeros(held_box)
            self._kkt_for = active
        K, rhs = self._kkt, self._kkt_rhs
        K[:n, :n] = H
        K[n : n + n_eq, :n] = A
        np.negative(g, out=rhs[:n])
        rhs[n : n + n_eq] = b
        if len(rows):
            K[n + n_eq : held_rows, :n] = C[rows]
            rhs[n + n_eq : held_rows] = np.where(active.rows_upper, upper[rows], lower[rows])
        if len(box):
            rhs[held_rows:] = np.where(active.box_upper, upper_box[box], lower_box[box])
        K[:n, n:] = K[n:, :n].T
        _, _, solution, info = lapack.dgesv(K.T, rhs)  # K is symmetric: K.T is its F-order
        if info != 0:
            return None
        x = solution[:n]
        eps = self._eps_abs
        # Feasibility: the smallest slack of every bound and row (negative: violated).
        slack = min(_min(x - lower_box), _min(upper_box - x))
        if self.n_in:
            Cx = C @ x
            slack = min(slack, _min(upper - Cx), _min(Cx - lower))
        if not slack >= -eps:
            return None
        if not _max(np.abs(solution[n:]), initial=0.0) <= MAX_MULTIPLIER:
            return None
        # Right signs: >= 0 on an upper bound, <= 0 on a lower one (False for a NaN).
        if not _min(solution[n + n_eq :] * active.sign, initial=0.0) >= 0.0:
            return None
        residual = K @ solution
        residual -= rhs
        if not residual @ residual <= eps * eps:  # also False for a NaN
            return None
        return QPSolution(x, True, ACTIVE_SET, 0, max(0.0, -slack))
