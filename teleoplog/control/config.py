"""The whole-body IK's parameters (S1), each named once, defaults from the paper (App. I-B)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from teleoplog.errors import ConfigError

SUPPORT_METHODS = ("com", "zmp")


@dataclass(frozen=True)
class IKConfig:
    """Weights, gains and limits of the whole-body QP (S1).

    Weights (paper, App. I-B): hands 1, waist height 0.65 (terms f_i); head posture 1,
    torso posture 0.72, elbow and wrist postures 0.11 (terms g_j). Not in the paper:
    shoulder yaw (0.11, the arm's other postural channel), com_y (1.0, tracked in the
    cost because S1 only makes com_x an equality), the weak pull of the untracked joints
    toward home, and the damping that stands for S1's regularisation ``C qdot``.

    A Cartesian term is ``w ||(J qdot - xdot) / cartesian_scale||^2`` and a postural
    term ``w ||qdot_j - qdot_j^r||^2``: ``cartesian_scale`` (m) is the Cartesian error that
    costs as much as 1 rad of posture error, which puts both kinds of weights on one scale.

    When S1 is infeasible, com_x leaves the equalities for the cost with the weight
    ``relaxed_com_x_weight`` (100 hands' worth: it still dominates the other tasks).

    Gains are the fractions of the position error corrected in one tick (1 = dead-beat):
    the reference velocity of a task is ``ydot + gain * (y - ydot dt - x) / dt``.

    ``zmp_com_depth`` ("zmp" only): how far (m) inside the ZMP's polygon the CoM's
    projection is held, so that the ZMP can always bring it back
    (:data:`teleoplog.control.support_limit.ZMP_COM_DEPTH` explains why).

    ``active_set_step``: each solve first tries the previous tick's active set (one KKT
    solve, kept when it meets the optimality conditions; :mod:`teleoplog.control.qp`);
    off, proxsuite solves every tick.
    """

    hand_weight: float = 1.0
    waist_height_weight: float = 0.65
    neck_weight: float = 1.0
    torso_weight: float = 0.72
    elbow_wrist_weight: float = 0.11
    shoulder_yaw_weight: float = 0.11
    com_y_weight: float = 1.0
    home_posture_weight: float = 1e-2
    damping: float = 0.1
    cartesian_scale: float = 0.05
    task_gain: float = 0.5
    constraint_gain: float = 1.0
    limit_gain: float = 0.5
    support_method: str = "com"
    support_margin: float = 0.02
    zmp_com_depth: float = 0.01
    relaxed_com_x_weight: float = 100.0
    solver_eps_abs: float = 1e-6
    solver_max_iter: int = 100
    active_set_step: bool = True
    gravity: float = 9.81

    def __post_init__(self) -> None:
        for name in (
            "hand_weight", "waist_height_weight", "neck_weight", "torso_weight",
            "elbow_wrist_weight", "shoulder_yaw_weight", "com_y_weight", "home_posture_weight",
            "damping", "support_margin", "zmp_com_depth",
        ):
            value = getattr(self, name)
            if not value >= 0.0:
                raise ConfigError(f"IK {name} must be >= 0, got {value}")
        for name in ("task_gain", "constraint_gain", "limit_gain"):
            value = getattr(self, name)
            if not 0.0 < value <= 1.0:
                raise ConfigError(f"IK {name} must be in (0, 1], got {value}")
        for name in (
            "cartesian_scale", "relaxed_com_x_weight", "solver_eps_abs",
            "gravity",
        ):
            value = getattr(self, name)
            if not value > 0.0:
                raise ConfigError(f"IK {name} must be > 0, got {value}")
        if self.damping + self.home_posture_weight <= 0.0:
            raise ConfigError("IK damping and home_posture_weight cannot both be 0")
        if self.solver_max_iter < 1:
            raise ConfigError(f"IK solver_max_iter must be >= 1, got {self.solver_max_iter}")
        if self.support_method not in SUPPORT_METHODS:
            raise ConfigError(
                f"IK support_method must be one of {', '.join(SUPPORT_METHODS)}, "
                f"got {self.support_method!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain dict, for the provenance metadata of output logs."""
        return asdict(self)
