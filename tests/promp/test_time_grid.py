"""The tick-grid tables give the rows the direct evaluation gives (to rounding)."""

import numpy as np

from teleoplog.promp.anticipation import phases_at
from teleoplog.promp.basis import RBFBasis
from teleoplog.promp.time_grid import TimeGridTable
from teleoplog.timebase import TICK_NS


def _basis_rows(times_ns: np.ndarray) -> np.ndarray:
    return RBFBasis(25)(phases_at(times_ns, 1.3, 2_000_000_000))


def test_rows_on_and_off_the_grid_and_past_the_saturation_match_direct_evaluation():
    table = TimeGridTable(_basis_rows, saturation_ns=2e9 / 1.3 + TICK_NS)
    for t_ns in (0, 7 * TICK_NS, 150 * TICK_NS, 900 * TICK_NS, 3_000_001, 155 * TICK_NS + 1):
        np.testing.assert_allclose(table.row(t_ns), _basis_rows(np.array([t_ns]))[0],
                                   rtol=0, atol=1e-15)
        times = t_ns + np.arange(51) * TICK_NS
        np.testing.assert_allclose(table.rows(t_ns, 51), _basis_rows(times), rtol=0, atol=1e-15)
    # Past the saturation every row is the phase-1 row.
    np.testing.assert_array_equal(table.row(10**12), _basis_rows(np.array([10**12]))[0])
    assert not table.row(0).flags.writeable


def test_negative_times_are_evaluated_directly():
    table = TimeGridTable(_basis_rows, saturation_ns=2e9)
    np.testing.assert_array_equal(table.row(-TICK_NS), _basis_rows(np.array([-TICK_NS]))[0])
