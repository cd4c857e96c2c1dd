"""The measured effect of each deviation from the paper (the table in docs/architecture.md).

Replays the sample Multiple Tasks test motions (Table S2's setting: tau_f = 750 ms +
N(0, 100 ms), tau_b = 750 ms) under the project's defaults, the paper preset, and the
defaults with one deviation switched back at a time, and prints Table S2's figures of the
compensated replays (hands' feedback RMS in cm and postures' in rad, mean over motions and
channels, against the non-delayed motion) with the delayed baseline's beside them.

    python benchmarks/preset_effects.py --no-ik            # the predictor's switches
    python benchmarks/preset_effects.py --only "default|ik"   # the IK's switches, with the IK

On demand (about 3 minutes without the IK, 2 per variant with it, on 2 cores).
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "cli")]

from teleoplog.channels import HAND_CHANNELS, is_cartesian  # noqa: E402
from teleoplog.data.demo_logs import find_logs, load_demonstrations  # noqa: E402
from teleoplog.predict.interface import PAPER_PREDICTOR_OPTIONS  # noqa: E402
from teleoplog.predict.presets import PAPER_IK_OPTIONS  # noqa: E402
from teleoplog.promp.training import TrainConfig, train_model  # noqa: E402
from teleoplog.replay.api import replay_log  # noqa: E402
from teleoplog.replay.config import ReplayConfig  # noqa: E402

SAMPLES = ROOT / "sample_logs" / "multiple-tasks"

SWITCHES: dict[str, tuple[dict, dict]] = {
    "default": ({}, {}),
    "paper": (dict(PAPER_PREDICTOR_OPTIONS), dict(PAPER_IK_OPTIONS)),
    "S18 discrete alpha": ({"alpha_mode": "discrete"}, {}),
    "S17 1 s window": ({"recognition_window_ns": 1_000_000_000}, {}),
    "S17 unscaled distances": ({"distance_scale": "none"}, {}),
    "no re-recognition": ({"re_recognition": False}, {}),
    "no rescue search": ({"rescue_search": False}, {}),
    "no silent-stream hand-back": ({"silent_stream_hand_back": False}, {}),
    "S29 variance + 5 cm": ({"fallback_bound": "variance"}, {}),
    "S28 raw unclamped sigmoid": ({"blend_min_ticks": 1, "blend_max_ticks": 1_000_000,
                                   "blend_rescaled": False}, {}),
    "ik: S1 ZMP bounds": ({}, {"support_method": "zmp"}),
    "ik: S1 tasks only (no com_y, shoulder yaw)": ({}, {"com_y_weight": 0.0,
                                                        "shoulder_yaw_weight": 0.0}),
}


def _figures(summary: dict) -> tuple[float, float]:
    rms = {c: v for c, v in summary["feedback_rms"].items() if v is not None}
    hands = [v for c, v in rms.items() if c in HAND_CHANNELS]
    postures = [v for c, v in rms.items() if not is_cartesian(c)]
    return float(np.mean(hands)), float(np.mean(postures))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-ik", action="store_true", help="Replays without the IK.")
    parser.add_argument("--only", default=None,
                        help="Variants whose name matches this regular expression.")
    args = parser.parse_args(argv)
    logs = find_logs([SAMPLES / "test"])
    with tempfile.TemporaryDirectory() as scratch:
        model = Path(scratch) / "model.npz"
        train_model(load_demonstrations([SAMPLES / "train"]), TrainConfig()).save(model)
        delayed = [_figures(replay_log(log, None, None, ReplayConfig(
            predictor="delayed", ik=not args.no_ik, seed=i))[1]) for i, log in enumerate(logs)]
        base_hands, base_postures = np.mean(delayed, axis=0)
        print(f"{len(logs)} motions, IK {'off' if args.no_ik else 'on'}; delayed: hands "
              f"{base_hands * 100:.2f} cm, postures {base_postures:.3f} rad")
        print("| variant | hands (cm) | postures (rad) | hands / delayed | task right | "
              "fallback ticks |")
        print("| --- | --- | --- | --- | --- | --- |")
        for name, (predictor, ik) in SWITCHES.items():
            if args.only and not re.search(args.only, name):
                continue
            if args.no_ik and ik and not predictor:
                continue
            figures, right, fallback, ticks = [], 0, 0, 0
            for i, log in enumerate(logs):
                config = ReplayConfig(ik=not args.no_ik, seed=i, predictor_options=predictor,
                                      ik_options=ik)
                _, summary = replay_log(log, None, model, config)
                figures.append(_figures(summary))
                right += summary["task"] == log.parent.name
                fallback += summary["modes"].get("fallback", 0)
                ticks += summary["ticks"]
            hands, postures = np.mean(figures, axis=0)
            print(f"| {name} | {hands * 100:.2f} | {postures:.3f} | {hands / base_hands:.2f} | "
                  f"{right}/{len(logs)} | {100 * fallback / ticks:.1f} % |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
