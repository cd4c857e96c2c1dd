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


def test_the_task_banks_table_is_every_tasks_prior_mean(trained_model):
    from teleoplog.promp.recognition import RunningDistances, TaskBank
    from teleoplog.timebase import NS_PER_S

    bank = TaskBank(trained_model)
    longest_ns = int(bank.durations_s.max() * NS_PER_S)
    for t_ns in (0, 37 * TICK_NS, (longest_ns // TICK_NS) * TICK_NS, 3 * longest_ns, 5_000_001):
        direct = bank.predicted(np.array([t_ns / NS_PER_S]))[:, 0, :]           # [K, C]
        np.testing.assert_allclose(bank.mean_table.row(t_ns), direct, rtol=0, atol=1e-12)
    # The running S17 distances (table rows, one observation at a time) equal the batch ones.
    rng = np.random.default_rng(0)
    times_ns = np.arange(40) * TICK_NS
    y = rng.normal(size=(40, len(trained_model.channels))) * 0.05
    running, batch = RunningDistances(bank), RunningDistances(bank)
    for t_ns, row in zip(times_ns.tolist(), y, strict=True):
        running.add(t_ns, row)
    batch.add_batch(times_ns / NS_PER_S, y)
    np.testing.assert_allclose(running.distances, batch.distances, rtol=1e-12)


def test_beyond_the_largest_table_rows_are_evaluated_directly():
    from teleoplog.promp.time_grid import MAX_GRID_ROWS

    slow = lambda times_ns: RBFBasis(25)(phases_at(times_ns, 0.01, 2_000_000_000))  # noqa: E731
    table = TimeGridTable(slow, saturation_ns=1e15)
    beyond = (MAX_GRID_ROWS + 5) * TICK_NS
    np.testing.assert_array_equal(table.row(beyond), slow(np.array([beyond]))[0])
    np.testing.assert_allclose(table.rows(beyond - 10 * TICK_NS, 20),
                               slow(beyond - 10 * TICK_NS + np.arange(20) * TICK_NS), atol=1e-15)
