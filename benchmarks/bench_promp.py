"""Per-tick cost of the prescient predictor (S19-S26), against movement_primitives' ProMP.

Steady state of one 100 Hz tick with 20 channels: condition every channel's ProMP on one
new observation (S19-S22, rank-1 updates batched over channels), then anticipate (the
posterior mean at the reference phase and at the 50 horizon phases, S26). Target: <= 50 us
on one core (CPU time of the benchmark's thread, so that other processes on a shared
machine count less). The peer (``pip install movement_primitives``, if importable) does the same
tick with ``ProMP.condition_position`` then ``mean_trajectory``; it conditions one joint
ProMP over all channels, so it is also compared with our joint-covariance posterior.
Also measured: the whole ``PrescientPredictor.step`` over a replayed motion, and its mean per
tick over no-IK replays of sample test motions (refits included).

Run: ``.venv/bin/python benchmarks/bench_promp.py [--quick]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.home import home_vector
from teleoplog.predict.factory import make_predictor
from teleoplog.predict.interface import Observation, PredictorConfig
from teleoplog.promp import (
    ChannelwisePosterior,
    Demonstration,
    JointPosterior,
    RBFBasis,
    train_model,
)
from teleoplog.timebase import NS_PER_S, TICK_NS

N_CHANNELS = 20
HORIZON = 50
DT_PHASE = 0.01 / 6.0   # one tick of a 6 s motion


def _prior(rng: np.random.Generator, m: int, demos: int = 6):
    weights = rng.standard_normal((demos, N_CHANNELS * m)) * 0.05
    mean = weights.mean(axis=0)
    joint = np.cov(weights.T, bias=True) + 1e-8 * np.eye(N_CHANNELS * m)
    blocks = joint.reshape(N_CHANNELS, m, N_CHANNELS, m)[np.arange(N_CHANNELS), :,
                                                         np.arange(N_CHANNELS), :]
    return mean.reshape(N_CHANNELS, m), np.ascontiguousarray(blocks), joint


def _time_ticks(tick, n_ticks: int, blocks: int = 7) -> float:
    """CPU microseconds (this thread) per call of tick(k) after a warm-up: the fastest of
    ``blocks`` blocks' means (the machine is shared; the fastest block is the least
    disturbed)."""
    for k in range(50):
        tick(k)
    size = max(n_ticks // blocks, 1)
    best = float("inf")
    for b in range(blocks):
        start = time.thread_time()
        for k in range(50 + b * size, 50 + (b + 1) * size):
            tick(k)
        best = min(best, (time.thread_time() - start) / size)
    return best * 1e6


def _ours(posterior_class, m: int, rng: np.random.Generator, n_ticks: int) -> float:
    basis = RBFBasis(m)
    mean, blocks, joint = _prior(rng, m)
    cov = blocks if posterior_class is ChannelwisePosterior else joint
    posterior = posterior_class(mean, cov, np.full(N_CHANNELS, 0.002**2))
    observations = rng.standard_normal((n_ticks + 100, N_CHANNELS)) * 0.05
    steps = np.arange(HORIZON + 1) * DT_PHASE

    def tick(k: int) -> None:
        phase = min(k * DT_PHASE, 0.7)
        posterior.condition(basis(phase), observations[k])                   # S19-S23
        posterior.mean_at(basis(np.minimum(phase + 0.1 + steps, 1.0)))       # S26

    return _time_ticks(tick, n_ticks)


def _peer(m: int, rng: np.random.Generator, n_ticks: int) -> float | None:
    try:
        from movement_primitives.promp import ProMP
    except ImportError:
        return None
    mean, _, joint = _prior(rng, m)
    state = {"promp": ProMP(n_dims=N_CHANNELS, n_weights_per_dim=m)}
    state["promp"].from_weight_distribution(mean.reshape(-1), joint)
    noise = np.eye(N_CHANNELS) * 0.002**2
    observations = rng.standard_normal((n_ticks + 100, N_CHANNELS)) * 0.05
    steps = np.arange(HORIZON + 1) * DT_PHASE

    def tick(k: int) -> None:
        phase = min(k * DT_PHASE, 0.7)
        state["promp"] = state["promp"].condition_position(observations[k], noise, t=phase)
        state["promp"].mean_trajectory(np.minimum(phase + 0.1 + steps, 1.0))

    return _time_ticks(tick, n_ticks)


def _synthetic_demos(rng: np.random.Generator, n: int) -> list[Demonstration]:
    """Minimum-jerk reaches of the right hand on the 20 channels, 0.5 s rest before."""
    demos = []
    hand = [REFERENCE_CHANNELS.index(c) for c in ("r_hand_x", "r_hand_z", "r_elbow")]
    for i in range(n):
        duration = 6.0 * rng.uniform(0.85, 1.15)
        t = np.arange(0, duration + 1.0, 0.01)
        tau = np.clip((t - 0.5) / duration, 0, 1)
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        values = np.tile(home_vector(), (len(t), 1))
        values[:, hand] += np.outer(s, [0.25, 0.3, -0.6]) * rng.uniform(0.9, 1.1)
        values += rng.standard_normal(values.shape) * 5e-4
        demos.append(Demonstration((t * NS_PER_S).astype(np.int64), values,
                                   REFERENCE_CHANNELS, "reach", f"bench-{i}"))
    return demos


def _predictor_steps(rng: np.random.Generator, m: int) -> tuple[float, float, float, float]:
    """(median, mean, 99th percentile, max) us of PrescientPredictor.step in prescient mode."""
    from teleoplog.promp import TrainConfig

    demos = _synthetic_demos(rng, 7)
    model = train_model(demos[:6], TrainConfig(n_basis=m))
    predictor = make_predictor("promp", model, PredictorConfig())
    demo, tau = demos[6], NS_PER_S // 2
    times = []
    k = 0
    for now in range(int(demo.stamps_ns[0]), int(demo.stamps_ns[-1]) + tau, TICK_NS):
        new = []
        while k < len(demo.stamps_ns) and demo.stamps_ns[k] + tau <= now:
            new.append(Observation(int(demo.stamps_ns[k]), int(demo.stamps_ns[k]) + tau,
                                   demo.values[k]))
            k += 1
        start = time.thread_time()
        output = predictor.step(now, new, tau)
        elapsed = (time.thread_time() - start) * 1e6
        if output.mode == "prescient":
            times.append(elapsed)
    times = np.array(times[1:])
    return (float(np.median(times)), float(times.mean()), float(np.percentile(times, 99)),
            float(times.max()))


def _sample_replay_step(quick: bool) -> float:
    """Mean us (CPU time of this thread) of PrescientPredictor.step per tick over no-IK
    replays of sample Multiple Tasks test motions (every fourth, as profile_predictor.py;
    the first three with --quick): the predictor's share of a replay's tick (issue #7)."""
    import tempfile
    from pathlib import Path

    from teleoplog.demo import sample_logs_dir, train_demo_model
    from teleoplog.promp.prescient import PrescientPredictor
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    logs = sample_logs_dir() / "multiple-tasks"
    files = sorted((logs / "test").rglob("*.mcap"))[::4][: 3 if quick else None]
    config = ReplayConfig(ik=False)
    spent = [0.0]
    step = PrescientPredictor.step

    def timed(self, *args):
        start = time.thread_time()
        try:
            return step(self, *args)
        finally:
            spent[0] += time.thread_time() - start

    with tempfile.TemporaryDirectory() as folder:
        model = train_demo_model(logs, Path(folder))
        replay_log(files[0], None, model, config)  # warm-up
        PrescientPredictor.step = timed
        try:
            ticks = sum(replay_log(f, None, model, config)[1]["ticks"] for f in files)
        finally:
            PrescientPredictor.step = step
    return spent[0] / ticks * 1e6


def run(quick: bool) -> list[dict]:
    """The benchmark's figures: name, value, unit, peer, speedup (peer time / ours)."""
    rng = np.random.default_rng(0)
    n_ticks = 700 if quick else 7000
    peer_ticks = 35 if quick else 140
    results = []
    for m in (20, 25, 35) if not quick else (20, 35):
        ours = _ours(ChannelwisePosterior, m, rng, n_ticks)
        peer = _peer(m, rng, peer_ticks)
        results.append({"name": f"tick_condition_anticipate_20ch_m{m}", "value": ours,
                        "unit": "us/tick",
                        "peer": None if peer is None else f"movement_primitives {peer:.0f} us",
                        "speedup": None if peer is None else peer / ours})
    m = 25
    joint = _ours(JointPosterior, m, rng, max(n_ticks // 20, 35))
    peer = _peer(m, rng, peer_ticks)
    results.append({"name": f"tick_joint_covariance_20ch_m{m}", "value": joint,
                    "unit": "us/tick",
                    "peer": None if peer is None else f"movement_primitives {peer:.0f} us",
                    "speedup": None if peer is None else peer / joint})
    median, mean, p99, worst = _predictor_steps(rng, 25)
    for name, value in (("median", median), ("mean", mean), ("p99", p99), ("max", worst)):
        results.append({"name": f"predictor_step_prescient_{name}_m25", "value": value,
                        "unit": "us/tick", "peer": None, "speedup": None})
    results.append({"name": "predictor_step_sample_test_motions", "unit": "us/tick",
                    "value": _sample_replay_step(quick), "peer": None, "speedup": None})
    return results


if __name__ == "__main__":
    for row in run("--quick" in sys.argv):
        speedup = "" if row["speedup"] is None else f"  x{row['speedup']:.1f} vs {row['peer']}"
        print(f"{row['name']:45s} {row['value']:10.1f} {row['unit']}{speedup}")
