"""Task shapes of the paper's datasets (Appendix II), as displacements from the home pose.

A task is a set of channel displacements: ``goal`` (where the channel ends, relative to
where it starts) and ``via`` (an excursion that is there mid-motion and gone at the end:
reaching down and coming back up with a box, looking down at a bottle...), and a ``plan``:
the sub-movements the motion is made of. Units: metres for the Cartesian channels, radians
for postures. The values keep the motions inside what the iCub reaches from its home
posture; the controller's tests track every one of them.

The plan follows well-established observations of human reaching. A long movement is a
superposition of overlapping minimum-jerk sub-movements, each with a bell-shaped speed
profile (Flash and Henis, J. Cogn. Neurosci. 1991; Rohrer and Hogan, Biol. Cybern. 2003).
The body parts do not start together: the gaze goes to the target first and fast, the
hand follows and the trunk is slower (eye-head-hand coordination; Pelz, Hayhoe and
Loeber, Exp. Brain Res. 2001). The hand's first movement points at where it is going
(hand paths are nearly straight; Morasso, Exp. Brain Res. 1981). So a motion starts with
the operator looking at the target and moving the hands a couple of centimetres towards
it (a sharp onset) while starting to lean; the hands then wait for the trunk (a pause of
about a second), the transport follows (most of the displacement, at 0.1-0.2 m/s) and a
slower final sub-movement (grasp, lift or release) ends the motion.
"""

from __future__ import annotations

from dataclasses import dataclass, field

DATASETS = ("multiple-tasks", "obstacles", "goals")
"""The paper's three datasets (Appendix II), in its order."""

BODY_PARTS = ("gaze", "trunk", "arms")
"""The channel groups of a plan: the head, the trunk (CoM, waist, torso), the arms."""

GAZE_CHANNELS = ("neck_pitch", "neck_yaw")
TRUNK_CHANNELS = ("com_x", "com_y", "waist_z", "torso_pitch", "torso_roll", "torso_yaw")


def body_part(channel: str) -> str:
    """The plan group a channel belongs to (see :data:`BODY_PARTS`)."""
    if channel in GAZE_CHANNELS:
        return "gaze"
    if channel in TRUNK_CHANNELS:
        return "trunk"
    return "arms"


@dataclass(frozen=True)
class SubMovement:
    """One minimum-jerk sub-movement of a motion.

    ``onset`` and ``duration`` are fractions of the motion's duration; ``reach`` gives, per
    body part, where the sub-movement takes it: (fraction of the goal displacement, fraction
    of the via excursion) at the end of the sub-movement. A body part not named stays where
    the previous sub-movements took it. ``lead_m`` (instead of reaching for the arms) moves
    the hands ``lead_m`` metres straight towards where the next sub-movement of the arms
    takes them (the hand that moves farther; the other hand and the arm joints in
    proportion): the first, quick part of a reach, which points at the target (hand paths
    are nearly straight; Morasso, Exp. Brain Res. 1981).
    """

    name: str
    onset: float
    duration: float
    reach: dict[str, tuple[float, float]] = field(default_factory=dict)
    lead_m: float = 0.0


@dataclass(frozen=True)
class TaskShape:
    """The nominal displacement of each channel over one motion of a task, and its plan."""

    name: str
    duration_s: float
    goal: dict[str, float] = field(default_factory=dict)
    via: dict[str, float] = field(default_factory=dict)
    start: dict[str, float] = field(default_factory=dict)
    """Offset of the initial posture from home (a held box, for the placing tasks)."""
    plan: tuple[SubMovement, ...] = ()
    """The sub-movements; the last one ends at the goal with no via excursion left."""


def _all(goal: float, via: float) -> dict[str, tuple[float, float]]:
    return {part: (goal, via) for part in BODY_PARTS}


LEAD_M = 0.02
"""m: how far the hands go in the first, quick sub-movement of a motion."""

REACH_PLAN = (
    SubMovement("look", 0.0, 0.12, {"gaze": (0.7, 0.7)}),
    SubMovement("lift", 0.0, 0.16, lead_m=LEAD_M),
    SubMovement("lean", 0.0, 0.40, {"trunk": (0.25, 0.25)}),
    SubMovement("transport", 0.31, 0.38, {"gaze": (1.0, 1.0), "trunk": (0.9, 1.0),
                                          "arms": (0.85, 1.0)}),
    SubMovement("grasp", 0.62, 0.38, _all(1.0, 0.0)),
)
"""Reaching a bottle: look at it and lift the hand towards it, start to lean; carry the
hand over (around an obstacle); close in on the bottle and grasp it."""

PICK_PLAN = (
    SubMovement("look", 0.0, 0.12, {"gaze": (0.0, 0.7)}),
    SubMovement("reach out", 0.0, 0.16, lead_m=LEAD_M),
    SubMovement("lean", 0.0, 0.40, {"trunk": (0.0, 0.3)}),
    SubMovement("bend", 0.28, 0.32, {"gaze": (0.0, 1.0), "trunk": (0.0, 1.0),
                                     "arms": (0.6, 1.0)}),
    SubMovement("lift", 0.58, 0.42, _all(1.0, 0.0)),
)
"""Picking up a box: look at it and bring the hands out towards it, start to lean; bend
down and take it between the hands; stand up with it."""

PLACE_PLAN = (
    SubMovement("look", 0.0, 0.12, {"gaze": (0.0, 0.7)}),
    SubMovement("carry", 0.0, 0.16, lead_m=LEAD_M),
    SubMovement("lean", 0.0, 0.40, {"trunk": (0.0, 0.3)}),
    SubMovement("lower", 0.28, 0.32, {"gaze": (0.0, 1.0), "trunk": (0.1, 1.0),
                                      "arms": (0.5, 1.0)}),
    SubMovement("release", 0.58, 0.42, _all(1.0, 0.0)),
)
"""Placing a box: look where it goes and move it towards there, start to lean; put it
down, opening the hands; come back to the standing posture."""


HOLD_BOX = {"r_hand_x": 0.04, "r_hand_y": 0.07, "l_hand_x": 0.04, "l_hand_y": -0.07,
            "r_hand_z": 0.0, "l_hand_z": 0.0, "r_elbow": 0.1, "l_elbow": 0.1}
"""Both hands brought together in front of the chest, holding a box."""


def _both_hands(dx: float = 0.0, dz: float = 0.0, dy_in: float = 0.0) -> dict[str, float]:
    return {"r_hand_x": dx, "l_hand_x": dx, "r_hand_z": dz, "l_hand_z": dz,
            "r_hand_y": dy_in, "l_hand_y": -dy_in}


BOTTLE_TASKS: dict[str, TaskShape] = {
    "reach_bottle_table": TaskShape(
        "reach_bottle_table", 6.1, plan=REACH_PLAN,
        goal={"r_hand_x": 0.119, "r_hand_y": 0.085, "r_hand_z": -0.068, "torso_pitch": 0.156,
              "torso_yaw": 0.078, "com_x": 0.01, "waist_z": -0.005, "neck_pitch": 0.325,
              "neck_yaw": -0.156, "r_shoulder_yaw": 0.195, "r_elbow": -0.325,
              "r_wrist_prosup": 0.39},
        via={"r_hand_z": 0.034},
    ),
    "reach_bottle_box": TaskShape(
        "reach_bottle_box", 6.1, plan=REACH_PLAN,
        goal={"r_hand_x": 0.102, "r_hand_y": 0.051, "r_hand_z": 0.153, "torso_pitch": 0.052,
              "torso_yaw": 0.052, "com_x": 0.005, "neck_pitch": -0.104, "neck_yaw": -0.13,
              "r_shoulder_yaw": 0.13, "r_elbow": -0.195, "r_wrist_prosup": 0.26},
        via={"r_hand_x": -0.017},
    ),
}
"""Reaching a bottle with the right hand (Fig. S1): on the table, or on top of a box."""

BOX_TASKS: dict[str, TaskShape] = {
    "pick_low": TaskShape(
        "pick_low", 7.2, plan=PICK_PLAN,
        goal={**HOLD_BOX, "r_hand_z": 0.034, "l_hand_z": 0.034},
        via={**_both_hands(dx=0.085, dz=-0.204), "torso_pitch": 0.39, "waist_z": -0.052,
             "com_x": 0.016, "neck_pitch": 0.39},
    ),
    "pick_mid": TaskShape(
        "pick_mid", 7.2, plan=PICK_PLAN,
        goal={**HOLD_BOX, "r_hand_z": 0.051, "l_hand_z": 0.051},
        via={**_both_hands(dx=0.102, dz=-0.102), "torso_pitch": 0.234, "waist_z": -0.026,
             "com_x": 0.01, "neck_pitch": 0.234},
    ),
    "pick_table": TaskShape(
        "pick_table", 7.2, plan=PICK_PLAN,
        goal={**HOLD_BOX, "r_hand_z": 0.085, "l_hand_z": 0.085},
        via={**_both_hands(dx=0.119, dz=0.0), "torso_pitch": 0.13, "com_x": 0.008,
             "neck_pitch": 0.156, "torso_yaw": 0.065},
    ),
    "place_floor": TaskShape(
        "place_floor", 5.8, plan=PLACE_PLAN, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.051, dz=-0.221), "torso_pitch": 0.416, "waist_z": -0.058,
             "com_x": 0.016, "neck_pitch": 0.39},
    ),
    "place_table": TaskShape(
        "place_table", 5.8, plan=PLACE_PLAN, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.102, dz=0.034), "torso_pitch": 0.156, "com_x": 0.008,
             "neck_pitch": 0.13},
    ),
    "place_container": TaskShape(
        "place_container", 5.8, plan=PLACE_PLAN, start=HOLD_BOX,
        goal={k: -v for k, v in HOLD_BOX.items()},
        via={**_both_hands(dx=0.085, dz=0.136), "torso_pitch": 0.065, "neck_pitch": -0.13,
             "torso_yaw": -0.13},
    ),
    "place_person": TaskShape(
        "place_person", 5.8, plan=PLACE_PLAN, start=HOLD_BOX,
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


BOTTLE_REACHING = "bottle_reaching"
BOX_HANDLING = "box_handling"
"""The paper's two scenarios of Dataset Multiple Tasks (Fig. S1, S2)."""


def scenario_of(task: str) -> str:
    """The paper's scenario of a task: bottle reaching (Fig. S1) or box handling (Fig. S2).

    Tasks of neither (imported datasets) are their own scenario.
    """
    if task in BOTTLE_TASKS or task.startswith("reach"):
        return BOTTLE_REACHING
    if task in BOX_TASKS or task.startswith(("pick", "place")):
        return BOX_HANDLING
    return task
