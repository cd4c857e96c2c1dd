"""Entity paths, timelines and colours of a teleoplog recording (shared by logging and layout)."""

from __future__ import annotations

WORLD = "/world"
"""Root of the 3D scene: the project's world frame (x forward, y left, z up, z = 0 ground)."""
WORLD_FRAME = "world"
"""The named transform frame of the world, as in the replay's /tf."""
ROBOT = f"{WORLD}/robot"
ROBOT_JOINTS = f"{ROBOT}/joints"
"""One child entity per animated joint (and ``root`` for the floating base)."""
ROBOT_STATIC_TRANSFORMS = f"{ROBOT}/fixed_joints"
POINTS = f"{WORLD}/points"
TRAILS = f"{WORLD}/trails"
PLOTS = "/plots"
ERRORS = "/errors"
NETWORK = "/network"
PREDICTOR = "/predictor"
CAMERAS = "/cameras"
NOTES = "/notes"

TICK_TIMELINE = "tick"
"""Sequence timeline: the replay's tick number (100 Hz); streams off the tick grid get the
number of the last tick at or before their stamp."""
TIME_TIMELINE = "time"
"""Duration timeline: seconds since the first tick (robot and operator clocks are
synchronised in replays, Appendix III-C)."""

SOURCE_COLORS: dict[str, tuple[int, int, int]] = {
    "ideal": (40, 200, 80),
    "delayed": (230, 60, 50),
    "predicted": (250, 160, 30),
    "commanded": (60, 130, 240),
    "achieved": (170, 90, 220),
    "feedback": (30, 210, 220),
    "undelayed": (150, 150, 150),
}
"""One colour per stream, the same in the 3D view and in every plot."""
COLOR_NAMES: dict[str, str] = {"ideal": "green", "delayed": "red", "predicted": "orange",
                               "commanded": "blue", "achieved": "purple", "feedback": "cyan",
                               "undelayed": "grey"}
"""The names of SOURCE_COLORS, for colour keys."""
COLOR_KEY = ", ".join(f"{COLOR_NAMES[s]} {s}" for s in SOURCE_COLORS)

SOURCE_LABELS: dict[str, str] = {
    "ideal": "ideal (operator, /operator/reference)",
    "delayed": "delayed (received, /predictor/delayed)",
    "predicted": "predicted (/predictor/predicted)",
    "commanded": "commanded (/controller/reference)",
    "achieved": "achieved (robot, /robot/achieved)",
    "feedback": "feedback (seen by the operator, /operator/feedback)",
    "undelayed": "undelayed (the robot without delay, /robot/undelayed)",
}

ERROR_SOURCES: tuple[str, ...] = ("delayed", "commanded", "feedback")
"""Streams whose difference with the ideal reference is plotted."""

BODY_POINTS: dict[str, tuple[str, str, str | None]] = {
    "r_hand": ("r_hand_x", "r_hand_y", "r_hand_z"),
    "l_hand": ("l_hand_x", "l_hand_y", "l_hand_z"),
    "com": ("com_x", "com_y", None),
}
"""3D points drawn per stream: the hands, and the CoM's ground projection (z = 0)."""


def plot_path(channel: str, source: str) -> str:
    """Entity of one stream's value on one channel."""
    return f"{PLOTS}/{channel}/{source}"


def error_path(channel: str, source: str) -> str:
    """Entity of one stream's error against the ideal reference on one channel."""
    return f"{ERRORS}/{channel}/{source}"
