"""Bounded 1-D minimisation (Brent's method), for the alpha searches of S18.

The same iteration as ``scipy.optimize.minimize_scalar(method="bounded")`` (scipy's
``_minimize_scalar_bounded``, after Forsythe, Malcolm and Moler's ``fmin``): the same
evaluation points in the same order, hence the same result, without scipy's per-iteration
overhead (numpy calls on scalars, the result object), which is a large share of a refit's
1-D search when each evaluation is cheap. ``tests/promp/test_bounded_search.py`` checks
the iterates against scipy's.
"""

from __future__ import annotations

import math
from collections.abc import Callable

SQRT_EPS = math.sqrt(2.2e-16)
GOLDEN_MEAN = 0.5 * (3.0 - math.sqrt(5.0))


def minimize_bounded(function: Callable[[float], float], lower: float, upper: float,
                     xatol: float = 1e-5, max_evaluations: int = 500) -> tuple[float, float]:
    """(x, f(x)) of the minimum of ``function`` on [lower, upper] found by Brent's method
    (golden sections and parabolic steps), to within ``xatol``."""
    a, b = float(lower), float(upper)
    fulc = a + GOLDEN_MEAN * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    fx = function(xf)
    evaluations = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > tol2 - 0.5 * (b - a):
        golden = True
        if abs(e) > tol1:                                   # try a parabolic fit
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and q * (a - xf) < p < q * (b - xf):
                rat = (p + 0.0) / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    rat = tol1 * _sign(xm - xf)
            else:
                golden = True
        if golden:                                          # a golden-section step
            e = (a - xf) if xf >= xm else (b - xf)
            rat = GOLDEN_MEAN * e
        x = xf + _sign(rat) * max(abs(rat), tol1)
        fu = function(x)
        evaluations += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc in (xf, nfc):
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if evaluations >= max_evaluations:
            break
    return xf, fx


def _sign(value: float) -> float:
    """scipy's ``np.sign(v) + (v == 0)``: 1 for v >= 0 (and -0), -1 below."""
    return -1.0 if value < 0.0 else 1.0
