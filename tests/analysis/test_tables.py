"""Table S2 from replay summaries."""

import pytest

from teleoplog.analysis.tables import table_s2
from teleoplog.errors import ConfigError


def summary(value: float, reference: str = "undelayed") -> dict:
    return {"feedback_reference": reference,
            "feedback_rms": {"r_hand_x": value, "torso_pitch": value / 10},
            "feedback_rms_vs_operator": {"r_hand_x": 2 * value, "torso_pitch": value}}


def test_table_s2_is_the_mean_and_ratio_over_motions():
    table = table_s2([summary(0.01), summary(0.03)], [summary(0.08), summary(0.08)],
                     ["r_hand_x", "torso_pitch"])
    row = table["r_hand_x"]
    assert row["compensation"]["mean"] == pytest.approx(0.02)
    assert row["compensation"]["std"] == pytest.approx(0.01)
    assert row["ratio"] == pytest.approx(0.25) and row["unit"] == "m"
    assert table["torso_pitch"]["unit"] == "rad"


def test_table_s2_refuses_feedback_against_different_trajectories():
    mixed = [summary(0.01), summary(0.02, reference="operator")]
    with pytest.raises(ConfigError, match="different trajectories"):
        table_s2(mixed, [summary(0.08)], ["r_hand_x"])
    # Against the operator's stream every summary is comparable.
    table = table_s2(mixed, [summary(0.08)], ["r_hand_x"], key="feedback_rms_vs_operator")
    assert table["r_hand_x"]["ratio"] == pytest.approx(0.03 / 0.16)
