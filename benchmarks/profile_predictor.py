"""Where the prescient predictor's time goes in a replay: wall time per tick of its parts.

Run: ``python benchmarks/profile_predictor.py``. Trains the demo model on the sample
Multiple Tasks training set, replays 11 of the 41 test motions without the IK, and prints
each part's time averaged over all ticks (a part's time includes the parts it calls; the
timers add about 1 us per call). Not a benchmark row: a profile for docs/predictor.md.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parent)]

from bench_replay import timing  # noqa: E402

from teleoplog.demo import sample_logs_dir, train_demo_model  # noqa: E402
from teleoplog.predict import interface  # noqa: E402
from teleoplog.promp import conditioning, prescient, recognition  # noqa: E402
from teleoplog.promp.prescient import PrescientPredictor  # noqa: E402
from teleoplog.replay.api import replay_log  # noqa: E402
from teleoplog.replay.config import ReplayConfig  # noqa: E402

PARTS = {
    "step": (PrescientPredictor, "step"), "_observe": (PrescientPredictor, "_observe"),
    "_update_mode": (PrescientPredictor, "_update_mode"),
    "_output": (PrescientPredictor, "_output"), "_refit": (PrescientPredictor, "_refit"),
    "_predict": (PrescientPredictor, "_predict"),
    "_recognise": (PrescientPredictor, "_recognise"),
    "_diverges": (PrescientPredictor, "_diverges"),
    "condition": (conditioning.ChannelwisePosterior, "condition"),
    "RunningDistances.add": (recognition.RunningDistances, "add"),
    "modulated_distances": (recognition.ModulatedDistances, "__call__"),
    "likelihood_alpha": (prescient, "likelihood_alpha"),
    "filter accept": (interface.ObservationFilter, "accept"),
}


def main() -> None:
    logs = sample_logs_dir() / "multiple-tasks"
    files = sorted((logs / "test").rglob("*.mcap"))[::4]
    config = ReplayConfig(ik=False)
    with tempfile.TemporaryDirectory() as folder:
        model = train_demo_model(logs, Path(folder))
        replay_log(files[0], None, model, config)  # warm-up
        seconds: dict[str, float] = {}
        with timing(seconds, PARTS):
            ticks = sum(replay_log(f, None, model, config)[1]["ticks"] for f in files)
    print(f"{len(files)} test motions, {ticks} ticks, no IK; us per tick:")
    for name, value in sorted(seconds.items(), key=lambda item: -item[1]):
        print(f"  {name:22s} {value / ticks * 1e6:7.1f}")


if __name__ == "__main__":
    main()
