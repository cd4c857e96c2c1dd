"""The operator's joint angles, from the MVN segments' relative orientations (for S2).

S2 only uses changes from the initial sample (q_i_H - q_0_H), so each angle needs to be
consistent over time, not anatomically exact. Approximations:

- torso (Pelvis -> T8) and neck (T8 -> Head): the relative rotation split as intrinsic
  pitch (about the parent's y, left), roll (x, forward), yaw (z, up) -- the order of
  iCub's torso and neck chains (pitch, roll, yaw from the root);
- elbow flexion: the angle between the upper arm (shoulder -> elbow) and the forearm
  (elbow -> wrist), from the segments' positions;
- shoulder yaw (humeral rotation): the twist of UpperArm relative to T8 about the upper
  arm's long axis; wrist pronation/supination: the twist of ForeArm relative to UpperArm
  about the forearm's long axis (MVN's forearm segment follows the wrist sensor, so it
  carries the pronation). A twist is the swing-twist decomposition's angle.

Each angle is about a geometric axis of the operator (y left, x forward, z up, or a
limb's distal direction); the sign that maps it onto an iCub joint is the joint axis'
projection on that geometric axis, read from the robot model (see retarget.py).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplog.retarget.human import HumanMotion

SIDES = {"r": "Right", "l": "Left"}


def rotations(motion: HumanMotion, segment: str) -> Rotation:
    """The T orientations of a segment (segment frame to world)."""
    return Rotation.from_quat(motion.orientation(segment), scalar_first=True)


def pitch_roll_yaw(parent: Rotation, child: Rotation) -> np.ndarray:
    """(T x 3) intrinsic pitch (y), roll (x), yaw (z) of the child relative to the parent."""
    return (parent.inv() * child).as_euler("YXZ")


def twist_about(parent: Rotation, child: Rotation, axis_in_child: np.ndarray) -> np.ndarray:
    """(T,) twist angle of the child relative to the parent about an axis of the child.

    The relative quaternion (w, v) splits as swing * twist, the twist being about the
    unit axis ``a``: its angle is ``2 atan2(v . a, w)``, wrapped to (-pi, pi].
    """
    relative = (parent.inv() * child).as_quat(scalar_first=True)
    along = np.einsum("ij,ij->i", relative[:, 1:], axis_in_child)
    angle = 2.0 * np.arctan2(along, relative[:, 0])
    return np.angle(np.exp(1j * angle))


def limb_axis(motion: HumanMotion, segment: str, proximal: str, distal: str) -> np.ndarray:
    """(T x 3) unit direction proximal -> distal joint, in the segment's own frame."""
    direction = motion.position(distal) - motion.position(proximal)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return rotations(motion, segment).inv().apply(direction)


def human_joint_angles(motion: HumanMotion) -> dict[str, np.ndarray]:
    """The operator's angles (rad, T each) for the S2 mapping, keyed by the iCub joint.

    Values are about the operator's geometric axes (see the module docstring); the
    robot-specific signs are applied by the retargeting.
    """
    pelvis, t8, head = (rotations(motion, s) for s in ("Pelvis", "T8", "Head"))
    torso = pitch_roll_yaw(pelvis, t8)
    neck = pitch_roll_yaw(t8, head)
    angles = {
        "torso_pitch": torso[:, 0], "torso_roll": torso[:, 1], "torso_yaw": torso[:, 2],
        "neck_pitch": neck[:, 0], "neck_roll": neck[:, 1], "neck_yaw": neck[:, 2],
    }
    for side, name in SIDES.items():
        shoulder = motion.position(f"{name}UpperArm")
        elbow = motion.position(f"{name}ForeArm")
        wrist = motion.position(f"{name}Hand")
        upper = (elbow - shoulder) / np.linalg.norm(elbow - shoulder, axis=1, keepdims=True)
        fore = (wrist - elbow) / np.linalg.norm(wrist - elbow, axis=1, keepdims=True)
        angles[f"{side}_elbow"] = np.arccos(np.clip(np.einsum("ij,ij->i", upper, fore), -1, 1))
        upper_arm = rotations(motion, f"{name}UpperArm")
        forearm = rotations(motion, f"{name}ForeArm")
        upper_axis = limb_axis(motion, f"{name}UpperArm", f"{name}UpperArm", f"{name}ForeArm")
        fore_axis = limb_axis(motion, f"{name}ForeArm", f"{name}ForeArm", f"{name}Hand")
        angles[f"{side}_shoulder_yaw"] = np.unwrap(twist_about(t8, upper_arm, upper_axis))
        angles[f"{side}_wrist_prosup"] = np.unwrap(twist_about(upper_arm, forearm, fore_axis))
    return angles
