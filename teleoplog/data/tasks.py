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
        goal={"r_hand_x": 0.119, "r_hand_y": 0.085, "r_hand_z": -0.068, "torso_pitch": 0.156,
              "torso_yaw": 0.078, "com_x": 0.01, "waist_z": -0.005, "neck_pitch": 0.325,
              "neck_yaw": -0.156, "r_shoulder_yaw": 0.195, "r_elbow": -0.325,
              "r_wrist_prosup": 0.39},
        via={"r_hand_z": 0.034},
    ),
    "reach_bottle_box": TaskShape(
        "reach_bottle_box", 6.1,
        goal={"r_hand_x": 0.102, "r_hand_y": 0.051, "r_hand_z": 0.153, "torso_pitch": 0.052,
              "torso_yaw": 0.052, "com_x": 0.005, "neck_pitch": -0.104, "neck_yaw": -0.13,
              "r_shoulder_yaw": 0.13, "r_elbow": -0.195, "r_wrist_prosup": 0.26},
        via={"r_hand_x": -0.017},
    ),
}
"""Reaching a bottle with the right hand (Fig. S1): on the table, or on top of a box."""

BOX_TASKS: dict[str, TaskShape] = {
    "pick_low": TaskShape(
        "pick_low", 7.2,
        goal={**HOLD_BOX, "r_hand_z": 0.034, "l_hand_z": 0.034},
        via={**_both_hands(dx=0.085, dz=-0.204), "torso_pitch": 0.39, "waist_z": -0.052,
             "com_x": 0.016, "neck_pitch": 0.39},
    ),
    "pick_mid": TaskShape(
        "pick_mid", 7.2,
        goal={**HOLD_BOX, "r_hand_z": 0.051, "l_hand_z": 0.051},
        via={**_both_hands(dx=0.102, dz=-0.102), "torso_pitch": 0.234, "waist_z": -0.026,
             "com_x": 0.01, "neck_pitch": 0.234},
    ),
    "pick_table": TaskShape(
        "pick_table", 7.2,
        goal={**HOLD_BOX, "r_hand_z": 0.085, "l_hand_z": 0.085},
        via={**_both_hands(dx=0.119, dz=0.0), "torso_pitch": 0.13, "com_x": 0.008,
             "neck_pitch": 0.156, "torso_yaw": 0.065},
    ),
    "place_floor": TaskShape(
        "place_floor", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.051, dz=-0.221), "torso_pitch": 0.416, "waist_z": -0.058,
             "com_x": 0.016, "neck_pitch": 0.39},
    ),
    "place_table": TaskShape(
        "place_table", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.102, dz=0.034), "torso_pitch": 0.156, "com_x": 0.008,
             "neck_pitch": 0.13},
    ),
    "place_container": TaskShape(
        "place_container", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.085, dz=0.136), "torso_pitch": 0.065, "neck_pitch": -0.13,
             "torso_yaw": -0.13},
    ),
    "place_person": TaskShape(
        "place_person", 5.8, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.136, dz=0.068), "torso_pitch": 0.104, "com_x": 0.01,
             "neck_pitch": -0.065, "torso_yaw": 0.156, "neck_yaw": 0.195},
    ),
}
"""Handling a box (Fig. S2): three ways of picking it up, four of placing it."""

OBSTACLE_DETOURS: dict[str, dict[str, float]] = {
    "none": {},
    "front_box": {"r_hand_z": 0.075, "r_hand_y": -0.022},
    "side_box": {"r_hand_y": -0.068, "r_hand_z": 0.022},
    # test-only layouts (new places, inside the spread of the training ones)
    "front_low": {"r_hand_z": 0.053},
    "side_near": {"r_hand_y": -0.045, "r_hand_z": 0.045},
    "between_two": {"r_hand_z": 0.038, "r_hand_y": -0.038},
}
"""Detours of the right hand around an obstacle (a mid-motion bump), Fig. S3."""
