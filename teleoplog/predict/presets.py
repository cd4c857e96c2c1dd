"""Presets: named sets of options over the project's defaults.

``default`` is the project's own settings; ``paper`` switches every documented deviation
back to the paper's S1 and S17-S29 as printed (the table in docs/architecture.md gives each
deviation, the paper's choice, the default and the measured effect):

- the predictor (:data:`teleoplog.predict.interface.PAPER_PREDICTOR_OPTIONS`): S18's discrete
  alpha, a 1 s recognition window, S17's unscaled distances, no re-recognition, no rescue
  search, no silent-stream hand-back, S29's "variance plus 5 cm", S28's raw, unclamped
  sigmoid;
- the IK (:data:`PAPER_IK_OPTIONS`): the ZMP inside the support polygon (S1's "zero moment
  point bounds") instead of the CoM, and only S1's tasks in the cost (no com_y, no shoulder
  yaw).
"""

from __future__ import annotations

from typing import Any

from teleoplog.predict.interface import PRESETS, preset_predictor_options

__all__ = ["PAPER_IK_OPTIONS", "PRESETS", "preset_ik_options", "preset_options"]

PAPER_IK_OPTIONS: dict[str, Any] = {
    "support_method": "zmp",      # S1: "zero moment point bounds ... inside the support polygon"
    "com_y_weight": 0.0,          # S1's f_i: the hands and the waist height only
    "shoulder_yaw_weight": 0.0,   # S1's g_j: head, torso, elbows and wrists only
}
""":class:`~teleoplog.control.config.IKConfig` fields the paper preset changes."""


def preset_ik_options(name: str) -> dict[str, Any]:
    """The IKConfig options of a preset ("default": none changed)."""
    preset_predictor_options(name)  # checks the name
    return dict(PAPER_IK_OPTIONS) if name == "paper" else {}


def preset_options(name: str) -> tuple[dict[str, Any], dict[str, Any]]:
    """(PredictorConfig options, IKConfig options) of preset ``name`` (new dicts)."""
    return preset_predictor_options(name), preset_ik_options(name)


def paper_ik_config():
    """The IK of S1 as printed (:class:`~teleoplog.control.config.IKConfig`)."""
    from teleoplog.control.config import IKConfig

    return IKConfig(**PAPER_IK_OPTIONS)
