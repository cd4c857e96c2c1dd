"""The oracle predictor (Table S2's bound): the delayed signal until the first moment the
design allows, then exactly the operator's true value tau_b ahead (S17, S26)."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.channels import HAND_CHANNELS
from teleoplog.errors import ConfigError
from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import Observation, PredictorConfig
from teleoplog.predict.oracle import OraclePredictor
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog.timebase import TICK_NS

CHANNELS = ("r_hand_x", "r_hand_y", "r_hand_z")
TAU_F = 300_000_000
TAU_B = 300_000_000


def _truth() -> tuple[np.ndarray, np.ndarray]:
    """1 s at rest, a 2 s reach of 20 cm along x, 1 s at rest (100 Hz)."""
    stamps = np.arange(400, dtype=np.int64) * TICK_NS
    t = stamps / 1e9
    progress = np.clip((t - 1.0) / 2.0, 0.0, 1.0)
    values = np.zeros((len(t), 3))
    values[:, 0] = 0.1 * (1 - np.cos(np.pi * progress))
    values[:, 2] = 0.05 * np.sin(np.pi * progress)
    return stamps, values


def _run(predictor: OraclePredictor, stamps: np.ndarray, values: np.ndarray):
    """Every sample arrives TAU_F after it was sent; one output per tick."""
    outputs = []
    for now in range(int(stamps[0]), int(stamps[-1]) + TAU_F + 1, TICK_NS):
        arriving = [Observation(int(s), int(s) + TAU_F, v)
                    for s, v in zip(stamps, values, strict=True)
                    if now - TICK_NS < s + TAU_F <= now]
        outputs.append((now, predictor.step(now, arriving, TAU_B)))
    return outputs


def _expected(stamps: np.ndarray, values: np.ndarray, times: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(times, stamps, values[:, c]) for c in range(values.shape[1])],
                    axis=1)


def test_before_the_first_moment_delayed_after_it_the_truth():
    stamps, values = _truth()
    config = PredictorConfig()
    oracle = OraclePredictor(CHANNELS, stamps, values, config, blended=False)
    assert oracle.onset_ns is not None and 1.0e9 <= oracle.onset_ns < 1.2e9
    outputs = _run(oracle, stamps, values)
    start = oracle.first_send_ns + TAU_F  # the arrival of the first sample after the window
    assert oracle.started_ns == start
    before = [(now, out) for now, out in outputs if now < start]
    after = [(now, out) for now, out in outputs if now >= start]
    assert before and after
    assert all(out.reference is None for now, out in before if now < stamps[0] + TAU_F)
    for now, out in [(n, o) for n, o in before if n >= stamps[0] + TAU_F]:
        latest = stamps[stamps + TAU_F <= now][-1]
        np.testing.assert_array_equal(out.reference, values[stamps == latest][0])
        assert out.predicted is None and not out.beta.any()
    for now, out in after:
        times = now + TAU_B + np.arange(1 + config.horizon_ticks) * TICK_NS
        truth = _expected(stamps, values, times)
        np.testing.assert_allclose(out.reference, truth[0], atol=1e-12)
        np.testing.assert_allclose(out.horizon, truth[1:], atol=1e-12)


def test_blended_in_like_the_promp_then_the_truth():
    stamps, values = _truth()
    oracle = OraclePredictor(CHANNELS, stamps, values, PredictorConfig())
    outputs = _run(oracle, stamps, values)
    start = oracle.started_ns
    betas = [out.beta[0] for now, out in outputs if now >= start]
    assert betas[0] == 0.0 and np.all(np.diff(betas) >= 0)        # S28: from 0, rising
    done = [(now, out) for now, out in outputs if now >= start + 100 * TICK_NS]
    for now, out in done:
        np.testing.assert_allclose(out.reference,
                                   _expected(stamps, values, np.array([now + TAU_B]))[0],
                                   atol=1e-12)


def test_a_still_trajectory_is_never_compensated():
    stamps = np.arange(100, dtype=np.int64) * TICK_NS
    values = np.zeros((100, 3))
    oracle = OraclePredictor(CHANNELS, stamps, values)
    assert oracle.onset_ns is None
    assert all(out.mode in ("idle", "delayed") for _, out in _run(oracle, stamps, values))


def test_the_factory_needs_the_truth():
    with pytest.raises(ConfigError, match="true trajectory"):
        make_predictor("oracle", None, channels=CHANNELS)


def test_in_a_replay_the_oracle_beats_the_delayed_signal(test_log):
    rms = {}
    for predictor in ("oracle", "delayed"):
        _, summary = replay_log(test_log, None, None, ReplayConfig(predictor=predictor, ik=False))
        rms[predictor] = np.array([summary["feedback_rms"][c] for c in HAND_CHANNELS])
        assert summary["modes"].get("prescient", 0) > 0 or predictor == "delayed"
    assert np.all(rms["oracle"] <= rms["delayed"] + 1e-9)
    assert rms["oracle"].mean() < 0.5 * rms["delayed"].mean()
