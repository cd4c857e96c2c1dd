"""proxsuite's dense QP, kept alive between ticks: box constraints, warm start, update().

Solves ``min 1/2 x'Hx + g'x  s.t.  Ax = b,  l <= Cx <= u,  l_box <= x <= u_box``; S1 is
put in that form by :mod:`teleoplog.control.ik`. The first solve initialises the solver
(and its preconditioner); later ones call ``update`` and start from the previous result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from teleoplog.control.proxsuite_backend import proxsuite

_sum = np.add.reduce
_SOLVED = proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
_MAX_ITER = proxsuite.proxqp.QPSolverOutput.PROXQP_MAX_ITER_REACHED
_INFEASIBLE = proxsuite.proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE
_STATUS_NAMES = {status: status.name for status in proxsuite.proxqp.QPSolverOutput}
"""The name of each proxsuite status (an enum's ``.name`` is slow to look up per tick)."""


@dataclass(slots=True)
class QPSolution:
    """x, whether it is usable (solved, or stopped at max_iter with a tiny residual), status."""

    x: np.ndarray
    ok: bool
    status: str
    iterations: int
    primal_residual: float


class DenseQP:
    """One proxsuite dense QP of fixed size, reused tick after tick."""

    def __init__(self, n: int, n_eq: int, n_in: int, eps_abs: float, max_iter: int) -> None:
        self.n, self.n_eq, self.n_in = n, n_eq, n_in
        self._eps_abs = eps_abs
        self._max_iter = max_iter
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

    def solve(
        self,
        H: np.ndarray, g: np.ndarray,
        A: np.ndarray, b: np.ndarray,
        C: np.ndarray, lower: np.ndarray, upper: np.ndarray,
        lower_box: np.ndarray, upper_box: np.ndarray,
    ) -> QPSolution:
        """Solve with the given matrices, warm-started from the previous solve.

        A warm-started solve declared infeasible (proxsuite may say so of a feasible problem
        from a poor starting point) is retried once from a cold start.
        """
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
        return QPSolution(x, ok, _STATUS_NAMES[status], info.iter, residual)
