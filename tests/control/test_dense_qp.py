"""DenseQP: the active-set step gives the QP's optimum, proxsuite takes over when it cannot."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.control.qp import ACTIVE_SET, DenseQP

N, N_EQ, N_IN = 12, 3, 4


def drifting_qps(seed: int, steps: int, drift: float):
    """A strictly convex QP whose gradient and equality targets drift step by step, with
    inequality rows and box bounds that become active and inactive along the way."""
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(N + 3, N))
    H = M.T @ M + 0.1 * np.eye(N)
    A, C = rng.normal(size=(N_EQ, N)), rng.normal(size=(N_IN, N))
    g0, g1, b0 = rng.normal(size=N) * 3.0, rng.normal(size=N) * 3.0, rng.normal(size=N_EQ)
    lower, upper = np.full(N_IN, -np.inf), np.full(N_IN, 0.3)
    lower_box, upper_box = np.full(N, -0.4), np.full(N, 0.4)
    for k in range(steps):
        phase = drift * k
        g = np.cos(phase) * g0 + np.sin(phase) * g1
        b = 0.1 * np.cos(2.0 * phase) * b0
        yield H, g, A, b, C, lower, upper, lower_box, upper_box


def reference(problem) -> np.ndarray:
    """The optimum by proxsuite alone, cold, to a tight tolerance."""
    solution = DenseQP(N, N_EQ, N_IN, 1e-11, 10_000, active_set_step=False).solve(*problem)
    assert solution.ok
    return solution.x


def test_active_set_step_finds_the_optimum_and_hands_over_when_the_set_changes():
    qp = DenseQP(N, N_EQ, N_IN, 1e-8, 200)
    statuses, active_changes, previous = [], 0, None
    for problem in drifting_qps(seed=1, steps=300, drift=0.01):
        H, g, A, b, C, lower, upper, lower_box, upper_box = problem
        solution = qp.solve(*problem)
        assert solution.ok
        x = solution.x
        assert np.abs(x - reference(problem)).max() <= 1e-6
        statuses.append(solution.status)
        active = tuple(np.isclose(x, lower_box, atol=1e-9) | np.isclose(x, upper_box, atol=1e-9))
        active += tuple(C @ x >= upper - 1e-9)
        active_changes += previous is not None and active != previous
        previous = active
        if solution.status == ACTIVE_SET:  # exact: the equalities to rounding, the bounds met
            assert solution.iterations == 0
            assert np.abs(A @ x - b).max() <= 1e-12
            assert np.all(x >= lower_box - 1e-8) and np.all(x <= upper_box + 1e-8)
            assert np.all(C @ x <= upper + 1e-8)
    steps = statuses.count(ACTIVE_SET)
    assert active_changes >= 5  # the active set does change along the drift ...
    assert 0.5 * len(statuses) < steps < len(statuses) - active_changes // 2  # ... handed over


def test_without_the_step_proxsuite_solves_every_time():
    qp = DenseQP(N, N_EQ, N_IN, 1e-8, 200, active_set_step=False)
    for problem in drifting_qps(seed=2, steps=50, drift=0.01):
        solution = qp.solve(*problem)
        assert solution.ok and solution.status != ACTIVE_SET


def test_an_infeasible_problem_is_not_taken_by_the_step():
    qp = DenseQP(N, N_EQ, N_IN, 1e-8, 200)
    problems = list(drifting_qps(seed=3, steps=5, drift=0.01))
    for problem in problems:
        assert qp.solve(*problem).ok
    H, g, A, b, C, lower, upper, lower_box, upper_box = problems[-1]
    impossible = b + 100.0  # no x in the box meets A x = b
    solution = qp.solve(H, g, A, impossible, C, lower, upper, lower_box, upper_box)
    assert not solution.ok and solution.status != ACTIVE_SET
    assert qp.solve(*problems[-1]).ok  # and the next feasible one is solved again


@pytest.mark.parametrize("seed", [4, 5])
def test_jumps_between_problems_are_still_solved_exactly(seed):
    qp = DenseQP(N, N_EQ, N_IN, 1e-8, 200)
    for problem in drifting_qps(seed=seed, steps=40, drift=0.7):  # large changes per step
        solution = qp.solve(*problem)
        assert solution.ok
        assert np.abs(solution.x - reference(problem)).max() <= 1e-6
