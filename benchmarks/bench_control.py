"""Benchmark of the whole-body IK (S1): time per 100 Hz tick, and pink on the same problem.

One tick = kinematics (joint Jacobians, frames, CoM) + building the QP + its solve (the
active-set step, or proxsuite) + integration + the result. Ours is also timed with
proxsuite on every tick (``IKConfig(active_set_step=False)``).

The peer is pink (PyPI ``pin-pink``) solving **the project's exact S1 rows**
(:mod:`teleoplog.control.pink_s1`: the same tasks and weights, the soles and com_x as
equalities, the support polygon, the same joint velocity and position bounds; its
velocities agree with ours to 1e-7 rad/s, tests/control/test_pink_s1.py), through
qpsolvers with proxqp (``eps_abs=1e-9``: the accuracy at which it agrees with ours; with
qpsolvers' default tolerance it differs by up to 4e-4 rad/s, timed too) and with daqp.
``pink_default_tasks``: pink's own task set on the same motion (pink's FrameTask and
PostureTask, a posture weight of 0.72 on every joint, identity target rotations, com_x as
a cost, no support polygon), a different and easier problem, kept for reference only.
Times are thread CPU times on one core (the process is pinned), medians over the ticks.
Run: ``python benchmarks/bench_control.py`` (``--quick`` for 400 ticks, pink 200).

Measured on 15 Dec on the 2-core machine: 73-77 us per tick (before the active-set step:
100 us), 98 us with proxsuite only, pink's default task set 467 us. On 19 Dec, on a host
at load 8-10 (every time ~2x): ours 161-163 us, pink on S1's rows 6.7-7.5x slower with
proxqp, 3.7-4.5x with daqp. See docs/performance.md and docs/controller.md (Speed).
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from teleoplog.channels import REFERENCE_CHANNELS  # noqa: E402
from teleoplog.control import IKConfig, RobotModel, WholeBodyIK  # noqa: E402
from teleoplog.home import home_vector  # noqa: E402

DT = 0.01
_clock = time.thread_time
"""Thread CPU time: what a tick costs, not what other processes on the machine take."""
MOTION = {
    "com_x": 0.02, "torso_pitch": 0.3, "waist_z": -0.05, "r_hand_x": 0.15, "l_hand_y": 0.1,
    "neck_yaw": 0.5, "torso_yaw": 0.3, "r_elbow": 0.3,
}


def reference_motion(ticks: int) -> np.ndarray:
    """HOME_REFERENCE plus a mixed whole-body motion going out and back every 3 s."""
    phase = np.sin(np.pi * np.arange(ticks) * DT / 3.0) ** 2
    reference = np.tile(home_vector(), (ticks, 1))
    for channel, amount in MOTION.items():
        reference[:, REFERENCE_CHANNELS.index(channel)] += amount * phase
    return reference


def _median_us(samples: list[float]) -> float:
    return statistics.median(samples) * 1e6


def time_ours(robot: RobotModel, reference: np.ndarray,
              config: IKConfig | None = None) -> dict[str, float]:
    """Per-tick times (us) of WholeBodyIK.step, of its QP solve and of its kinematics.

    The ticks are timed in a first pass, the QP solves (through a timing wrapper, which
    would add its own cost to the ticks) in a second one over the same motion.
    """
    config = config or IKConfig()
    ik = WholeBodyIK(robot, config)
    for row in reference[:50]:  # warm-up
        ik.step(row)
    step_times = []
    for row in reference:
        start = _clock()
        ik.step(row)
        step_times.append(_clock() - start)
    q = ik.q
    kinematics = []
    for _ in range(min(len(reference), 2000)):
        start = _clock()
        ik._update_kinematics(q)
        kinematics.append(_clock() - start)
    ik = WholeBodyIK(robot, config)
    qp_times: list[float] = []
    solve = ik._qp.solve

    def timed_solve(*args):
        start = _clock()
        solution = solve(*args)
        qp_times.append(_clock() - start)
        return solution

    ik._qp.solve = timed_solve
    for row in reference[:50]:
        ik.step(row)
    qp_times.clear()
    for row in reference:
        ik.step(row)
    return {
        "step": _median_us(step_times),
        "step_p90": float(np.percentile(step_times, 90) * 1e6),
        "qp": _median_us(qp_times),
        "kinematics": _median_us(kinematics),
    }


def time_pink_s1(robot: RobotModel, reference: np.ndarray, solver: str,
                 **options: float) -> float | None:
    """Median per-tick time (us) of pink on S1's exact rows (solve + integrate + update,
    what our tick does), or None if pink or the solver is missing."""
    try:
        from teleoplog.control.pink_s1 import PinkS1, quiet_pink

        peer = PinkS1(robot, solver=solver, **options)
    except ImportError:
        return None
    quiet_pink()
    times = []
    for k, row in enumerate(reference):
        start = _clock()
        peer.step(row, dt=DT)
        if k >= 50:
            times.append(_clock() - start)
    return _median_us(times)


def time_pink_default_tasks(robot: RobotModel, reference: np.ndarray) -> float | None:
    """Median per-tick time (us) of pink with its own default task set (a different
    problem: see the module's docstring), or None if pink is missing."""
    try:
        import logging

        import pink
        import pinocchio as pin
        from pink.limits import ConfigurationLimit, VelocityLimit
        from pink.tasks import ComTask, FrameTask, PostureTask
    except ImportError:
        return None
    config = IKConfig()
    scale = 1.0 / config.cartesian_scale
    model = robot.model.copy()
    velocity = np.full(model.nv, 100.0)
    velocity[robot.v_indices] = robot.velocity_limits
    model.lowerPositionLimit[robot.q_indices] = robot.lower_position_limits
    model.upperPositionLimit[robot.q_indices] = robot.upper_position_limits
    q = robot.home_configuration()
    configuration = pink.Configuration(model, model.createData(), q)
    hands = [FrameTask(f, position_cost=np.sqrt(config.hand_weight) * scale,
                       orientation_cost=0.0) for f in ("r_hand", "l_hand")]
    waist = FrameTask("root_link", position_cost=[0.0, 0.0, np.sqrt(0.65) * scale],
                      orientation_cost=0.0)
    com = ComTask(cost=[10.0 * scale, np.sqrt(config.com_y_weight) * scale, 0.0])
    posture = PostureTask(cost=np.sqrt(config.torso_weight))
    feet = [FrameTask(f, position_cost=1.0, orientation_cost=1.0) for f in ("l_sole", "r_sole")]
    for foot in feet:
        foot.set_target_from_configuration(configuration)
    posture.set_target(q)
    limits = [ConfigurationLimit(model), VelocityLimit(model, velocity)]
    index = {c: i for i, c in enumerate(REFERENCE_CHANNELS)}
    targets = [pin.SE3(np.eye(3), np.zeros(3)) for _ in range(3)]
    logging.getLogger().setLevel(logging.ERROR)  # pink warns at every limit it touches
    times = []
    for k, row in enumerate(reference):
        start = _clock()
        for task, target, prefix in ((hands[0], targets[0], "r_hand"),
                                     (hands[1], targets[1], "l_hand")):
            target.translation = np.array([row[index[f"{prefix}_{a}"]] for a in "xyz"])
            task.set_target(target)
        targets[2].translation = np.array([0.0, 0.0, row[index["waist_z"]]])
        waist.set_target(targets[2])
        com.set_target(np.array([row[index["com_x"]], row[index["com_y"]], 0.0]))
        posture_target = q.copy()
        for channel in REFERENCE_CHANNELS[9:]:
            posture_target[robot.q_index[channel]] = row[index[channel]]
        posture.set_target(posture_target)
        velocity_command = pink.solve_ik(
            configuration, [*hands, waist, com, posture], DT, solver="proxqp",
            damping=config.damping, limits=limits, constraints=feet, safety_break=False,
        )
        q = configuration.integrate(velocity_command, DT)
        configuration.update(q)
        if k >= 50:
            times.append(_clock() - start)
    return _median_us(times)


PINK_RUNS = {
    "pink_s1_proxqp": ("pink (pin-pink), S1's exact rows, proxqp eps_abs=1e-9",
                       "proxqp", {"eps_abs": 1e-9}),
    "pink_s1_daqp": ("pink (pin-pink), S1's exact rows, daqp", "daqp", {}),
    "pink_s1_proxqp_default_eps": (
        "pink (pin-pink), S1's exact rows, proxqp at qpsolvers' default tolerance",
        "proxqp", {}),
}
"""The like-for-like peers: row name, description, qpsolvers solver, its options."""


def run(quick: bool) -> list[dict]:
    """Per-tick times of the IK on one core; pink's times on the same rows, the ratios."""
    affinity = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    if affinity:
        os.sched_setaffinity(0, {min(affinity)})
    try:
        robot = RobotModel()
        reference = reference_motion(400 if quick else 3000)
        ours = time_ours(robot, reference)
        proxsuite_only = time_ours(robot, reference, IKConfig(active_set_step=False))
        peer_reference = reference[: 200 if quick else 1000]
        peers = {
            name: (label, time_pink_s1(robot, peer_reference, solver, **options))
            for name, (label, solver, options) in PINK_RUNS.items()
        }
        default_tasks = time_pink_default_tasks(robot, peer_reference)
    finally:
        if affinity:
            os.sched_setaffinity(0, affinity)
    like_for_like_label, like_for_like = peers["pink_s1_proxqp"]

    def ratio(peer: float | None, value: float) -> float | None:
        return None if peer is None else peer / value

    results = [
        {"name": "ik_tick_median", "value": ours["step"], "unit": "us",
         "peer": like_for_like_label if like_for_like is not None else None,
         "speedup": ratio(like_for_like, ours["step"])},
        {"name": "ik_tick_p90", "value": ours["step_p90"], "unit": "us",
         "peer": None, "speedup": None},
        {"name": "ik_tick_median_proxsuite_only", "value": proxsuite_only["step"],
         "unit": "us", "peer": like_for_like_label if like_for_like is not None else None,
         "speedup": ratio(like_for_like, proxsuite_only["step"])},
        {"name": "ik_qp_solve_median", "value": ours["qp"], "unit": "us",
         "peer": None, "speedup": None},
        {"name": "ik_kinematics_median", "value": ours["kinematics"], "unit": "us",
         "peer": None, "speedup": None},
        {"name": "ik_ticks_per_second", "value": 1e6 / ours["step"], "unit": "1/s",
         "peer": None, "speedup": None},
    ]
    for name, (label, value) in peers.items():
        if value is not None:  # the speedup: this peer's time over our tick's
            results.append({"name": f"{name}_tick_median", "value": value, "unit": "us",
                            "peer": label, "speedup": ratio(value, ours["step"])})
    if default_tasks is not None:
        results.append({
            "name": "pink_default_tasks_tick_median", "value": default_tasks, "unit": "us",
            "peer": "pink's default task set (a different problem), proxqp",
            "speedup": ratio(default_tasks, ours["step"]),
        })
    return results


if __name__ == "__main__":
    for row in run(quick="--quick" in sys.argv):
        speedup = "" if row["speedup"] is None else f"  (x{row['speedup']:.1f} vs {row['peer']})"
        print(f"{row['name']:40s} {row['value']:10.1f} {row['unit']}{speedup}")
