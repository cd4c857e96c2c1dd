"""Issue 7's acceptance criterion (the paper's Table S2) on the sample Multiple Tasks logs.

Train on the sample training set as the demo does, replay the 41 test motions with the
prescient predictor and with the delayed baseline at the paper's delays (forward
N(750 ms, 100 ms), backward 750 ms, no jitter buffer), the robot achieving its reference
exactly (``--no-ik``), and compare the RMS of the feedback the operator sees with the
operator's own motion (the paper: 0.26-0.35 of the non-compensated RMS on the hands).

Twice: on the tidy generator (the sample logs before issue 20), where the criterion holds
as the issue set it, and on the sample logs as they are, calibrated to the spread of the
paper's operators (issue 20), where the task is harder: compensation must still help on
every channel, by less.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplog.analysis.tables import table_s2
from teleoplog.batch import plan_jobs, run_jobs
from teleoplog.channels import HAND_CHANNELS
from teleoplog.data.demo_logs import find_logs
from teleoplog.demo import train_demo_model
from teleoplog.replay.api import replay_job
from teleoplog.replay.config import ReplayConfig

SAMPLES = Path(__file__).resolve().parents[2] / "sample_logs" / "multiple-tasks"
HAND_RATIO = {"tidy": 0.3, "human": 0.7}
"""Compensated over non-compensated feedback RMS, at most, on every hand coordinate."""
RECOGNISED = {"tidy": 1.0, "human": 0.75}
"""The share of the test motions whose task is recognised, at least."""


@pytest.fixture(scope="module", params=["tidy", "human"])
def replays(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("compensation")
    samples = SAMPLES
    if request.param == "tidy":
        from teleoplog.data.demo_logs import write_dataset

        samples = tmp_path_factory.mktemp("tidy")
        write_dataset("multiple-tasks", samples, 0, variability="tidy")
    model = train_demo_model(samples, out)
    tests = find_logs([samples / "test"])
    summaries = {}
    for predictor in ("promp", "delayed"):
        config = ReplayConfig(predictor=predictor, ik=False).to_dict()
        jobs = plan_jobs(tests, [samples / "test"], out / predictor,
                         {"model": str(model), "config": config})
        results = run_jobs(replay_job, jobs, workers=2, force=True)
        failed = [r for r in results if r.status == "failed"]
        assert not failed, failed[0].message
        summaries[predictor] = [r.value for r in results]
    return request.param, samples, tests, summaries


def test_the_sample_test_set_has_the_papers_41_motions(replays):
    _, _, tests, _ = replays
    assert len(tests) == 41


def test_compensation_cuts_the_hands_feedback_error(replays):
    variability, _, _, summaries = replays
    channels = list(summaries["promp"][0]["feedback_rms"])
    table = table_s2(summaries["promp"], summaries["delayed"], channels)
    hands = {c: round(table[c]["ratio"], 3) for c in HAND_CHANNELS}
    assert all(ratio <= HAND_RATIO[variability] for ratio in hands.values()), hands
    worse = {c: round(row["ratio"], 3) for c, row in table.items() if not row["ratio"] < 1.0}
    assert not worse, f"compensation is not better on {worse}"


def test_the_test_motions_are_recognised(replays):
    variability, samples, tests, summaries = replays
    wrong = [(str(path.relative_to(samples)), summary["task"])
             for path, summary in zip(tests, summaries["promp"], strict=True)
             if summary["task"] != path.parent.name]
    assert 1.0 - len(wrong) / len(tests) >= RECOGNISED[variability], wrong
