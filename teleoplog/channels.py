"""The named reference vector: what is predicted and what the whole-body IK tracks.

After Appendix II of the paper: centre-of-mass ground projection (x, y), waist height,
both hands' positions, neck, torso and arm postures. Names travel with the data; code
looks channels up by name, never by a bare column index.
"""

from __future__ import annotations

CARTESIAN_CHANNELS: tuple[str, ...] = (
    "com_x", "com_y", "waist_z",
    "r_hand_x", "r_hand_y", "r_hand_z",
    "l_hand_x", "l_hand_y", "l_hand_z",
)
"""Cartesian channels, in metres, in the world frame (x forward, z up, z = 0 on the ground)."""

POSTURE_CHANNELS: tuple[str, ...] = (
    "neck_pitch", "neck_yaw",
    "torso_pitch", "torso_roll", "torso_yaw",
    "r_shoulder_yaw", "r_elbow", "r_wrist_prosup",
    "l_shoulder_yaw", "l_elbow", "l_wrist_prosup",
)
"""Postural channels, in radians; each is named after the iCub joint it drives."""

REFERENCE_CHANNELS: tuple[str, ...] = CARTESIAN_CHANNELS + POSTURE_CHANNELS
"""The 20 channels of the whole-body reference, in their canonical order."""

HAND_CHANNELS: tuple[str, ...] = (
    "r_hand_x", "r_hand_y", "r_hand_z", "l_hand_x", "l_hand_y", "l_hand_z",
)


def is_cartesian(channel: str) -> bool:
    """True for a channel in metres, False for a posture in radians."""
    return channel in CARTESIAN_CHANNELS
