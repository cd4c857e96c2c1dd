"""Issue 20, point 1: synthetic demonstrations as varied as the paper's operators.

Table S1's "no observation" RMS (each test motion against its task's prior mean) of
every channel of both scenarios lies within 0.67-1.5x of the paper's with the default
(``human``) variability; the earlier, ``tidy`` generator was 3-15x below.
"""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.analysis.calibration import (
    BAND,
    TARGET_RATIO,
    calibrate,
    calibration_rows,
    markdown_table,
)
from teleoplog.data.demo_logs import load_demonstration
from teleoplog.data.synth import dataset_specs, synthesize
from teleoplog.data.variability import HUMAN_SPREAD, TIDY, spread_vector
from teleoplog.errors import ConfigError


@pytest.fixture(scope="module")
def rows():
    return calibration_rows(seed=0)


def test_every_channel_of_both_scenarios_is_within_the_band_of_the_paper(rows):
    """All but box handling's com x, kept at 0.35x so that the simulated robot stays up
    (TARGET_RATIO's docstring)."""
    assert len(rows) == 26
    assert set(TARGET_RATIO) == {("box_handling", "com_x")}
    outside = [f"{r.scenario} {r.channel}: {r.ratio:.2f}" for r in rows
               if not BAND[0] <= r.ratio <= BAND[1]
               and (r.scenario, r.channel) not in TARGET_RATIO]
    assert not outside
    for row in rows:
        target = TARGET_RATIO.get((row.scenario, row.channel))
        if target is not None:
            assert row.ratio == pytest.approx(target, rel=0.05)


def test_the_tidy_generator_was_far_below_the_paper(rows):
    """What the issue saw: the earlier generator 3-15x below on every channel."""
    assert max(r.tidy / r.paper for r in rows) < 0.9
    assert np.median([r.tidy / r.paper for r in rows]) < 0.3
    assert all(r.human > r.tidy for r in rows)


def test_the_committed_spreads_are_the_fit():
    """HUMAN_SPREAD is what :func:`calibrate` finds at seed 0, not numbers set by hand."""
    fitted = calibrate(seed=0)
    for scenario, row in HUMAN_SPREAD.items():
        for channel, value in row.items():
            assert value == pytest.approx(fitted[scenario][channel], rel=5e-3), (scenario,
                                                                                channel)


def test_the_table_renders_one_line_a_channel(rows):
    lines = markdown_table(rows)
    assert len(lines) == 2 + 26
    assert lines[2].startswith("| box handling | head yaw | rad |")


def test_tidy_is_the_earlier_generator_and_human_adds_to_it():
    spec = next(s for s in dataset_specs("multiple-tasks") if s.task == "pick_low")
    tidy = synthesize(spec, 0, variability=TIDY)
    human = synthesize(spec, 0)
    assert np.array_equal(tidy.stamps_ns, human.stamps_ns)
    assert not np.array_equal(tidy.values, human.values)
    assert np.array_equal(synthesize(spec, 0).values, human.values)
    no_spread = synthesize(spec, 0, spread_table={})
    assert np.array_equal(no_spread.values, tidy.values)


def test_the_left_arm_mirrors_the_right_in_box_handling_and_holds_still_in_bottle_reaching():
    from teleoplog.channels import REFERENCE_CHANNELS as C

    box, bottle = spread_vector("pick_low"), spread_vector("reach_bottle_table")
    assert box[C.index("l_hand_y")] == box[C.index("r_hand_y")] > 0
    assert bottle[C.index("l_hand_y")] == 0.0 < bottle[C.index("r_hand_y")]
    assert box[C.index("neck_pitch")] == box[C.index("neck_yaw")]
    assert not spread_vector("pick_low", TIDY).any()
    assert not spread_vector("putaside").any()  # a task of neither scenario
    with pytest.raises(ConfigError, match="unknown variability"):
        spread_vector("pick_low", "wild")


def test_record_synth_writes_the_variability_it_was_asked_for(tmp_path):
    from click.testing import CliRunner

    from teleoplog_cli.main import cli

    result = CliRunner().invoke(cli, ["record", "synth", "--dataset", "goals", "--out",
                                      str(tmp_path / "tidy"), "--variability", "tidy"])
    assert result.exit_code == 0, result.output
    log = sorted((tmp_path / "tidy").rglob("*.mcap"))[0]
    assert load_demonstration(log).metadata.get("variability") == "tidy"
    bad = CliRunner().invoke(cli, ["record", "synth", "--out", str(tmp_path / "x"),
                                   "--variability", "wild"])
    assert bad.exit_code == 2
