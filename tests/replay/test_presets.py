"""`--preset paper`: the paper's S1 and S17-S29 as printed, in the API and on the CLI."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.errors import ConfigError
from teleoplog.log import LogReader
from teleoplog.predict.interface import PAPER_PREDICTOR_OPTIONS, PredictorConfig
from teleoplog.predict.presets import PAPER_IK_OPTIONS, paper_ik_config, preset_options
from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog.replay.robot_side import make_robot_side
from teleoplog_cli.main import cli


def test_the_paper_preset_switches_every_listed_deviation_back():
    paper = PredictorConfig.paper()
    assert (paper.alpha_mode, paper.recognition_window_ns, paper.distance_scale,
            paper.fallback_bound) == ("discrete", 1_000_000_000, "none", "variance")
    assert not (paper.re_recognition or paper.rescue_search or paper.silent_stream_hand_back
                or paper.blend_rescaled)
    assert paper.blend_min_ticks == 1 and paper.blend_max_ticks >= 10_000
    # The rest is the default (the paper's own, or left open by it).
    default = PredictorConfig()
    assert paper == PredictorConfig(**{**vars(default), **PAPER_PREDICTOR_OPTIONS})
    ik = paper_ik_config()
    assert ik.support_method == "zmp" and ik.com_y_weight == 0 and ik.shoulder_yaw_weight == 0
    assert preset_options("default") == ({}, {})


def test_replay_config_preset_merges_explicit_options_over_the_preset():
    config = ReplayConfig.preset("paper", seed=4, predictor_options={"horizon_ticks": 7},
                                 ik_options={"support_margin": 0.03})
    assert config.seed == 4
    assert config.predictor_options == {**PAPER_PREDICTOR_OPTIONS, "horizon_ticks": 7}
    assert config.ik_options == {**PAPER_IK_OPTIONS, "support_margin": 0.03}
    assert ReplayConfig.from_dict(config.to_dict()) == config      # batch jobs
    # Without IK options the provenance record is what it was before they existed.
    assert "ik_options" not in ReplayConfig().to_dict()
    assert ReplayConfig.preset("default") == ReplayConfig()


@pytest.mark.parametrize(("make", "message"), [
    (lambda: ReplayConfig.preset("papers"), "unknown preset"),
    (lambda: ReplayConfig(ik_options={"hand_weigth": 1.0}), "unknown IK option"),
    (lambda: ReplayConfig(ik_options={"support_method": "feet"}), "support_method"),
    (lambda: PredictorConfig(fallback_bound="sigma"), "fallback_bound"),
    (lambda: PredictorConfig(distance_scale="z"), "distance_scale"),
])
def test_bad_preset_options_are_config_errors(make, message):
    with pytest.raises(ConfigError, match=message):
        make()


def test_the_robot_side_ik_gets_the_preset_options():
    from teleoplog.channels import REFERENCE_CHANNELS

    robot = make_robot_side("kinematic", True, REFERENCE_CHANNELS, "iCubGazeboV2_7",
                            ik_options=PAPER_IK_OPTIONS)
    assert robot.ik.config == paper_ik_config()
    assert make_robot_side("kinematic", True, REFERENCE_CHANNELS,
                           "iCubGazeboV2_7").ik.config.support_method == "com"


def test_cli_replay_with_the_paper_preset_records_it_and_uses_s18s_alpha_set(
        tmp_path, sample_model, test_log):
    out = tmp_path / "paper.mcap"
    result = CliRunner().invoke(cli, ["replay", str(test_log), "--model", str(sample_model),
                                      "--no-ik", "--preset", "paper", "--out", str(out)])
    assert result.exit_code == 0, result.output
    config = LogReader(out).metadata_value("provenance", "config")
    assert config["predictor_options"]["alpha_mode"] == "discrete"
    assert config["ik_options"] == PAPER_IK_OPTIONS
    replayed, _ = replay_log(test_log, None, sample_model,
                             ReplayConfig.preset("paper", ik=False))
    from teleoplog.replay.api import load_model

    model = load_model(sample_model, "promp")
    alphas = {a for t in model.tasks for a in t.alphas.tolist()}
    seen = {float(a) for a in replayed.ticks.alpha if np.isfinite(a)}
    assert seen and seen <= alphas                      # S18: alpha in S_alpha,k
    bad = CliRunner().invoke(cli, ["replay", str(test_log), "--model", str(sample_model),
                                   "--no-ik", "--preset", "nope", "--out", str(out)])
    assert bad.exit_code == 2
