"""Synthetic demonstrations for the ProMP tests: minimum-jerk motions with task shapes.

Each task moves some channels from the home posture to a task-specific goal along a
minimum-jerk profile, with a task-specific mid-motion bump; every demonstration varies its
goal (about +-10 % of each displacement), its speed (duration +-15 %), the rest before the
motion (0.5-1 s) and carries measurement noise. ``replay`` drives a predictor tick by tick
with a constant forward delay, like the lead's replay loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.home import home_vector
from teleoplog.predict.interface import Observation
from teleoplog.promp import Demonstration, SegmentationConfig, TrainConfig
from teleoplog.timebase import NS_PER_S, TICK_NS

CHANNELS = REFERENCE_CHANNELS
RATE_HZ = 100
SEGMENTATION = SegmentationConfig(speed_threshold=0.05)
"""These motions carry white 0.5 mm position noise, whose 100-ms speed reaches 3 cm/s at
rest: they are cut from 5 cm/s (the library's default, 2 cm/s, suits filtered recordings
such as the sample logs)."""
TRAINING = TrainConfig(segmentation=SEGMENTATION)

# Per task: (displacement at the goal, amplitude of a sin(pi tau) bump) for some channels.
TASK_SHAPES: dict[str, dict[str, tuple[float, float]]] = {
    "reach_high": {"r_hand_x": (0.25, 0.0), "r_hand_y": (0.05, 0.0), "r_hand_z": (0.30, 0.05),
                   "r_elbow": (-0.6, 0.0), "r_shoulder_yaw": (0.3, 0.1),
                   "torso_pitch": (0.05, 0.0), "neck_pitch": (-0.2, 0.0)},
    "reach_low": {"r_hand_x": (0.20, 0.05), "r_hand_y": (-0.05, 0.0), "r_hand_z": (-0.30, 0.0),
                  "torso_pitch": (0.4, 0.0), "waist_z": (-0.05, 0.0), "com_x": (0.03, 0.0),
                  "neck_pitch": (0.3, 0.0), "r_elbow": (-0.3, 0.0)},
    "pick_box": {"r_hand_x": (0.15, 0.0), "r_hand_z": (-0.25, -0.05), "r_hand_y": (0.06, 0.0),
                 "l_hand_x": (0.15, 0.0), "l_hand_z": (-0.25, -0.05), "l_hand_y": (-0.06, 0.0),
                 "waist_z": (-0.12, 0.0), "torso_pitch": (0.3, 0.0), "r_elbow": (-0.4, 0.0),
                 "l_elbow": (-0.4, 0.0)},
}
UNSEEN_TASK = {"l_hand_x": (0.10, 0.0), "l_hand_y": (0.30, 0.0), "l_hand_z": (0.25, 0.1),
               "l_shoulder_yaw": (-0.5, 0.0), "torso_yaw": (0.4, 0.0)}
"""A task no model is trained on: the left hand reaching out to the left and up."""


def minimum_jerk(tau: np.ndarray) -> np.ndarray:
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


@dataclass
class SyntheticMotion:
    demo: Demonstration
    truth: np.ndarray
    """Noise-free values [T, C]."""
    motion_start_ns: int
    duration_ns: int


def synth_motion(task: str, rng: np.random.Generator, *, duration_s: float = 3.0,
                 speed_spread: float = 0.15, speed_factor: float | None = None,
                 goal_spread: float = 0.1, rest_before_s: tuple[float, float] = (0.5, 1.0),
                 rest_after_s: float = 0.6, cartesian_noise: float = 0.0005,
                 posture_noise: float = 0.002, shape: dict | None = None,
                 shared_variation: bool = False, source: str = "") -> SyntheticMotion:
    """One demonstration of ``task`` (or of a custom ``shape``).

    ``shared_variation``: one random factor scales every channel's displacement (the whole
    body reaches further or less far), instead of an independent factor per channel.
    """
    shape = shape if shape is not None else TASK_SHAPES[task]
    factor = speed_factor if speed_factor is not None else \
        rng.uniform(1 - speed_spread, 1 + speed_spread)
    duration = duration_s * factor
    rest = rng.uniform(*rest_before_s)
    total = rest + duration + rest_after_s
    n = int(round(total * RATE_HZ)) + 1
    stamps = (np.arange(n) * (NS_PER_S // RATE_HZ)).astype(np.int64) + 10 * NS_PER_S
    t = np.arange(n) / RATE_HZ
    tau = (t - rest) / duration
    s = minimum_jerk(tau)
    bump = np.sin(np.pi * np.clip(tau, 0, 1))
    truth = np.tile(home_vector(), (n, 1))
    common = 1 + goal_spread * rng.standard_normal()
    for name, (delta, amplitude) in shape.items():
        c = CHANNELS.index(name)
        if shared_variation:
            delta, amplitude = delta * common, amplitude * common
        else:
            delta = delta * (1 + goal_spread * rng.standard_normal())
            amplitude = amplitude * (1 + goal_spread * rng.standard_normal())
        truth[:, c] += delta * s + amplitude * bump
    cartesian = np.array([i < 9 for i in range(len(CHANNELS))])
    noise = np.where(cartesian, cartesian_noise, posture_noise)
    values = truth + rng.standard_normal(truth.shape) * noise
    demo = Demonstration(stamps_ns=stamps, values=values, channels=CHANNELS, task=task,
                         source=source or f"synthetic-{task}")
    return SyntheticMotion(demo=demo, truth=truth,
                           motion_start_ns=int(stamps[0] + round(rest * NS_PER_S)),
                           duration_ns=int(round(duration * NS_PER_S)))


def synth_dataset(rng: np.random.Generator, per_task: int = 6, **kwargs) -> list[SyntheticMotion]:
    return [synth_motion(task, rng, source=f"{task}-{i}", **kwargs)
            for task in TASK_SHAPES for i in range(per_task)]


@dataclass
class ReplayResult:
    ticks_ns: np.ndarray
    outputs: list
    receive_ns: np.ndarray | None = None
    """When each sample arrived."""

    def started(self) -> ReplayResult:
        """The ticks from the first one with a reference on."""
        first = next(i for i, o in enumerate(self.outputs) if o.reference is not None)
        return ReplayResult(self.ticks_ns[first:], self.outputs[first:], self.receive_ns)


def replay(predictor, demo: Demonstration, tau_f_ns: int, tau_b_ns: int,
           extra_s: float = 1.0, drop: set[int] | None = None,
           jitter: tuple[np.random.Generator, int] | None = None,
           on_tick=None) -> ReplayResult:
    """Drive ``predictor`` at 100 Hz: sample k sent at its stamp arrives tau_f later, or
    tau_f + N(0, std) later with ``jitter = (rng, std_ns)`` (then mostly out of order; a
    tick hands over its arrivals in stamp order, as the receiver, S8). ``on_tick(now,
    output)`` is called after every tick."""
    predictor.reset()
    receive = demo.stamps_ns + tau_f_ns
    if jitter is not None:
        rng, std_ns = jitter
        receive = receive + np.round(rng.normal(0.0, std_ns, len(receive))).astype(np.int64)
    # Arrivals by tick; within a tick, in stamp order.
    arrival_tick = -(-(receive - demo.stamps_ns[0]) // TICK_NS)
    order = np.lexsort((demo.stamps_ns, arrival_tick))
    ticks = np.arange(demo.stamps_ns[0], receive.max() + int(extra_s * NS_PER_S), TICK_NS)
    outputs = []
    k = 0
    for now in ticks:
        new = []
        while k < len(order) and receive[order[k]] <= now:
            i = int(order[k])
            if drop is None or i not in drop:
                new.append(Observation(int(demo.stamps_ns[i]), int(receive[i]), demo.values[i]))
            k += 1
        output = predictor.step(int(now), new, tau_b_ns)
        outputs.append(output)
        if on_tick is not None:
            on_tick(int(now), output)
    return ReplayResult(ticks_ns=ticks, outputs=outputs, receive_ns=receive)
