"""The operator's centre of mass, and its normalised offset between the feet (App. I-C).

The CoM is estimated from the MVN segment origins with de Leva's (1996) segment mass
fractions and centre-of-mass positions along each segment (proximal -> distal joint);
the trunk is split in three (Pelvis-L3, L3-T8, T8-Neck) and the hands are put at the
wrist. The offset reconstruction projects its ground projection on the line from the
left foot to the right foot (``o``, 0 on the left foot, 1 on the right one) and measures
the orthogonal displacement, normalised by the maximum forward or backward displacement.
"""

from __future__ import annotations

import numpy as np

from teleoplog.retarget.human import HumanMotion

SEGMENT_MASSES: tuple[tuple[str, str, float, float], ...] = (
    # (proximal origin, distal origin, mass fraction, CoM position proximal -> distal)
    ("Pelvis", "L3", 0.1117, 0.5),
    ("L3", "T8", 0.1633, 0.5),
    ("T8", "Neck", 0.1596, 0.5),
    ("Neck", "Head", 0.0694, 1.5),  # the head's CoM, above the head-neck joint
    ("RightUpperArm", "RightForeArm", 0.0271, 0.5772),
    ("RightForeArm", "RightHand", 0.0162, 0.4574),
    ("RightHand", "RightHand", 0.0061, 0.0),
    ("LeftUpperArm", "LeftForeArm", 0.0271, 0.5772),
    ("LeftForeArm", "LeftHand", 0.0162, 0.4574),
    ("LeftHand", "LeftHand", 0.0061, 0.0),
    ("RightUpperLeg", "RightLowerLeg", 0.1416, 0.4095),
    ("RightLowerLeg", "RightFoot", 0.0433, 0.4459),
    ("RightFoot", "RightToe", 0.0137, 0.4415),
    ("LeftUpperLeg", "LeftLowerLeg", 0.1416, 0.4095),
    ("LeftLowerLeg", "LeftFoot", 0.0433, 0.4459),
    ("LeftFoot", "LeftToe", 0.0137, 0.4415),
)
"""Segment masses (fractions of body mass, de Leva 1996, male) and CoM locations."""


def human_center_of_mass(motion: HumanMotion) -> np.ndarray:
    """(T x 3) estimated whole-body CoM in the Xsens world frame."""
    total = np.zeros((len(motion), 3))
    mass = 0.0
    for proximal, distal, fraction, ratio in SEGMENT_MASSES:
        a, b = motion.position(proximal), motion.position(distal)
        total += fraction * (a + ratio * (b - a))
        mass += fraction
    return total / mass


def feet_offsets(
    com: np.ndarray, left_foot: np.ndarray, right_foot: np.ndarray, forward: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Offset along the feet line and signed displacement across it, on the ground.

    ``o = (p_com - p_lFoot) . (p_rFoot - p_lFoot) / ||p_rFoot - p_lFoot||^2`` (App. I-C)
    and ``d = (p_com - p_lFoot) . n``, n the unit normal of the feet line on the side of
    ``forward`` (a horizontal direction, the operator's heading). All (T x 3) or (3,).
    """
    c, lf, rf = com[..., :2], left_foot[..., :2], right_foot[..., :2]
    line = rf - lf
    length2 = np.sum(line * line, axis=-1)
    offset = np.sum((c - lf) * line, axis=-1) / length2
    normal = np.stack([-line[..., 1], line[..., 0]], axis=-1) / np.sqrt(length2)[..., None]
    flip = np.sign(np.sum(normal * np.asarray(forward)[..., :2], axis=-1))
    flip = np.where(flip == 0.0, 1.0, flip)
    normal = normal * flip[..., None]
    displacement = np.sum((c - lf) * normal, axis=-1)
    return offset, displacement


def normalised_displacement(
    displacement: np.ndarray, forward_max: float, backward_max: float
) -> np.ndarray:
    """The displacement across the feet line divided by its maximum, in [-1, 1]."""
    scaled = np.where(displacement >= 0.0, displacement / forward_max, displacement / backward_max)
    return np.clip(scaled, -1.0, 1.0)
