"""S1's task weights as printed (Appendix I-B), on the IK's configuration."""

from __future__ import annotations

from teleoplog.control.config import IKConfig
from teleoplog.predict.presets import paper_ik_config

PAPER_S1_WEIGHTS = {
    "hand_weight": 1.0,            # f_i: hand positions, w_i = 1
    "waist_height_weight": 0.65,   # f_i: waist height, w_i = 0.65
    "neck_weight": 1.0,            # g_j: head posture, w_j = 1
    "torso_weight": 0.72,          # g_j: torso posture, w_j = 0.72
    "elbow_wrist_weight": 0.11,    # g_j: elbow and wrist postures, w_j = 0.11
}


def test_the_default_and_paper_ik_weigh_the_tasks_as_s1():
    for config in (IKConfig(), paper_ik_config()):
        assert {name: getattr(config, name) for name in PAPER_S1_WEIGHTS} == PAPER_S1_WEIGHTS


def test_the_paper_ik_bounds_the_zmp_and_tracks_only_s1s_tasks():
    paper = paper_ik_config()
    assert paper.support_method == "zmp"         # S1: "zero moment point bounds"
    assert paper.com_y_weight == 0.0 and paper.shoulder_yaw_weight == 0.0
    assert IKConfig().support_method == "com"    # the project's default
