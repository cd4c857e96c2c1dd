"""The synthetic data calibrated to people: Table S1's "no observation" error against the
paper's (issue 20).

Table S1's ``no obs`` column is the RMS of a test motion against its task's prior mean
(:mod:`teleoplog.analysis.portions`): how far people stray from their own average motion.
:func:`no_obs_table` computes it for the generator as it is, in memory and exactly as
``teleoplog results`` does on the written logs (train on the training split of Dataset
Multiple Tasks, detect each test motion's onset and end, score the right task's prior);
:func:`calibrate` fits :data:`teleoplog.data.variability.HUMAN_SPREAD`, per scenario and
channel, so that the ratio to the paper is 1.

The fit: with a channel's spread s, its no-obs RMS r(s) grows like sqrt(b^2 + k^2 s^2)
(b the tidy generator's part, k the channel's gain). Each round measures r at the current
spreads, updates k from that measurement and sets s = sqrt(max(p^2 - b^2, 0)) / k for the
paper's value p; a few rounds settle the interactions (the onset detector sees the hands).

``python -m teleoplog.analysis.calibration [--fit]`` prints the table (and the fitted one).
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.motions import EvalMotion
from teleoplog.analysis.paper_tables import PAPER_CHANNELS, PAPER_TABLE_S1
from teleoplog.analysis.portions import portion_errors
from teleoplog.analysis.render.cells import Unit
from teleoplog.channels import REFERENCE_CHANNELS, is_cartesian
from teleoplog.data.demonstration import Demonstration
from teleoplog.data.synth import dataset_specs, synthesize
from teleoplog.data.tasks import BOTTLE_REACHING, BOX_HANDLING, scenario_of
from teleoplog.data.variability import HUMAN, HUMAN_SPREAD, TIDY
from teleoplog.promp.segmentation import detect_motion
from teleoplog.promp.training import train_model

DATASET = "multiple-tasks"
"""Table S1 is the paper's on Dataset Multiple Tasks."""
SCENARIOS = (BOX_HANDLING, BOTTLE_REACHING)
BAND = (0.67, 1.5)
"""Issue 20: every channel's no-obs RMS within these multiples of the paper's (all but the
exceptions of :data:`TARGET_RATIO` below the band)."""
TARGET_RATIO: dict[tuple[str, str], float] = {(BOX_HANDLING, "com_x"): 0.35}
"""The ratio to the paper's a channel is fitted to where 1 is not (every other: 1).

Box handling's com x is the one channel kept out of the band, by our robot side: with
independent per-channel deviations, a CoM reference moved by the paper's spread (up to
8 cm from its start at 2 std) together with a leaning torso makes the simulated iCub
(whole-body IK, MuJoCo) fall: on 8 of the 95 Multiple Tasks logs at 1.0, on 4 at 0.7 and
on none at 0.35 (the three values tried; tests/sim/test_sim_sample_motions.py). A
generator whose trunk deviations keep the operator balanced (correlated CoM, waist and
torso) would lift this limit."""

SpreadTable = Mapping[str, Mapping[str, float]]


def no_obs_table(seed: int = 0, variability: str = HUMAN,
                 spread_table: SpreadTable | None = None) -> dict[str, dict[str, float]]:
    """scenario -> channel -> mean no-obs RMS over the test motions (m, rad), on the
    channels of the paper's Table S1."""
    demos = [synthesize(spec, seed, variability=variability, spread_table=spread_table)
             for spec in dataset_specs(DATASET)]
    training = [Demonstration(d.stamps_ns, d.values, REFERENCE_CHANNELS, d.spec.task,
                              source=d.spec.relative_path)
                for d in demos if d.spec.split == "train"]
    model = train_model(training)
    forecaster = ProMPForecaster(model)
    columns = [REFERENCE_CHANNELS.index(c) for c in model.channels]
    per_scenario: dict[str, list[np.ndarray]] = {}
    for demo in demos:
        if demo.spec.split != "test":
            continue
        values = demo.values[:, columns]
        bounds = detect_motion(demo.stamps_ns, values, model.channels, model.segmentation)
        if bounds is None:
            continue
        motion = EvalMotion(Path(demo.spec.relative_path), demo.spec.task, demo.stamps_ns,
                            values, model.channels, *bounds)
        [no_obs] = portion_errors(motion, forecaster, portions=("no_obs",))
        per_scenario.setdefault(scenario_of(demo.spec.task), []).append(no_obs.rms)
    return {scenario: dict(zip(model.channels, np.mean(rows, axis=0).tolist(), strict=True))
            for scenario, rows in per_scenario.items()}


def paper_no_obs(scenario: str, channel: str) -> float:
    """The paper's no-obs mean, in m or rad (its table prints cm for the Cartesian rows)."""
    value = PAPER_TABLE_S1[scenario][channel][0][0]
    return value / 100.0 if is_cartesian(channel) else value


def target_no_obs(scenario: str, channel: str) -> float:
    """What the fit aims at: the paper's no-obs mean times the channel's TARGET_RATIO."""
    return paper_no_obs(scenario, channel) * TARGET_RATIO.get((scenario, channel), 1.0)


@dataclass(frozen=True)
class CalibrationRow:
    """One channel of one scenario: the no-obs RMS tidy, calibrated and the paper's."""

    scenario: str
    channel: str
    label: str
    tidy: float
    human: float
    paper: float
    spread: float

    @property
    def ratio(self) -> float:
        """Calibrated over the paper's."""
        return self.human / self.paper


def calibration_rows(seed: int = 0) -> list[CalibrationRow]:
    """The calibration table: every channel of the paper's Table S1, both scenarios."""
    tidy = no_obs_table(seed, TIDY)
    human = no_obs_table(seed, HUMAN)
    return [CalibrationRow(scenario, channel, label, tidy[scenario][channel],
                           human[scenario][channel], paper_no_obs(scenario, channel),
                           HUMAN_SPREAD[scenario][channel])
            for scenario in SCENARIOS for channel, label in PAPER_CHANNELS]


def calibrate(seed: int = 0, rounds: int = 5) -> dict[str, dict[str, float]]:
    """Fit the spread table so that every channel's no-obs RMS equals the paper's."""
    base = no_obs_table(seed, TIDY)
    spreads = {s: {c: target_no_obs(s, c) for c, _ in PAPER_CHANNELS} for s in SCENARIOS}
    for _ in range(rounds):
        measured = no_obs_table(seed, HUMAN, spreads)
        for scenario in SCENARIOS:
            for channel, _ in PAPER_CHANNELS:
                b, r = base[scenario][channel], measured[scenario][channel]
                s = spreads[scenario][channel]
                if s <= 0.0 or r <= b:
                    continue
                gain = np.sqrt(r**2 - b**2) / s
                target = target_no_obs(scenario, channel)
                spreads[scenario][channel] = float(np.sqrt(max(target**2 - b**2, 0.0)) / gain)
    return spreads


def markdown_table(rows: list[CalibrationRow]) -> list[str]:
    """The calibration table as Markdown lines."""
    lines = ["| scenario | channel | unit | tidy | calibrated | paper | ratio | spread |",
             "|---|---|---|---|---|---|---|---|"]
    for row in rows:
        unit = Unit.of("m" if is_cartesian(row.channel) else "rad")
        scale = unit.scale
        lines.append(f"| {row.scenario.replace('_', ' ')} | {row.label} | {unit.label} | "
                     f"{row.tidy * scale:.3f} | {row.human * scale:.3f} | "
                     f"{row.paper * scale:.3f} | {row.ratio:.2f} | {row.spread * scale:.3f} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fit", action="store_true", help="fit the spreads and print them")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    if args.fit:
        fitted = calibrate(args.seed)
        for scenario, row in fitted.items():
            print(f"{scenario}: " + ", ".join(f'"{c}": {v:.4g}' for c, v in row.items()))
    print("\n".join(markdown_table(calibration_rows(args.seed))))


if __name__ == "__main__":
    main()
