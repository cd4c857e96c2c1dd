"""Fig. S7/S8: points predicted 1 s and 2 s ahead (S30 errors, Mann-Whitney tests)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplog.analysis.ahead import (
    AheadConfig,
    ahead_errors,
    ahead_table,
    constant_velocity_points,
    delayed_points,
    s30_errors,
)
from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.grid import history_windows, prediction_grid
from teleoplog.analysis.motions import EvalMotion
from teleoplog.errors import ConfigError


def _ramp(speed: float = 0.05, rest_s: float = 1.0, motion_s: float = 4.0) -> EvalMotion:
    """A hand moving at constant speed for motion_s after rest_s of rest, at 100 Hz."""
    n_rest, n_motion = int(rest_s * 100), int(motion_s * 100)
    t = np.arange(n_rest + n_motion + 100) * 0.01
    x = speed * np.clip(t - rest_s, 0.0, motion_s)
    values = np.stack([x, 0.5 * x], axis=1)
    return EvalMotion(Path("ramp.mcap"), "ramp", (t * 1e9).round().astype(np.int64), values,
                      ("r_hand_x", "r_hand_y"), n_rest, n_rest + n_motion)


def test_grid_predicts_within_the_motion_every_stride():
    motion = _ramp()
    grid = prediction_grid(motion, 1.0, 0.1)
    assert grid.lead == 100 and grid.step == 10
    assert grid.times[0] == motion.onset and grid.targets[-1] <= motion.end
    assert np.all(np.diff(grid.times) == 10) and np.all(grid.targets - grid.times == 100)
    assert len(prediction_grid(motion, 10.0, 0.1).times) == 0


def test_delayed_and_constant_velocity_errors_on_a_ramp():
    """Delayed by h on a ramp of speed v: the error is v h; constant velocity is exact."""
    motion = _ramp(speed=0.05)
    for horizon in (1.0, 2.0):
        grid = prediction_grid(motion, horizon, 0.1)
        truth = motion.values[grid.targets]
        delayed = s30_errors(delayed_points(motion, grid), truth)
        assert np.allclose(delayed, [0.05 * horizon, 0.025 * horizon])
        steady = grid.times >= motion.onset + 10
        velocity = constant_velocity_points(motion, grid, 0.1)
        assert np.allclose(velocity[steady], truth[steady])


def test_history_windows_are_edge_padded():
    values = np.arange(10.0)[:, None]
    windows = history_windows(values, np.array([1, 9]), 4, 2)
    assert windows[:, :, 0].tolist() == [[0.0, 0.0, 0.0, 1.0], [3.0, 5.0, 7.0, 9.0]]


def test_s30_of_nothing_is_left_out():
    assert np.all(np.isnan(s30_errors(np.zeros((0, 3)), np.zeros((0, 3)))))


def test_ahead_config_checks():
    with pytest.raises(ConfigError):
        AheadConfig(horizons_s=(0.0,))
    with pytest.raises(ConfigError):
        AheadConfig(channels=("nope",)).channels_of(("r_hand_x",))


@pytest.fixture(scope="module")
def sample_ahead(multiple_tasks):
    model, motions = multiple_tasks
    results = ahead_errors(motions, ProMPForecaster(model), AheadConfig())
    return results, ahead_table(results)


def test_promp_beats_the_delayed_trajectory_at_both_horizons(sample_ahead, multiple_tasks):
    """Fig. S7/S8 on the whole sample Multiple Tasks test set (Mann-Whitney p < 1e-3)."""
    _, motions = multiple_tasks
    results, table = sample_ahead
    assert [r.horizon_s for r in results] == [1.0, 2.0]
    for horizon in ("1s", "2s"):
        cell = table["all"]["hands"][horizon]
        assert set(cell["methods"]) == {"promp", "constant_velocity", "delayed"}
        test = next(t for t in cell["mann_whitney"] if {t["a"], t["b"]} == {"promp", "delayed"})
        assert test["better"] == "promp" and test["p_value"] < 1e-3
        assert cell["methods"]["promp"]["median"] < cell["methods"]["delayed"]["median"]
    assert results[0].errors["promp"].shape == (len(motions), 6)


def test_ahead_table_groups_and_pools(sample_ahead):
    results, table = sample_ahead
    assert set(table) == {"bottle_reaching", "box_handling", "all"}
    assert list(table["all"]) == [*results[0].channels, "hands"]
    pooled = table["all"]["hands"]["1s"]["methods"]["delayed"]["n"]
    assert pooled == np.isfinite(results[0].errors["delayed"]).sum()
    split = sum(table[g]["hands"]["1s"]["methods"]["delayed"]["n"]
                for g in ("bottle_reaching", "box_handling"))
    assert split == pooled
