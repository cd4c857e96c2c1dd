"""Helpers of the control tests: smooth reference motions and a tracking run."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.control import WholeBodyIK
from teleoplog.home import home_vector


def smooth_motion(displacements: Mapping[str, float], duration: float = 3.0) -> np.ndarray:
    """HOME_REFERENCE plus displacements rising and falling as sin^2 (T x 20, at 100 Hz)."""
    n = int(round(duration * 100))
    phase = np.sin(np.pi * np.arange(n) / n) ** 2
    reference = np.tile(home_vector(), (n, 1))
    for channel, amount in displacements.items():
        reference[:, REFERENCE_CHANNELS.index(channel)] += amount * phase
    return reference


@dataclass
class Tracking:
    """What tracking a reference motion did (over every tick)."""

    hand_rms: float
    com_x_max_error: float
    sole_max_drift: float
    velocity_ratio_max: float
    relaxed_ticks: int
    results: list


def track(ik: WholeBodyIK, reference: np.ndarray) -> Tracking:
    """Run the IK over a reference (T x 20) and measure the done-when quantities."""
    robot = ik.robot
    hand_errors, com_errors, drifts, ratios, relaxed, results = [], [], [], [], 0, []
    for row in reference:
        result = ik.step(row)
        errors = result.task_errors
        hand_errors += [errors["r_hand"], errors["l_hand"]]
        com_errors.append(abs(errors["com_x"]))
        drifts.append(max(errors["l_sole"], errors["r_sole"]))
        joint_velocity = result.qdot[robot.v_indices]
        ratios.append(float(np.max(np.abs(joint_velocity) / robot.velocity_limits)))
        relaxed += result.solve_status != "solved"
        results.append(result)
    return Tracking(
        hand_rms=float(np.sqrt(np.mean(np.square(hand_errors)))),
        com_x_max_error=max(com_errors),
        sole_max_drift=max(drifts),
        velocity_ratio_max=max(ratios),
        relaxed_ticks=relaxed,
        results=results,
    )
