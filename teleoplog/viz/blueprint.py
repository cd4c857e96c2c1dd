"""The layout of a teleoplog recording: 3D scene, overlay plots, predictor and network."""

from __future__ import annotations

from collections.abc import Sequence

import rerun.blueprint as rrb

from teleoplog.channels import CARTESIAN_CHANNELS
from teleoplog.viz import entities as e
from teleoplog.viz import predictor as p

EYE_POSITION = (1.25, -0.95, 1.05)
"""The 3D view's eye: in front of the robot, to its right, above the hands."""
EYE_TARGET = (0.12, 0.0, 0.5)


COLOR_KEY = e.COLOR_KEY
NO_LEGEND = rrb.PlotLegend(visible=False)
"""Plot legends are clipped to a part of the plot's height: the colour key is in the title of
the first plot of each tab instead."""


def _unit(channel: str) -> str:
    return "m" if channel in CARTESIAN_CHANNELS or channel.endswith("_distance") else "rad"


def _channel_plot(channel: str, key: bool = False) -> rrb.TimeSeriesView:
    name = f"{channel} ({_unit(channel)})" + (f" - {COLOR_KEY}" if key else "")
    return rrb.TimeSeriesView(origin=f"{e.PLOTS}/{channel}", name=name, plot_legend=NO_LEGEND)


def _error_plot(name: str, key: bool = False) -> rrb.TimeSeriesView:
    title = f"{name} error vs ideal ({_unit(name)})" + (f" - {COLOR_KEY}" if key else "")
    return rrb.TimeSeriesView(origin=f"{e.ERRORS}/{name}", name=title, plot_legend=NO_LEGEND)


def _channel_tabs(channels: Sequence[str]) -> list[rrb.Container]:
    """Tabs of overlay plots: right hand, left hand, CoM and waist, posture, errors."""
    present = set(channels)
    groups = {
        "right hand": ["r_hand_x", "r_hand_y", "r_hand_z"],
        "left hand": ["l_hand_x", "l_hand_y", "l_hand_z"],
        "CoM & waist": ["com_x", "com_y", "waist_z"],
        "posture": [c for c in channels if c not in CARTESIAN_CHANNELS],
    }
    tabs: list[rrb.Container] = []
    for name, members in groups.items():
        members = [c for c in members if c in present]
        if not members:
            continue
        plots = [_channel_plot(c, key=k == 0 and len(members) <= 3)
                 for k, c in enumerate(members)]
        tabs.append(rrb.Vertical(*plots, name=name) if len(plots) <= 3
                    else rrb.Grid(*plots, grid_columns=3, name=name))
    distances = [_error_plot(f"{body}_distance", key=k == 0)
                 for k, body in enumerate(e.BODY_POINTS)]
    tabs.append(rrb.Vertical(*distances, name="errors (distance)"))
    tabs.append(rrb.Grid(*[_error_plot(c) for c in channels], grid_columns=4,
                         name="errors (channels)"))
    return tabs


def _camera_title(path: str) -> str:
    side, name = path.removeprefix(e.CAMERAS + "/").split("/", 1)
    return f"{name} ({'as captured' if side == 'robot' else 'as the operator sees it'})"


def build_blueprint(channels: Sequence[str], cameras: Sequence[str] = ()) -> rrb.Blueprint:
    """The default layout; ``cameras`` are the camera entities to show under the 3D view."""
    scene = rrb.Spatial3DView(
        origin=e.WORLD, name="robot, hands and CoM (colours as in the plots)",
        eye_controls=rrb.EyeControls3D(position=EYE_POSITION, look_target=EYE_TARGET,
                                       eye_up=(0.0, 0.0, 1.0)),
    )
    left: rrb.Container | rrb.View = scene
    if cameras:
        views = [rrb.Spatial2DView(origin=c, name=_camera_title(c)) for c in cameras]
        left = rrb.Vertical(scene, rrb.Grid(*views, grid_columns=min(len(views), 2)),
                            row_shares=[3, 2 if len(views) > 2 else 1])
    predictor_tabs = rrb.Tabs(
        rrb.TimeSeriesView(origin=p.BETA, name="beta per channel (S28)", plot_legend=NO_LEGEND),
        rrb.TimeSeriesView(origin=p.ALPHA, name="alpha (S18)"),
        rrb.TimeSeriesView(origin=p.TASK_DISTANCES, name="task distances (S17)"),
        rrb.TimeSeriesView(origin=p.MODE_CODE, name="mode code"),
        rrb.TextLogView(origin=p.LOG, name="mode log"),
        rrb.TextDocumentView(origin=e.NOTES, name="about"),
    )
    right = rrb.Vertical(
        rrb.Tabs(*_channel_tabs(channels)),
        rrb.StateTimelineView(origin=e.PREDICTOR, contents=[p.MODE, p.TASK],
                              name="predictor mode and task"),
        rrb.Horizontal(
            rrb.TimeSeriesView(origin=e.NETWORK, name="delays tau_f, tau_b (s)"),
            predictor_tabs,
        ),
        row_shares=[5, 1, 2],
    )
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[2, 3]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(timeline=e.TIME_TIMELINE, state="collapsed"),
        collapse_panels=False,
    )
