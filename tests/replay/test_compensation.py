"""Table S2 on the sample Multiple Tasks test set: prediction compensates the delays.

At the paper's delays (tau_f ~ N(750 ms, 100 ms), tau_b = 750 ms), the feedback the
operator sees with the prescient predictor must be at most 0.3x the non-compensated
error on every hand coordinate (the paper: 0.26-0.35), lower on every channel, and the
task must be recognised in every test motion. Without the IK, so that the predictor is
measured, not the controller's trade-offs between tasks.
"""

from __future__ import annotations

from teleoplog.analysis.tables import table_s2
from teleoplog.batch import plan_jobs, run_jobs
from teleoplog.channels import HAND_CHANNELS
from teleoplog.data.demo_logs import find_logs
from teleoplog.demo import sample_logs_dir, train_demo_model
from teleoplog.replay.api import replay_job
from teleoplog.replay.config import ReplayConfig


def test_prescient_replay_reaches_the_papers_compensation(tmp_path):
    logs = sample_logs_dir() / "multiple-tasks"
    model = train_demo_model(logs, tmp_path)
    tests = find_logs([logs / "test"])
    summaries = {}
    for predictor in ("promp", "delayed"):
        config = ReplayConfig(predictor=predictor, ik=False).to_dict()
        jobs = plan_jobs(tests, [logs / "test"], tmp_path / predictor,
                         {"model": str(model), "config": config})
        results = run_jobs(replay_job, jobs, workers=2)
        assert all(r.status == "done" for r in results), [r.message for r in results]
        summaries[predictor] = [r.value for r in results]
    channels = list(summaries["promp"][0]["feedback_rms"])
    table = table_s2(summaries["promp"], summaries["delayed"], channels)
    for channel in HAND_CHANNELS:
        assert table[channel]["ratio"] <= 0.3, (channel, table[channel]["ratio"])
    worse = {c: round(row["ratio"], 2) for c, row in table.items() if row["ratio"] >= 1.0}
    assert not worse, worse
    truth = [p.parent.name for p in tests]
    wrong = [(t, s["task"]) for t, s in zip(truth, summaries["promp"], strict=True)
             if s["task"] != t]
    assert not wrong, wrong
