"""The Foxglove layout of replay outputs (docs/foxglove-layout.json; docs/viewing.md).

A 3D panel draws the iCub from ``/robot_description`` on the ``/tf`` and ``/tf_static``
link tree, with the ideal, predicted and seen hands and CoM of ``/markers/tf`` beside it;
plots compare the streams channel by channel. Foxglove addresses a JointState's values by
index, so each plotted path carries its channel's name as its label; the indices follow
``teleoplog.channels.REFERENCE_CHANNELS``, the order every replay writes.

Regenerate with ``python -m teleoplog.viz.foxglove_layout > docs/foxglove-layout.json``.
"""

from __future__ import annotations

import json
from typing import Any

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.log import topics as tp

STREAMS = {"ideal": tp.OPERATOR_REFERENCE, "predicted": tp.PREDICTOR_PREDICTED,
           "commanded": tp.CONTROLLER_REFERENCE, "seen": tp.OPERATOR_FEEDBACK}
"""The streams each channel plot compares, by label."""
PLOTTED_CHANNELS = ("r_hand_x", "r_hand_z", "l_hand_z", "com_x", "torso_pitch", "r_elbow")
COLORS = {"ideal": "#4e79a7", "predicted": "#f28e2b", "commanded": "#59a14f",
          "seen": "#e15759"}


def channel_path(topic: str, channel: str) -> str:
    """Foxglove's message path of one channel of a named vector."""
    return f"{topic}.position[{REFERENCE_CHANNELS.index(channel)}]"


def _plot(title: str, paths: list[dict[str, Any]]) -> dict[str, Any]:
    return {"title": title, "paths": paths, "showXAxisLabels": True, "showYAxisLabels": True,
            "showLegend": True, "legendDisplay": "floating", "showPlotValuesInLegend": False,
            "isSynced": True, "xAxisVal": "timestamp", "sidebarDimension": 240}


def _three_d() -> dict[str, Any]:
    return {
        "cameraState": {"perspective": True, "distance": 3.0, "phi": 65, "thetaOffset": 135,
                        "targetOffset": [0, 0, 0.5], "target": [0, 0, 0],
                        "targetOrientation": [0, 0, 0, 1], "fovy": 45, "near": 0.01,
                        "far": 100},
        "followMode": "follow-none", "followTf": "world",
        "scene": {"transforms": {"showLabel": False, "axisScale": 0.5}},
        "transforms": {}, "topics": {tp.MARKERS_TF: {"visible": True}},
        "layers": {
            "grid": {"layerId": "foxglove.Grid", "instanceId": "grid", "label": "Ground",
                     "visible": True, "frameLocked": True, "frameId": "world", "size": 4,
                     "divisions": 8, "lineWidth": 1, "color": "#248eff",
                     "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1},
            "icub": {"layerId": "foxglove.Urdf", "instanceId": "icub", "label": "iCub",
                     "visible": True, "frameLocked": True, "sourceType": "topic",
                     "topic": tp.ROBOT_DESCRIPTION, "url": "", "filePath": "",
                     "parameter": "", "framePrefix": "", "displayMode": "visual",
                     "fallbackColor": "#ffffff", "order": 2},
        },
        "publish": {"type": "point", "poseTopic": "/move_base_simple/goal",
                    "pointTopic": "/clicked_point", "poseEstimateTopic": "/initialpose",
                    "poseEstimateXDeviation": 0.5, "poseEstimateYDeviation": 0.5,
                    "poseEstimateThetaDeviation": 0.26179939},
        "imageMode": {},
    }


def layout() -> dict[str, Any]:
    """The layout as Foxglove's "Import layout" reads it."""
    config: dict[str, Any] = {"3D!robot": _three_d()}
    plots = []
    for channel in PLOTTED_CHANNELS:
        key = f"Plot!{channel}"
        config[key] = _plot(channel, [
            {"value": channel_path(topic, channel), "enabled": True, "label": label,
             "color": COLORS[label], "timestampMethod": "receiveTime"}
            for label, topic in STREAMS.items()])
        plots.append(key)
    config["StateTransitions!mode"] = {
        "paths": [{"value": f"{tp.PREDICTOR_STATE}.mode", "timestampMethod": "receiveTime",
                   "label": "mode"},
                  {"value": f"{tp.PREDICTOR_STATE}.task", "timestampMethod": "receiveTime",
                   "label": "task"}],
        "isSynced": True, "showPoints": True}
    config["Plot!delays"] = _plot("tau_f, tau_b (s), alpha", [
        {"value": f"{tp.PREDICTOR_STATE}.{field}", "enabled": True, "label": field,
         "timestampMethod": "receiveTime"} for field in ("tau_f", "tau_b", "alpha")])
    return {
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {
            "direction": "row", "splitPercentage": 45,
            "first": {"direction": "column", "splitPercentage": 70, "first": "3D!robot",
                      "second": {"direction": "row", "first": "StateTransitions!mode",
                                 "second": "Plot!delays"}},
            "second": _stack(plots),
        },
    }


def _stack(panels: list[str]) -> Any:
    """Panels one above the other, equal heights."""
    if len(panels) == 1:
        return panels[0]
    return {"direction": "column", "splitPercentage": 100 / len(panels),
            "first": panels[0], "second": _stack(panels[1:])}


def layout_json() -> str:
    """The layout file's text (deterministic)."""
    return json.dumps(layout(), indent=2) + "\n"


if __name__ == "__main__":
    print(layout_json(), end="")
