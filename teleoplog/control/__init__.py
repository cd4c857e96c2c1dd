"""Robot side: the iCub model (icub-models in pinocchio) and the whole-body IK QP (S1)."""

from teleoplog.control.config import IKConfig
from teleoplog.control.ik import IKResult, WholeBodyIK, achieved_reference
from teleoplog.control.robot import CONTROLLED_JOINTS, DEFAULT_MODEL, HOME_JOINTS, RobotModel

__all__ = [
    "CONTROLLED_JOINTS", "DEFAULT_MODEL", "HOME_JOINTS", "IKConfig", "IKResult", "RobotModel",
    "WholeBodyIK", "achieved_reference",
]
