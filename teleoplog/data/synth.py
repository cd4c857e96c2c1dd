"""Synthetic operator demonstrations shaped like the paper's three datasets (Appendix II).

Each demonstration is the whole-body reference at 100 Hz on the named channels of
:mod:`teleoplog.channels`, in robot units, with what real demonstrations have: a rest
before the motion starts and after it ends, a duration around the paper's (bottle 6.1 s,
pick 7.2 s, place 5.8 s, +-15 %), bell-shaped velocity profiles (a minimum-jerk phase)
through task-specific via points, goals, paths and speeds that differ from one
repetition to the next, and small sensor noise.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from teleoplog.channels import CARTESIAN_CHANNELS, REFERENCE_CHANNELS
from teleoplog.data.tasks import BOTTLE_TASKS, BOX_TASKS, OBSTACLE_DETOURS, TaskShape
from teleoplog.errors import ConfigError
from teleoplog.home import home_vector
from teleoplog.timebase import NS_PER_S

DATASETS = ("multiple-tasks", "obstacles", "goals")
SPEED_SPREAD = 0.15
"""Durations vary uniformly within +-15 % of the task's mean (Appendix II)."""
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


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    """The minimum-jerk phase 10 tau^3 - 15 tau^4 + 6 tau^5 (a bell-shaped velocity)."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def bump(phase: np.ndarray, peak: float) -> np.ndarray:
    """A smooth 0 -> 1 -> 0 bump over the phase, peaking at ``peak``."""
    warped = np.clip(phase, 0.0, 1.0) ** (np.log(0.5) / np.log(peak))
    return np.sin(np.pi * warped) ** 2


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


def _rng_for(seed: int, spec: DemoSpec) -> np.random.Generator:
    key = f"{spec.dataset}/{spec.split}/{spec.task}/{spec.repetition}"
    return np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(key.encode())]))


def _vector(displacements: dict[str, float]) -> np.ndarray:
    unknown = set(displacements) - set(REFERENCE_CHANNELS)
    if unknown:
        raise ValueError(f"unknown channels in a task shape: {sorted(unknown)}")
    return np.array([displacements.get(c, 0.0) for c in REFERENCE_CHANNELS])


def synthesize(spec: DemoSpec, seed: int, rate_hz: float = 100.0) -> SynthDemo:
    """Generate one demonstration, deterministically from ``seed`` and the spec."""
    rng = _rng_for(seed, spec)
    shape = spec.shape
    duration = shape.duration_s * rng.uniform(1.0 - SPEED_SPREAD, 1.0 + SPEED_SPREAD)
    rest_before = rng.uniform(0.6, 1.2)
    rest_after = rng.uniform(0.4, 0.8)
    n = int(round((rest_before + duration + rest_after) * rate_hz))
    t = np.arange(n) / rate_hz
    skew = 1.0 + rng.normal(0.0, 0.06)
    tau = np.clip((t - rest_before) / duration, 0.0, 1.0) ** skew
    phase = minimum_jerk(tau)[:, None]

    cartesian = np.array([c in CARTESIAN_CHANNELS for c in REFERENCE_CHANNELS])
    goal = _vector(shape.goal) * (1.0 + rng.normal(0.0, 0.12, len(REFERENCE_CHANNELS)))
    goal += np.where(cartesian, rng.normal(0.0, 0.006, goal.size), rng.normal(0.0, 0.02, goal.size))
    goal += _vector(spec.extra)
    dx, dy = spec.goal_offset
    goal += _vector({"r_hand_x": dx, "r_hand_y": dy, "torso_yaw": 1.5 * dy,
                     "neck_yaw": -2.0 * dy, "torso_pitch": 1.0 * dx})
    via = _vector(shape.via) * (1.0 + rng.normal(0.0, 0.15, len(REFERENCE_CHANNELS)))
    detour = _vector(OBSTACLE_DETOURS[spec.obstacle]) * (1.0 + rng.normal(0.0, 0.1))
    peak = float(np.clip(0.5 + rng.normal(0.0, 0.05), 0.3, 0.7))
    start = home_vector() + _vector(shape.start)
    start += np.where(cartesian, rng.normal(0.0, 0.002, start.size),
                      rng.normal(0.0, 0.005, start.size))

    values = start + goal * phase + (via + detour) * bump(phase, peak)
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
