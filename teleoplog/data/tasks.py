"""Task shapes of the paper's datasets (Appendix II), as displacements from the home pose.

A task is a set of channel displacements: ``goal`` (where the channel ends, relative to
where it starts) and ``via`` (a bump that peaks mid-motion and returns: reaching down
and coming back up with a box, looking down at a bottle...). Units: metres for the
Cartesian channels, radians for postures. The values keep the motions inside what the
iCub reaches from its home posture; the controller's tests track every one of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class TaskShape:
    """The nominal displacement of each channel over one motion of a task."""

    name: str
    duration_s: float
    goal: dict[str, float] = field(default_factory=dict)
    via: dict[str, float] = field(default_factory=dict)
    start: dict[str, float] = field(default_factory=dict)
    """Offset of the initial posture from home (a held box, for the placing tasks)."""


HOLD_BOX = {"r_hand_x": 0.04, "r_hand_y": 0.07, "l_hand_x": 0.04, "l_hand_y": -0.07,
            "r_hand_z": 0.0, "l_hand_z": 0.0, "r_elbow": 0.1, "l_elbow": 0.1}
"""Both hands brought together in front of the chest, holding a box."""


def _both_hands(dx: float = 0.0, dz: float = 0.0, dy_in: float = 0.0) -> dict[str, float]:
    return {"r_hand_x": dx, "l_hand_x": dx, "r_hand_z": dz, "l_hand_z": dz,
            "r_hand_y": dy_in, "l_hand_y": -dy_in}


BOTTLE_TASKS: dict[str, TaskShape] = {
    "reach_bottle_table": TaskShape(
        "reach_bottle_table", 6.1,
        goal={"r_hand_x": 0.07, "r_hand_y": 0.05, "r_hand_z": -0.04, "torso_pitch": 0.12,
              "torso_yaw": 0.06, "com_x": 0.008, "waist_z": -0.004, "neck_pitch": 0.25,
              "neck_yaw": -0.12, "r_shoulder_yaw": 0.15, "r_elbow": -0.25,
              "r_wrist_prosup": 0.3},
        via={"r_hand_z": 0.02},
    ),
    "reach_bottle_box": TaskShape(
        "reach_bottle_box", 6.1,
        goal={"r_hand_x": 0.06, "r_hand_y": 0.03, "r_hand_z": 0.09, "torso_pitch": 0.04,
              "torso_yaw": 0.04, "com_x": 0.004, "neck_pitch": -0.08, "neck_yaw": -0.1,
              "r_shoulder_yaw": 0.1, "r_elbow": -0.15, "r_wrist_prosup": 0.2},
        via={"r_hand_x": -0.01},
    ),
}
"""Reaching a bottle with the right hand (Fig. S1): on the table, or on top of a box."""

BOX_TASKS: dict[str, TaskShape] = {
    "pick_low": TaskShape(
        "pick_low", 7.2,
        goal={**HOLD_BOX, "r_hand_z": 0.02, "l_hand_z": 0.02},
        via={**_both_hands(dx=0.05, dz=-0.12), "torso_pitch": 0.3, "waist_z": -0.04,
             "com_x": 0.012, "neck_pitch": 0.3},
    ),
    "pick_mid": TaskShape(
        "pick_mid", 7.2,
        goal={**HOLD_BOX, "r_hand_z": 0.03, "l_hand_z": 0.03},
        via={**_both_hands(dx=0.06, dz=-0.06), "torso_pitch": 0.18, "waist_z": -0.02,
             "com_x": 0.008, "neck_pitch": 0.18},
    ),
    "pick_table": TaskShape(
        "pick_table", 7.2,
        goal={**HOLD_BOX, "r_hand_z": 0.05, "l_hand_z": 0.05},
        via={**_both_hands(dx=0.07, dz=0.0), "torso_pitch": 0.1, "com_x": 0.006,
             "neck_pitch": 0.12, "torso_yaw": 0.05},
    ),
    "place_floor": TaskShape(
        "place_floor", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.03, dz=-0.13), "torso_pitch": 0.32, "waist_z": -0.045,
             "com_x": 0.012, "neck_pitch": 0.3},
    ),
    "place_table": TaskShape(
        "place_table", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.06, dz=0.02), "torso_pitch": 0.12, "com_x": 0.006,
             "neck_pitch": 0.1},
    ),
    "place_container": TaskShape(
        "place_container", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.05, dz=0.08), "torso_pitch": 0.05, "neck_pitch": -0.1,
             "torso_yaw": -0.1},
    ),
    "place_person": TaskShape(
        "place_person", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.08, dz=0.04), "torso_pitch": 0.08, "com_x": 0.008,
             "neck_pitch": -0.05, "torso_yaw": 0.12, "neck_yaw": 0.15},
    ),
}
"""Handling a box (Fig. S2): three ways of picking it up, four of placing it."""

OBSTACLE_DETOURS: dict[str, dict[str, float]] = {
    "none": {},
    "front_box": {"r_hand_z": 0.05, "r_hand_y": -0.015},
    "side_box": {"r_hand_y": -0.045, "r_hand_z": 0.015},
    # test-only layouts (new places, inside the spread of the training ones)
    "front_low": {"r_hand_z": 0.035},
    "side_near": {"r_hand_y": -0.03, "r_hand_z": 0.03},
    "between_two": {"r_hand_z": 0.025, "r_hand_y": -0.025},
}
"""Detours of the right hand around an obstacle (a mid-motion bump), Fig. S3."""
