"""The LSTM baseline of Appendix IV-H (skipped without PyTorch)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from teleoplog.analysis.ahead import s30_errors
from teleoplog.analysis.grid import history_windows, prediction_grid
from teleoplog.analysis.lstm import (
    LSTMBaseline,
    LSTMConfig,
    torch_available,
    train_lstm,
    trained_lstm,
    training_windows,
)
from teleoplog.analysis.motions import EvalMotion

torch = pytest.importorskip("torch", reason="needs the 'lstm' extra (torch)")
pytestmark = pytest.mark.extra

CHANNELS = ("r_hand_x", "r_hand_z")


def _motions(seed: int, count: int) -> list[EvalMotion]:
    """Smooth point-to-point motions (minimum jerk) of random amplitude and duration."""
    rng = np.random.default_rng(seed)
    motions = []
    for i in range(count):
        duration = rng.uniform(3.0, 5.0)
        amplitude = rng.uniform(0.05, 0.2, size=2) * rng.choice([-1, 1], size=2)
        t = np.arange(int((duration + 2.0) * 100)) * 0.01
        phase = np.clip((t - 1.0) / duration, 0.0, 1.0)
        shape = 10 * phase**3 - 15 * phase**4 + 6 * phase**5
        values = 0.3 + np.outer(shape, amplitude)
        onset, end = 100, 100 + int(duration * 100)
        motions.append(EvalMotion(Path(f"m{i}.mcap"), "reach", (t * 1e9).round().astype(np.int64),
                                  values, CHANNELS, onset, end))
    return motions


def test_torch_is_found():
    assert torch_available()


def test_windows_are_k_steps_in_and_out_at_10_hz():
    motion = _motions(0, 1)[0]
    inputs, targets = training_windows([motion], [0, 1], 1.0, LSTMConfig())
    grid = prediction_grid(motion, 1.0, 0.1)
    assert inputs.shape == targets.shape == (len(grid.times), 10, 2)
    assert np.array_equal(inputs[:, -1], motion.values[grid.times])
    assert np.array_equal(targets[:, 0], motion.values[grid.times + 10])
    assert np.array_equal(targets[:, -1], motion.values[grid.targets])


def test_the_batched_cell_is_torch_nn_lstm():
    from teleoplog.analysis.lstm import _forward, _init_params

    params = _init_params(torch, 2, [5], hidden=10, k=4)
    x = torch.randn(2, 3, 7, generator=torch.Generator().manual_seed(1))
    batched = _forward(torch, params, x)
    lstm, linear = torch.nn.LSTM(1, 10, batch_first=True), torch.nn.Linear(10, 4)
    with torch.no_grad():
        for m in range(2):
            lstm.weight_ih_l0.copy_(params["w_ih"][m][:, None])
            lstm.weight_hh_l0.copy_(params["w_hh"][m])
            lstm.bias_ih_l0.copy_(params["b_ih"][m])
            lstm.bias_hh_l0.copy_(params["b_hh"][m])
            linear.weight.copy_(params["w_out"][m])
            linear.bias.copy_(params["b_out"][m])
            _, (h, _) = lstm(x[m][..., None])
            assert torch.allclose(linear(h[-1]), batched[m], atol=1e-6)


@pytest.fixture(scope="module")
def small_baseline():
    config = LSTMConfig(epochs=15, n_seeds=2)
    return train_lstm(_motions(1, 24), CHANNELS, 1.0, config), config


def test_training_is_seeded(small_baseline):
    baseline, config = small_baseline
    again = train_lstm(_motions(1, 24), CHANNELS, 1.0, config)
    assert all(np.array_equal(baseline.params[k], again.params[k]) for k in baseline.params)
    assert not np.array_equal(baseline.params["w_hh"][0], baseline.params["w_hh"][2])
    assert baseline.final_loss.shape == (2, 2) and np.all(np.isfinite(baseline.final_loss))


def test_the_lstm_learns_to_anticipate(small_baseline):
    """On new motions of the same kind, 1 s ahead: better than the delayed trajectory."""
    baseline, _ = small_baseline
    lstm_errors, delayed_errors = [], []
    for motion in _motions(2, 6):
        grid = prediction_grid(motion, 1.0, 0.1)
        histories = history_windows(motion.values, grid.times, baseline.steps, 10)
        predicted = baseline.predict(histories)
        truth = motion.values[grid.targets]
        assert predicted.shape == (2, len(grid.times), 2)
        lstm_errors.append(s30_errors(predicted, truth[None]).mean())
        delayed_errors.append(s30_errors(motion.values[grid.times], truth).mean())
    assert np.mean(lstm_errors) < 0.7 * np.mean(delayed_errors)


def test_saved_networks_predict_the_same(small_baseline, tmp_path):
    baseline, config = small_baseline
    baseline.save(tmp_path / "lstm.npz")
    loaded = LSTMBaseline.load(tmp_path / "lstm.npz")
    histories = np.random.default_rng(0).normal(0.3, 0.05, (5, baseline.steps, 2))
    assert np.array_equal(loaded.predict(histories), baseline.predict(histories))
    assert loaded.config == config and loaded.channels == CHANNELS


def test_the_cache_reuses_the_trained_networks(tmp_path):
    motions, config = _motions(3, 4), LSTMConfig(epochs=1, n_seeds=1)
    first = trained_lstm(motions, CHANNELS, 1.0, config, cache_dir=tmp_path)
    cached = list(tmp_path.glob("lstm_1s_*.npz"))
    assert len(cached) == 1
    second = trained_lstm(motions, CHANNELS, 1.0, config, cache_dir=tmp_path)
    assert all(np.array_equal(first.params[k], second.params[k]) for k in first.params)
    trained_lstm(motions, CHANNELS, 1.0, LSTMConfig(epochs=2, n_seeds=1), cache_dir=tmp_path)
    assert len(list(tmp_path.glob("lstm_1s_*.npz"))) == 2
