"""Synthetic operator demonstrations shaped like the paper's three datasets (Appendix II).

Each demonstration is the whole-body reference at 100 Hz on the named channels of
:mod:`teleoplog.channels`, in robot units, with what real demonstrations have: a rest
before the motion starts and after it ends, a duration around the paper's (bottle 6.1 s,
pick 7.2 s, place 5.8 s, +-15 %), a motion made of overlapping minimum-jerk sub-movements
(each with a bell-shaped speed profile; the task's plan, :mod:`teleoplog.data.tasks`)
through task-specific via points, goals, paths, timings and speeds that differ from one
repetition to the next, and small sensor noise.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

from teleoplog.channels import CARTESIAN_CHANNELS, REFERENCE_CHANNELS
from teleoplog.data.tasks import (
    BODY_PARTS,
    BOTTLE_TASKS,
    BOX_TASKS,
    DATASETS,
    OBSTACLE_DETOURS,
    SubMovement,
    TaskShape,
    body_part,
)
from teleoplog.data.variability import HUMAN, spread_vector
from teleoplog.errors import ConfigError
from teleoplog.home import home_vector
from teleoplog.timebase import NS_PER_S

SPEED_SPREAD = 0.15
"""Durations vary uniformly within +-15 % of the task's mean (Appendix II)."""
GOAL_SPREAD = 0.12
"""Relative std of each channel's goal displacement between repetitions."""
VIA_SPREAD = 0.15
"""Relative std of each channel's mid-motion excursion between repetitions."""
DETOUR_SPREAD = 0.1
"""Relative std of an obstacle detour between repetitions."""
ONSET_JITTER = 0.008
"""Std of a sub-movement's onset between repetitions, as a fraction of the duration.

Repetitions of a practised movement at different speeds keep nearly the same relative
timing (the proportional duration scaling of a motor program; Schmidt, Psychol. Rev. 1975;
Shapiro et al., J. Exp. Psychol. 1981): the duration varies by +-15 % as a whole (what
alpha models) and the sub-movements' timing relative to it by a little."""
DURATION_JITTER = 0.03
"""Std of the log of a sub-movement's duration between repetitions (relative timing)."""
WAYPOINT_JITTER = 0.03
"""Relative std of how far an intermediate sub-movement takes each body part."""
CARTESIAN_NOISE_M = 0.00025
POSTURE_NOISE_RAD = 0.001
NOISE_CORRELATION = 0.95
"""Sensor noise is low-passed (AR(1) per sample): motion capture is filtered and a hand
trembles slowly, so the noise barely moves the velocity used for onset detection."""
QUANTUM = 2.0**-12
"""Sensor resolution: values are multiples of 2^-12 (0.24 mm, 0.24 mrad), as from an
encoder, which also lets the logs compress."""

GOALS_TRAIN = [(-0.02, -0.03), (-0.02, 0.03), (0.0, 0.0), (0.02, -0.04), (0.02, 0.04),
               (0.04, -0.01), (0.04, 0.025)]
"""Dataset Goals: bottle displacements (x, y in m) of the 7 training demonstrations."""
GOALS_TEST = [(-0.01, -0.015), (-0.01, 0.015), (0.01, 0.02), (0.01, -0.02), (0.03, 0.0),
              (0.03, 0.03), (0.03, -0.03), (0.0, 0.035), (0.0, -0.035), (0.015, 0.005)]
"""Dataset Goals: the 10 test bottle positions, new but inside the training spread."""


@dataclass(frozen=True)
class DemoSpec:
    """What one demonstration is: where it belongs and how it deviates from its task."""

    dataset: str
    task: str
    split: str
    repetition: int
    shape: TaskShape
    obstacle: str = "none"
    goal_offset: tuple[float, float] = (0.0, 0.0)
    extra: dict[str, float] = field(default_factory=dict)

    @property
    def relative_path(self) -> str:
        """Where the log goes: ``<split>/<task>/<n>.mcap``."""
        return f"{self.split}/{self.task}/{self.repetition}.mcap"


@dataclass(frozen=True)
class SynthDemo:
    """A generated demonstration: stamps (int64 ns) and values on REFERENCE_CHANNELS."""

    spec: DemoSpec
    stamps_ns: np.ndarray
    values: np.ndarray
    onset_s: float
    motion_duration_s: float


def spread(rng: np.random.Generator, std: float, size: int) -> np.ndarray:
    """Relative deviations of a repetition: normal with ``std``, clipped at 2 std (an
    operator does not reach half as far again as usual; the IK must reach every motion)."""
    return np.clip(rng.normal(0.0, std, size), -2.0 * std, 2.0 * std)


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """The minimum-jerk phase 10 tau^3 - 15 tau^4 + 6 tau^5 (a bell-shaped velocity)."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def plan_timing(plan: tuple[SubMovement, ...],
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(onsets, durations) of a repetition's sub-movements, as fractions of its duration.

    The plan's nominal timing, jittered (the onsets of the sub-movements that do not start
    the motion by ONSET_JITTER, durations by DURATION_JITTER), then rescaled so that the
    last ends at 1.
    """
    onsets = np.array([m.onset for m in plan], dtype=np.float64)
    durations = np.array([m.duration for m in plan], dtype=np.float64)
    later = onsets > 0.0
    onsets[later] = np.maximum(onsets[later] + rng.normal(0.0, ONSET_JITTER, int(later.sum())),
                               0.0)
    durations *= np.exp(rng.normal(0.0, DURATION_JITTER, len(plan)))
    span = float(np.max(onsets + durations))
    return onsets / span, durations / span


def _fraction_waypoints(plan: tuple[SubMovement, ...], goal: np.ndarray, via: np.ndarray,
                        rng: np.random.Generator | None) -> np.ndarray:
    """Waypoints [K, C] from the plan's goal and via fractions (jittered if ``rng``)."""
    parts = np.array([body_part(c) for c in REFERENCE_CHANNELS])
    fractions = {part: (0.0, 0.0) for part in BODY_PARTS}
    waypoints = np.empty((len(plan), len(REFERENCE_CHANNELS)))
    for k, movement in enumerate(plan):
        fractions.update(movement.reach)
        for part in BODY_PARTS:
            g, v = fractions[part]
            if rng is not None and k < len(plan) - 1:
                g, v = g * (1.0 + rng.normal(0.0, WAYPOINT_JITTER)), \
                    v * (1.0 + rng.normal(0.0, WAYPOINT_JITTER))
            columns = parts == part
            waypoints[k, columns] = g * goal[columns] + v * via[columns]
    waypoints[-1] = goal
    return waypoints


def plan_waypoints(plan: tuple[SubMovement, ...], goal: np.ndarray, via: np.ndarray,
                   rng: np.random.Generator, nominal: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Where each sub-movement ends [K, C], relative to the start.

    Per body part, a fraction of the goal plus a fraction of the via excursion; a lead
    sub-movement takes the arms the fraction of the way to their next waypoint that, on the
    task's nominal shape (``nominal`` = goal, via), moves the hands ``lead_m``: so a lead
    scales with the repetition's goal, as the rest of the reach does. The intermediate
    fractions vary between repetitions (WAYPOINT_JITTER); the last waypoint is the goal.
    """
    waypoints = _fraction_waypoints(plan, goal, via, rng)
    nominal_waypoints = _fraction_waypoints(plan, *nominal, None)
    arms = np.array([body_part(c) == "arms" for c in REFERENCE_CHANNELS])
    hands = [np.array([REFERENCE_CHANNELS.index(f"{side}_hand_{axis}") for axis in "xyz"])
             for side in "rl"]
    for k in reversed(range(len(plan) - 1)):
        if plan[k].lead_m <= 0.0:
            continue
        target = next(j for j in range(k + 1, len(plan))
                      if "arms" in plan[j].reach or plan[j].lead_m > 0 or j == len(plan) - 1)
        reach = max(float(np.linalg.norm(nominal_waypoints[target, h])) for h in hands)
        fraction = min(plan[k].lead_m / reach, 0.5) if reach > 0 else 0.0
        fraction *= 1.0 + rng.normal(0.0, WAYPOINT_JITTER)
        waypoints[k:target, arms] = fraction * waypoints[target, arms]
    return waypoints


def superpose(t_s: np.ndarray, onsets_s: np.ndarray, durations_s: np.ndarray,
              waypoints: np.ndarray) -> np.ndarray:
    """Displacement [T, C] of overlapping minimum-jerk sub-movements: sub-movement k moves
    from waypoint k-1 to waypoint k over [onset_k, onset_k + duration_k] (waypoint -1 = 0),
    and the sub-movements add up (Flash and Henis 1991)."""
    steps = np.diff(waypoints, axis=0, prepend=np.zeros((1, waypoints.shape[1])))
    values = np.zeros((len(t_s), waypoints.shape[1]))
    for onset, duration, step in zip(onsets_s, durations_s, steps, strict=True):
        values += np.outer(minimum_jerk((t_s - onset) / duration), step)
    return values


def correlated_noise(rng: np.random.Generator, shape: tuple[int, int],
                     correlation: float) -> np.ndarray:
    """Unit-variance AR(1) noise along the first axis."""
    white = rng.normal(0.0, 1.0, shape)
    innovation = np.sqrt(1.0 - correlation**2)
    noise = np.empty(shape)
    noise[0] = white[0]
    for i in range(1, shape[0]):
        noise[i] = correlation * noise[i - 1] + innovation * white[i]
    return noise


def _rng_for(seed: int, spec: DemoSpec, stream: int = 0) -> np.random.Generator:
    """The repetition's random stream: 0 for the tidy generator's draws, 1 for the human
    variability's (a stream of its own, so that ``tidy`` stays the earlier generator)."""
    key = f"{spec.dataset}/{spec.split}/{spec.task}/{spec.repetition}"
    entropy = [seed, zlib.crc32(key.encode())] + ([stream] if stream else [])
    return np.random.default_rng(np.random.SeedSequence(entropy))


def _vector(displacements: dict[str, float]) -> np.ndarray:
    unknown = set(displacements) - set(REFERENCE_CHANNELS)
    if unknown:
        raise ValueError(f"unknown channels in a task shape: {sorted(unknown)}")
    return np.array([displacements.get(c, 0.0) for c in REFERENCE_CHANNELS])


def synthesize(spec: DemoSpec, seed: int, rate_hz: float = 100.0,
               variability: str = HUMAN,
               spread_table: Mapping[str, Mapping[str, float]] | None = None) -> SynthDemo:
    """Generate one demonstration, deterministically from ``seed`` and the spec.

    ``variability`` ``human`` (the default) adds the calibrated spread of human operators
    (:mod:`teleoplog.data.variability`; ``spread_table`` replaces its table), ``tidy``
    leaves the generator's own variation only.
    """
    rng = _rng_for(seed, spec)
    shape = spec.shape
    duration = shape.duration_s * rng.uniform(1.0 - SPEED_SPREAD, 1.0 + SPEED_SPREAD)
    rest_before = rng.uniform(0.6, 1.2)
    rest_after = rng.uniform(0.4, 0.8)
    n = int(round((rest_before + duration + rest_after) * rate_hz))
    t = np.arange(n) / rate_hz

    cartesian = np.array([c in CARTESIAN_CHANNELS for c in REFERENCE_CHANNELS])
    goal = _vector(shape.goal) * (1.0 + spread(rng, GOAL_SPREAD, len(REFERENCE_CHANNELS)))
    goal += np.where(cartesian, rng.normal(0.0, 0.006, goal.size), rng.normal(0.0, 0.02, goal.size))
    goal += _vector(spec.extra)
    dx, dy = spec.goal_offset
    goal += _vector({"r_hand_x": dx, "r_hand_y": dy, "torso_yaw": 1.5 * dy,
                     "neck_yaw": -2.0 * dy, "torso_pitch": 1.0 * dx})
    via = _vector(shape.via) * (1.0 + spread(rng, VIA_SPREAD, len(REFERENCE_CHANNELS)))
    via += _vector(OBSTACLE_DETOURS[spec.obstacle]) * (1.0 + spread(rng, DETOUR_SPREAD, 1)[0])
    human = spread_vector(spec.task, variability, spread_table)
    if human.any():
        own = _rng_for(seed, spec, stream=1)
        goal += human * spread(own, 1.0, human.size)
        via += human * spread(own, 1.0, human.size)
    start = home_vector() + _vector(shape.start)
    start += np.where(cartesian, rng.normal(0.0, 0.002, start.size),
                      rng.normal(0.0, 0.005, start.size))

    onsets, durations = plan_timing(shape.plan, rng)
    nominal = (_vector(shape.goal), _vector(shape.via))
    waypoints = plan_waypoints(shape.plan, goal, via, rng, nominal)
    values = start + superpose(t - rest_before, onsets * duration, durations * duration,
                               waypoints)
    noise = np.where(cartesian, CARTESIAN_NOISE_M, POSTURE_NOISE_RAD)
    values += correlated_noise(rng, values.shape, NOISE_CORRELATION) * noise
    values = np.round(values / QUANTUM) * QUANTUM
    stamps = np.rint(t * NS_PER_S).astype(np.int64)
    return SynthDemo(spec, stamps, values, rest_before, duration)


def dataset_specs(dataset: str) -> Iterator[DemoSpec]:
    """Every demonstration of a dataset: its task, split, repetition and variation."""
    if dataset == "multiple-tasks":
        for task, shape in BOTTLE_TASKS.items():
            for rep in range(6):
                yield DemoSpec(dataset, task, "train", rep, shape,
                               "front_box" if rep >= 3 else "none")
            for rep in range(10):
                yield DemoSpec(dataset, task, "test", rep, shape,
                               "front_box" if rep >= 5 else "none")
        for task, shape in BOX_TASKS.items():
            for rep in range(6):
                yield DemoSpec(dataset, task, "train", rep, shape)
            for rep in range(3):
                yield DemoSpec(dataset, task, "test", rep, shape)
    elif dataset == "obstacles":
        shape = BOTTLE_TASKS["reach_bottle_table"]
        for rep, obstacle in enumerate(["none", "none", "front_box", "front_box",
                                        "side_box", "side_box"]):
            yield DemoSpec(dataset, shape.name, "train", rep, shape, obstacle)
        for rep, obstacle in enumerate(["front_low"] * 3 + ["side_near"] * 3
                                       + ["between_two"] * 3):
            yield DemoSpec(dataset, shape.name, "test", rep, shape, obstacle)
    elif dataset == "goals":
        shape = BOTTLE_TASKS["reach_bottle_table"]
        for rep, offset in enumerate(GOALS_TRAIN):
            yield DemoSpec(dataset, shape.name, "train", rep, shape, goal_offset=offset)
        for rep, offset in enumerate(GOALS_TEST):
            yield DemoSpec(dataset, shape.name, "test", rep, shape, goal_offset=offset)
    else:
        raise ConfigError(f"unknown dataset {dataset!r} (choose from {', '.join(DATASETS)})")
