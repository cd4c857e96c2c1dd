"""The paper's Tables S1 and S2 (Dataset Multiple Tasks), as printed in its supplementary
material: the figures teleoplog's own are put next to, and the target of the synthetic
data's calibration (:mod:`teleoplog.analysis.calibration`)."""

from __future__ import annotations

from teleoplog.data.tasks import BOTTLE_REACHING, BOX_HANDLING

PAPER_CHANNELS = (
    ("neck_yaw", "head yaw"), ("torso_pitch", "torso pitch"), ("torso_roll", "torso roll"),
    ("torso_yaw", "torso yaw"), ("r_shoulder_yaw", "r. shoulder yaw"),
    ("r_elbow", "r. elbow"), ("r_wrist_prosup", "r. wrist prosup."),
    ("r_hand_x", "r. hand x"), ("r_hand_y", "r. hand y"), ("r_hand_z", "r. hand z"),
    ("com_x", "com x"), ("com_y", "com y"), ("waist_z", "waist z"))
"""The channels of the paper's tables, in its order, with its names."""


def _cells(text: str) -> list[tuple[float, float]]:
    return [tuple(float(x) for x in cell.split("±")) for cell in text.split()]


def _paper_table(rows: dict[str, str]) -> dict[str, list[tuple[float, float]]]:
    return {channel: _cells(text) for channel, text in rows.items()}


PAPER_TABLE_S1 = {
    BOX_HANDLING: _paper_table({
        "neck_yaw": "0.112±0.049 0.080±0.028 0.045±0.012 0.012±0.009",
        "torso_pitch": "0.155±0.064 0.120±0.046 0.054±0.030 0.018±0.008",
        "torso_roll": "0.119±0.049 0.103±0.038 0.055±0.028 0.017±0.008",
        "torso_yaw": "0.168±0.053 0.136±0.049 0.079±0.032 0.049±0.019",
        "r_shoulder_yaw": "0.164±0.059 0.109±0.050 0.053±0.019 0.040±0.011",
        "r_elbow": "0.169±0.072 0.146±0.038 0.097±0.032 0.033±0.010",
        "r_wrist_prosup": "0.113±0.049 0.092±0.022 0.043±0.012 0.026±0.008",
        "r_hand_x": "3.76±0.91 2.10±0.48 1.57±0.49 0.78±0.12",
        "r_hand_y": "3.55±0.93 1.91±0.40 0.97±0.32 0.52±0.10",
        "r_hand_z": "2.98±0.91 2.34±0.83 1.22±0.27 0.66±0.19",
        "com_x": "2.40±0.76 0.98±0.26 0.57±0.21 0.23±0.14",
        "com_y": "1.12±0.55 0.58±0.26 0.29±0.18 0.20±0.13",
        "waist_z": "3.53±1.04 2.74±0.93 1.68±0.57 0.65±0.22"}),
    BOTTLE_REACHING: _paper_table({
        "neck_yaw": "0.083±0.038 0.040±0.015 0.023±0.011 0.010±0.008",
        "torso_pitch": "0.103±0.056 0.061±0.022 0.044±0.015 0.019±0.008",
        "torso_roll": "0.082±0.042 0.054±0.016 0.032±0.010 0.016±0.008",
        "torso_yaw": "0.088±0.046 0.065±0.039 0.049±0.023 0.033±0.018",
        "r_shoulder_yaw": "0.172±0.059 0.114±0.056 0.055±0.024 0.027±0.011",
        "r_elbow": "0.220±0.083 0.097±0.032 0.065±0.017 0.034±0.011",
        "r_wrist_prosup": "0.124±0.052 0.071±0.022 0.048±0.016 0.021±0.008",
        "r_hand_x": "3.54±0.88 1.62±0.65 0.61±0.33 0.48±0.14",
        "r_hand_y": "3.71±0.89 2.02±0.48 0.89±0.19 0.35±0.11",
        "r_hand_z": "2.71±0.80 1.99±0.79 0.77±0.29 0.50±0.13",
        "com_x": "0.78±0.53 0.39±0.22 0.29±0.12 0.12±0.10",
        "com_y": "0.80±0.44 0.52±0.29 0.29±0.12 0.11±0.10",
        "waist_z": "0.95±0.36 0.65±0.22 0.39±0.19 0.28±0.14"}),
}
"""Table S1 of the paper (Dataset Multiple Tasks): no obs, recognition, 1/4, 1/2 motion;
rad for postures, cm for the Cartesian channels. The supplementary's text extraction
prints the cm rows one line below their labels; we read the six value rows as r. hand x,
y, z, com x, y and waist z, in that order."""

PAPER_TABLE_S2 = {
    BOX_HANDLING: _paper_table({
        "neck_yaw": "0.024±0.011 0.035±0.012", "torso_pitch": "0.045±0.020 0.136±0.064",
        "torso_roll": "0.022±0.011 0.089±0.038", "torso_yaw": "0.069±0.028 0.129±0.055",
        "r_shoulder_yaw": "0.071±0.025 0.145±0.051", "r_elbow": "0.062±0.020 0.171±0.067",
        "r_wrist_prosup": "0.025±0.007 0.077±0.033", "r_hand_x": "1.02±0.31 2.95±1.12",
        "r_hand_y": "0.90±0.26 3.36±1.21", "r_hand_z": "0.96±0.30 2.96±0.75",
        "com_x": "0.90±0.13 1.24±0.36", "com_y": "0.79±0.11 1.06±0.39",
        "waist_z": "0.88±0.14 2.02±1.22"}),
    BOTTLE_REACHING: _paper_table({
        "neck_yaw": "0.013±0.007 0.021±0.011", "torso_pitch": "0.027±0.012 0.041±0.019",
        "torso_roll": "0.015±0.008 0.020±0.010", "torso_yaw": "0.019±0.009 0.032±0.011",
        "r_shoulder_yaw": "0.065±0.018 0.221±0.092", "r_elbow": "0.096±0.030 0.194±0.071",
        "r_wrist_prosup": "0.054±0.012 0.091±0.041", "r_hand_x": "1.29±0.33 4.97±1.46",
        "r_hand_y": "1.21±0.31 4.33±1.17", "r_hand_z": "1.11±0.25 4.15±1.13",
        "com_x": "0.33±0.07 1.01±0.20", "com_y": "0.24±0.06 1.01±0.32",
        "waist_z": "0.22±0.07 0.61±0.09"}),
}
"""Table S2 of the paper (mean round trip 1.5 s): compensation, no compensation."""
