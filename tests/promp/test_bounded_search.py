import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from teleoplog.promp.bounded_search import minimize_bounded


def _traced(function, trace):
    def traced(x):
        trace.append(float(x))
        return function(float(x))
    return traced


@pytest.mark.parametrize("seed", range(5))
def test_same_iterates_and_minimum_as_scipys_bounded_brent(seed):
    """The port evaluates the same points in the same order as scipy's method="bounded"."""
    rng = np.random.default_rng(seed)
    for _ in range(40):
        centre, wobble = rng.uniform(-1.0, 2.0), rng.uniform(0.5, 6.0)

        def function(x, centre=centre, wobble=wobble):
            return float(np.cos(wobble * x) + (x - centre) ** 2 + 0.1 * x ** 3)

        lower, upper = np.sort(rng.uniform(-2.0, 3.0, 2))
        xatol = 10.0 ** rng.uniform(-6, -2)
        theirs, ours = [], []
        result = minimize_scalar(_traced(function, theirs), bounds=(lower, upper),
                                 method="bounded", options={"xatol": xatol})
        x, fx = minimize_bounded(_traced(function, ours), lower, upper, xatol=xatol)
        assert ours == theirs
        assert (x, fx) == (float(result.x), float(result.fun))


def test_minimum_at_a_bound_and_evaluation_budget():
    x, fx = minimize_bounded(lambda x: x, 1.0, 2.0, xatol=1e-8)
    assert 1.0 <= x < 1.0 + 1e-6 and fx == x
    calls = []
    minimize_bounded(_traced(lambda x: (x - 0.3) ** 2, calls), 0.0, 1.0, xatol=1e-12,
                     max_evaluations=5)
    assert len(calls) == 5
