"""Human to robot: Xsens MVN segments to references on REFERENCE_CHANNELS (App. I-C, S2)."""

from teleoplog.retarget.human import MVN_SEGMENTS, HumanMotion
from teleoplog.retarget.retarget import (
    END_EFFECTOR_SCALE,
    ReferenceTrajectory,
    RetargetConfig,
    posture_signs,
    retarget,
)
from teleoplog.retarget.xsens import read_xsens_segment_csv

__all__ = [
    "END_EFFECTOR_SCALE", "MVN_SEGMENTS", "HumanMotion", "ReferenceTrajectory", "RetargetConfig",
    "posture_signs", "read_xsens_segment_csv", "retarget",
]
