"""The 32 joints the whole-body controller commands, and the home posture they start in.

The simulator addresses joints by name only: its canonical order (below) differs from
pinocchio's, and a command stream may list them in any order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.home import CONTROLLED_JOINTS, HOME_JOINTS


def home_vector() -> np.ndarray:
    """The home posture as a vector in the order of :data:`CONTROLLED_JOINTS`."""
    return np.array([HOME_JOINTS[name] for name in CONTROLLED_JOINTS])


def joint_indices(joint_names: Sequence[str]) -> np.ndarray:
    """Positions of ``joint_names`` in :data:`CONTROLLED_JOINTS`; ConfigError on unknown names."""
    position = {name: i for i, name in enumerate(CONTROLLED_JOINTS)}
    unknown = [name for name in joint_names if name not in position]
    if unknown:
        raise ConfigError(f"unknown joint names (not controlled ones): {', '.join(unknown)}")
    if len(set(joint_names)) != len(joint_names):
        raise ConfigError("joint names are repeated in a command")
    return np.array([position[name] for name in joint_names], dtype=np.intp)


def positions_vector(positions: Mapping[str, float] | None) -> np.ndarray:
    """A full 32-vector: home posture overridden by the named ``positions``."""
    vector = home_vector()
    if positions:
        names = list(positions)
        vector[joint_indices(names)] = [float(positions[name]) for name in names]
    return vector
