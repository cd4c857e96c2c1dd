"""`teleoplog results`: docs/results.md, the evaluation of the sample datasets next to the
paper's Tables S1 and S2.

One call trains a model on each sample dataset's training split (Multiple Tasks, Obstacles,
Goals), evaluates it on the test split (:func:`teleoplog.analysis.evaluation.run_evaluation`:
Tables S1, S2, Fig. S7/S8 with the LSTM in the paper's setting on Multiple Tasks, and the
delay sweep), and writes the Markdown page with the figures beside it. The hand-written
discussion between the ``<!-- discussion -->`` markers of an existing page is kept.
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplog import __version__
from teleoplog.analysis.evaluation import EvalConfig, EvalReport, run_evaluation
from teleoplog.analysis.feedback import parse_sweep
from teleoplog.analysis.lstm import LSTMConfig
from teleoplog.analysis.paper_tables import PAPER_CHANNELS, PAPER_TABLE_S1, PAPER_TABLE_S2
from teleoplog.analysis.render import write_report
from teleoplog.analysis.render.cells import replays_line
from teleoplog.analysis.render.markdown import markdown_sweep, render_markdown
from teleoplog.analysis.tables import TABLE_S1_LABELS, TABLE_S1_PORTIONS
from teleoplog.data.demo_logs import load_demonstration, load_demonstrations
from teleoplog.data.shared import (
    XSENS_RECORDINGS,
    has_xsens_recordings,
    missing_reason,
    shared_path,
)
from teleoplog.data.tasks import BOTTLE_REACHING, BOX_HANDLING, DATASETS
from teleoplog.errors import TeleoplogError
from teleoplog.files.atomic import write_bytes_atomically, write_text_atomically
from teleoplog.net.config import parse_delay_model
from teleoplog.net.delay import PAPER_JITTER_RATIO, ConstantDelay, NormalDelay, PaperDelay
from teleoplog.promp.training import TrainConfig, train_model
from teleoplog.replay.config import ReplayConfig
from teleoplog.timebase import NS_PER_S

if TYPE_CHECKING:
    from teleoplog.analysis.real_motion import LeaveOneOut

DATASET_TITLES = {"multiple-tasks": "Multiple Tasks", "obstacles": "Obstacles",
                  "goals": "Goals"}
DISCUSSION_START = "<!-- discussion -->"
DISCUSSION_END = "<!-- /discussion -->"
RESULTS_COMMAND = "teleoplog results --out docs/results.md --workers 2"
PAPER_RESULTS_COMMAND = "teleoplog results --preset paper --out docs/results-paper.md --workers 2"

@dataclass(frozen=True)
class ResultsConfig:
    """How docs/results.md is made. The defaults are the full setting (about 10 minutes
    on 2 cores); ``quick`` settings (few motions, short LSTM, small sweep) test the page."""

    sample_logs: Path
    work: Path
    workers: int = 2
    ik: bool = True
    lstm: LSTMConfig = field(default_factory=LSTMConfig)
    sweep_s: tuple[float, ...] = field(default_factory=lambda: parse_sweep("0.2:4.0:0.2"))
    sweep_limit: int | None = 18
    limit: int | None = None
    preset: str = "default"
    """The options' preset ("paper": S1 and S17-S29 as printed,
    :mod:`teleoplog.predict.presets`)."""
    real_motion: bool = True
    """Add the section on the shared Xsens recordings (:func:`real_motion_section`)."""
    recordings: Path | None = None
    """The Xsens recordings (None: ``shared_path(XSENS_RECORDINGS)``)."""

    @classmethod
    def quick(cls, sample_logs: Path, work: Path, workers: int = 2,
              preset: str = "default", real_motion: bool = False) -> ResultsConfig:
        return cls(sample_logs, work, workers, ik=False, lstm=LSTMConfig(epochs=2, n_seeds=1),
                   sweep_s=(0.5, 1.5), sweep_limit=2, limit=9, preset=preset,
                   real_motion=real_motion)

    @property
    def replay(self) -> ReplayConfig:
        """The replays' configuration (the preset's options, the IK on or off)."""
        return ReplayConfig.preset(self.preset, ik=self.ik)


def source_commit(path: Path) -> str:
    """The git commit of the source tree (with ``+changes`` if it differs), or unknown."""
    try:
        commit = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=path,
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no",
                                "--", "teleoplog", "cli"], cwd=path, capture_output=True,
                               text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+changes" if dirty else "")


def _evaluate(dataset: str, config: ResultsConfig, on_stage, tick) -> EvalReport:
    folder = config.work / dataset
    folder.mkdir(parents=True, exist_ok=True)
    logs = config.sample_logs / dataset
    model = folder / "model.npz"
    train_model(load_demonstrations([logs / "train"]), TrainConfig()).save(model)
    main = dataset == "multiple-tasks"
    eval_config = EvalConfig(
        replay=config.replay, workers=config.workers, limit=config.limit,
        lstm=config.lstm if main else None,
        sweep_s=config.sweep_s if main else (), sweep_limit=config.sweep_limit)
    if on_stage:
        on_stage(f"== dataset {DATASET_TITLES[dataset]}", 0)
    report = run_evaluation([logs / "test"], model, eval_config, out_dir=folder,
                            train_paths=[logs / "train"], on_stage=on_stage, tick=tick)
    write_report(report, folder)
    return report


def _onset_threshold(report: EvalReport) -> str:
    """The onset speed of the report's model, or a description if the model is gone."""
    from teleoplog.promp.model import ProMPModel

    try:
        model = ProMPModel.load(Path(report.config["model"]["path"]))
    except (TeleoplogError, KeyError, TypeError):
        return "the model's threshold"
    return f"{model.segmentation.speed_threshold:g} m/s"


def _segmentation_line(report: EvalReport) -> str:
    """How much of each generated motion the onset detector finds (an honest caveat)."""
    detected, generated, late = [], [], []
    for motion in report.motions:
        info = load_demonstration(motion.source).metadata
        if "motion_duration_s" not in info or "onset_s" not in info:
            continue
        detected.append(motion.duration_s)
        generated.append(float(info["motion_duration_s"]))
        start = (motion.stamps_ns[motion.onset] - motion.stamps_ns[0]) / 1e9
        late.append(start - float(info["onset_s"]))
    if not detected:
        return ""
    return (f"the onset detector (end-effector speed > {_onset_threshold(report)}) finds "
            f"motions of "
            f"{np.mean(detected):.1f} s on average where the generator made "
            f"{np.mean(generated):.1f} s, starting {np.mean(late):.2f} s after the "
            f"generated onset")


def _fmt(stats: dict[str, Any] | None, unit: str) -> str:
    if not stats or stats.get("mean") is None:
        return "-"
    scale, digits = (100.0, 2) if unit == "m" else (1.0, 3)
    return f"{stats['mean'] * scale:.{digits}f}±{stats['std'] * scale:.{digits}f}"


def _paper(cell: tuple[float, float], unit: str) -> str:
    digits = 2 if unit == "m" else 3
    return f"{cell[0]:.{digits}f}±{cell[1]:.{digits}f}"


def _side_by_side_s1(report: EvalReport, scenario: str) -> str:
    table = report.table_s1.get(scenario)
    if not table:
        return "(no motion of this scenario)"
    portions = list(TABLE_S1_PORTIONS)
    head = " | ".join(f"{TABLE_S1_LABELS[p]} ours | paper" for p in portions)
    lines = [f"| channel | unit | {head} |", "|---|---|" + "---|---|" * len(portions)]
    for channel, label in PAPER_CHANNELS:
        row = table[channel]
        unit = "cm" if row["unit"] == "m" else "rad"
        paper = PAPER_TABLE_S1[scenario][channel]
        cells = [f"{_fmt(row.get(p), row['unit'])} | {_paper(paper[i], row['unit'])}"
                 for i, p in enumerate(portions)]
        lines.append(f"| {label} | {unit} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _side_by_side_s2(report: EvalReport, scenario: str) -> str:
    table = report.table_s2.get(scenario)
    if not table:
        return "(no motion of this scenario)"
    lines = ["| channel | unit | compensation ours | paper | no compensation ours | paper | "
             "ratio ours | paper |", "|---|---|---|---|---|---|---|---|"]
    for channel, label in PAPER_CHANNELS:
        row = table[channel]
        unit = "cm" if row["unit"] == "m" else "rad"
        (pc, ps), (nc, ns) = PAPER_TABLE_S2[scenario][channel]
        ratio = row.get("ratio")
        ratio_text = f"{ratio:.2f}" if ratio is not None and np.isfinite(ratio) else "-"
        lines.append(f"| {label} | {unit} | {_fmt(row['compensation'], row['unit'])} | "
                     f"{_paper((pc, ps), row['unit'])} | "
                     f"{_fmt(row['no_compensation'], row['unit'])} | "
                     f"{_paper((nc, ns), row['unit'])} | {ratio_text} | {pc / nc:.2f} |")
    return "\n".join(lines)


def _hands_summary(report: EvalReport) -> str:
    """Obstacles / Goals: the right hand's Table S1 and S2 in one small table."""
    group = next(iter(report.table_s1), None)
    if group is None:
        return ""
    s1, s2 = report.table_s1[group], report.table_s2.get(group, {})
    lines = ["| channel | S1 no obs | S1 recognition | S1 1/4 | S1 1/2 | S2 compensation | "
             "S2 no compensation |", "|---|---|---|---|---|---|---|"]
    for channel in ("r_hand_x", "r_hand_y", "r_hand_z", "r_elbow", "torso_pitch"):
        row = s1[channel]
        cells = [_fmt(row.get(p), row["unit"]) for p in TABLE_S1_PORTIONS]
        if channel in s2:
            cells += [_fmt(s2[channel]["compensation"], row["unit"]),
                      _fmt(s2[channel]["no_compensation"], row["unit"])]
        else:
            cells += ["-", "-"]
        unit = "cm" if row["unit"] == "m" else "rad"
        lines.append(f"| {channel} ({unit}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _ahead_line(report: EvalReport) -> list[str]:
    lines = []
    for horizon, cell in report.ahead.get("all", next(iter(report.ahead.values()), {})).get(
            "hands", {}).items():
        medians = ", ".join(f"{m} {s['median'] * 100:.2f} cm" for m, s in cell["methods"].items()
                            if s["median"] is not None)
        tests = "; ".join(f"{t['a']} vs {t['b']}: p = {t['p_value']:.1e}"
                          for t in cell["mann_whitney"] if t["p_value"] is not None)
        paired = "; ".join(f"{t['a']} vs {t['b']}: p = {t['p_value']:.1e}"
                           for t in cell.get("wilcoxon", []) if t["p_value"] is not None)
        lines.append(f"- {horizon} ahead, all hand coordinates pooled: medians {medians}. "
                     f"Mann-Whitney (two-sided, the paper's; samples as independent): {tests}."
                     + (f" Wilcoxon signed-rank (two-sided, paired by trajectory, LSTM seeds "
                        f"averaged): {paired}." if paired else ""))
    return lines


def _copy_figures(report: EvalReport, images: Path, prefix: str) -> dict[str, str]:
    images.mkdir(parents=True, exist_ok=True)
    copied = {}
    for figure in report.figures:
        source = Path(figure)
        target = images / f"{prefix}_{source.name}"
        write_bytes_atomically(target, source.read_bytes())  # never through a link
        copied[source.stem] = target.name
    return copied


def _kept_discussion(doc: Path) -> str:
    if doc.is_file():
        text = doc.read_text()
        if DISCUSSION_START in text and DISCUSSION_END in text:
            return text[text.index(DISCUSSION_START):text.index(DISCUSSION_END)
                        + len(DISCUSSION_END)]
    return (f"{DISCUSSION_START}\n(The discussion is written by hand after generating; "
            f"regenerating keeps it.)\n{DISCUSSION_END}")


def _ms(ns: float) -> str:
    return f"{ns / 1e6:.4g} ms"


def delay_law(replay: Mapping[str, Any]) -> str:
    """The forward delay of a replay configuration record, stated from its model."""
    if replay.get("delays_from"):
        return f"the delays recorded in `{replay['delays_from']}`"
    model = parse_delay_model(replay["forward_delay"])
    if isinstance(model, PaperDelay):
        return f"tau_f = {_ms(model.tau_fd_ns)} + N(0, {_ms(model.std_ns)}), S6"
    if isinstance(model, NormalDelay):
        return f"tau_f = {_ms(model.mean_ns)} + N(0, {_ms(model.std_ns)})"
    if isinstance(model, ConstantDelay):
        return f"tau_f = {_ms(model.delay_ns)}, constant"
    return f"`{model.to_spec()}`"


def mean_round_trip_s(replay: Mapping[str, Any]) -> float | None:
    """The forward delay's nominal value plus the backward delay (s); None when the
    forward delays are recorded ones."""
    if replay.get("delays_from"):
        return None
    forward = parse_delay_model(replay["forward_delay"]).nominal_ns / NS_PER_S
    return forward + float(replay["backward_delay_s"])


def sweep_law() -> str:
    """The delays of the sweep at a round trip R, as :func:`feedback.sweep_config` sets them."""
    ratio = Fraction(PAPER_JITTER_RATIO).limit_denominator(1000)
    return f"forward R/2 + N(0, {ratio} R/2), backward R/2"


@dataclass(frozen=True)
class ResultsPage:
    """What the page is made from: each section renders from it (:data:`SECTIONS`)."""

    reports: dict[str, EvalReport]
    figures: dict[str, str]
    commit: str
    config: ResultsConfig
    discussion: str
    real_motion: tuple[str, ...] = ()
    """The lines of the real-motion section (empty: not made)."""

    @property
    def main(self) -> EvalReport:
        """The Multiple Tasks report (the paper's tables)."""
        return self.reports["multiple-tasks"]

    @property
    def replay(self) -> dict[str, Any]:
        """The main report's replay configuration (as recorded in it)."""
        return self.main.config["eval"]["replay"]


def _results_command(config: ResultsConfig) -> str:
    """The command that regenerates the page of ``config``'s preset."""
    return PAPER_RESULTS_COMMAND if config.preset == "paper" else RESULTS_COMMAND


def _header(page: ResultsPage) -> list[str]:
    return [
        "# Results on the sample datasets",
        "",
        f"Generated by `{_results_command(page.config)}` at commit `{page.commit}` "
        f"(teleoplog {__version__}); the tables, figures and JSON reports come from that one "
        "command (the work folder "
        f"`results_work{'' if page.config.preset == 'default' else '_' + page.config.preset}/`"
        " keeps the models, replays and `report.json` of each dataset). "
        "Everything is deterministic: the same commit gives the same numbers.",
        "",
        "The data are the project's synthetic sample logs (`sample_logs/`, shaped like the "
        "paper's datasets, Appendix II), not the paper's recorded human motions, so the "
        "numbers are comparable in kind, not in value. Paper numbers are copied from the "
        "supplementary material (Tables S1, S2).",
        "",
    ] + (["The section \"Real motion\" is the exception: real recordings of a person.", ""]
         if page.real_motion else [])


def _setting(page: ResultsPage) -> list[str]:
    lines = ["## Setting", ""]
    for dataset, report in page.reports.items():
        counts = ", ".join(f"{task} {n}" for task, n in
                           sorted(report.to_json()["motions"]["by_task"].items()))
        line = f"- {DATASET_TITLES[dataset]}: {len(report.motions)} test motions ({counts})"
        caveat = _segmentation_line(report)
        lines.append(line + (f"; {caveat}." if caveat else "."))
    replay, lstm, sweep = page.replay, page.config.lstm, page.config.sweep_s
    ik = "on" if replay["ik"] else "off"
    lines += [
        f"- Table S2 replays: forward delay `{replay['forward_delay']}` ({delay_law(replay)}), "
        f"backward delay {replay['backward_delay_s']} s, whole-body IK {ik}, seed "
        f"{replay['seed']}; "
        + ("the paper preset (`--preset paper`: S1 and S17-S29 as printed, the table of "
           "deviations in docs/architecture.md)" if page.config.preset == "paper"
           else "predictor defaults (`PredictorConfig`)")
        + ", model trained with `TrainConfig` defaults on the training split.",
        f"- LSTM (Multiple Tasks only, as the paper): {lstm.n_seeds} seeds, {lstm.epochs} "
        f"epochs, batches of {lstm.batch_size}, {lstm.hidden} hidden units, "
        f"{lstm.rate_hz:g} Hz, relative inputs ({'on' if lstm.relative else 'off'})"
        + ("".join(f"; **{note}**" for note in page.main.notes if note.startswith("LSTM"))
           or "") + ".",
        f"- Delay sweep: round trips {sweep[0]:g} to {sweep[-1]:g} s ({len(sweep)} points) on "
        f"{page.main.sweep[0]['n_motions'] if page.main.sweep else 0} Multiple Tasks "
        f"motions, whole-body IK {ik}." if sweep else "- No sweep.",
        "",
    ]
    return lines


def _calibration_section(page: ResultsPage) -> list[str]:
    """The sample logs' spread against the paper's operators (issue 20, point 1)."""
    from teleoplog.analysis.calibration import BAND, TARGET_RATIO, calibration_rows, markdown_table

    rows = calibration_rows(seed=0)
    inside = sum(BAND[0] <= r.ratio <= BAND[1] for r in rows)
    kept = ", ".join(f"{scenario.replace('_', ' ')} {channel.replace('_', ' ')} at "
                     f"{ratio:g}x" for (scenario, channel), ratio in TARGET_RATIO.items())
    return [
        "## The sample logs: as varied as the paper's operators", "",
        "Table S1's `no obs` column is the spread of the test motions around their task's "
        "mean. The generator's own variation (`record synth --variability tidy`, the sample "
        "logs before issue 20) gave 3-15x less than the paper's operators; the default "
        "`human` variability adds a per-repetition goal and excursion deviation per channel "
        "(`teleoplog/data/variability.py`), fitted by `python -m "
        "teleoplog.analysis.calibration --fit` so that the ratio to the paper is 1 "
        f"({inside} of {len(rows)} channels inside {BAND[0]:g}-{BAND[1]:g}x; {kept}: beyond "
        "it the simulated iCub falls, `TARGET_RATIO` in `teleoplog/analysis/calibration.py`)."
        " Seed 0, Dataset Multiple Tasks, computed as Table S1 below; `spread` is the fitted "
        "std (cm or rad). The paper gives no figure for the left arm: it mirrors the right "
        "in box handling and holds still in bottle reaching.", "",
        *markdown_table(rows), "",
        "Before the calibration (the tidy generator, docs/results.md at commit 1435c08), "
        "Table S2's hands ratio was 0.20-0.29 by default (the paper's 0.26-0.35); the "
        "tables below are on the calibrated logs.", "",
    ]


def _table_s1_section(page: ResultsPage) -> list[str]:
    main = page.main
    window_s = main.config["predictor"]["recognition_window_ns"] / NS_PER_S
    lines = [
        "## Table S1: prediction error after observing part of the motion (Multiple Tasks)",
        "",
        "RMS of the prediction against the rest of the motion, mean ± std over test motions "
        "(cm or rad). `no obs`: the right task's mean; then the recognised task's ProMP "
        f"conditioned on the recognition window ({window_s:g} s, `recognition`; the paper's "
        "\"about 1 s\"), on the first quarter and on the first half of the motion.",
        "",
    ]
    for scenario, title in SCENARIOS:
        accuracy = main.recognition.get(scenario, {})
        recognised = ", ".join(f"{TABLE_S1_LABELS[p]} {a['correct']}/{a['n']}"
                               for p, a in accuracy.items())
        lines += [f"### {title}", "", _side_by_side_s1(main, scenario), "",
                  f"Task recognised correctly (ours): {recognised}.", ""]
    return lines


def _table_s2_section(page: ResultsPage) -> list[str]:
    round_trip = mean_round_trip_s(page.replay)
    delays = (f"mean round trip {round_trip:g} s" if round_trip is not None
              else delay_law(page.replay))
    lines = ["## Table S2: feedback error with and without compensation (Multiple Tasks)",
             "", "RMS against the non-delayed trajectory of what the operator sees, mean ± "
             f"std over test motions, {delays}. Ratio: compensated / delayed. "
             "With the whole-body IK the non-delayed trajectory is the robot's own motion "
             "without delay (`/robot/undelayed`): what the IK cannot follow even then is "
             "not counted as delay error (`docs/predictor.md` compares both).",
             ""]
    for scenario, title in SCENARIOS:
        lines += [f"### {title}", "", _side_by_side_s2(page.main, scenario), "",
                  replays_line(page.main.replays.get(scenario, {})) + ".", ""]
    return lines


def _ahead_section(page: ResultsPage) -> list[str]:
    lines = ["## Fig. S7/S8: the point predicted 1 s and 2 s ahead (Multiple Tasks)", "",
             "S30 error (mean absolute error over the trajectory) per hand coordinate and "
             "test motion; the LSTM's seeds count as separate samples, as in the paper.", ""]
    for key in ("ahead_1s", "ahead_2s"):
        if key in page.figures:
            lines += [f"![{key}](images/results/{page.figures[key]})", ""]
    return lines + _ahead_line(page.main) + [""]


def _sweep_section(page: ResultsPage) -> list[str]:
    if not page.main.sweep:
        return []
    lines = ["## Delay sweep (Multiple Tasks)", "",
             f"Feedback RMS against the mean round-trip delay R ({sweep_law()}), hands "
             "(mean over the six coordinates) and postures.", ""]
    if "sweep" in page.figures:
        lines += [f"![sweep](images/results/{page.figures['sweep']})", ""]
    return lines + [markdown_sweep(page.main.sweep), ""]


def _other_datasets(page: ResultsPage) -> list[str]:
    lines = []
    for dataset in ("obstacles", "goals"):
        if dataset not in page.reports:
            continue
        report = page.reports[dataset]
        lines += [f"## {DATASET_TITLES[dataset]}: following the operator's own way", "",
                  "Tables S1 and S2 on a few channels (the paper shows these datasets in "
                  "Fig. S3/S4 only): the error after half of the motion against following "
                  "the learned mean (`no obs`).", "", _hands_summary(report), ""]
        lines += _ahead_line(report) + [""]
    return lines


def _real_motion(page: ResultsPage) -> list[str]:
    return list(page.real_motion)


def _discussion_and_appendix(page: ResultsPage) -> list[str]:
    lines = ["## Discussion", "", page.discussion, "",
             "## Appendix: the full reports", "",
             "Every channel, every group, as `teleoplog eval --markdown` prints them.", ""]
    for dataset, report in page.reports.items():
        body = render_markdown(report).replace("### ", "#### ")
        body = "\n".join(line for line in body.splitlines() if not line.startswith("- figure"))
        lines += [f"### {DATASET_TITLES[dataset]}", "", body, ""]
    return lines


SCENARIOS = ((BOX_HANDLING, "Box handling"), (BOTTLE_REACHING, "Bottle reaching"))
"""The paper's two Multiple Tasks scenarios, in its order, with their titles."""

SECTIONS: tuple[Callable[[ResultsPage], list[str]], ...] = (
    _header, _setting, _calibration_section, _table_s1_section, _table_s2_section,
    _ahead_section, _sweep_section, _other_datasets, _real_motion, _discussion_and_appendix,
)
"""The page's sections in order: a new section is a function of the page added here."""


def render_results(reports: dict[str, EvalReport], figures: dict[str, str], commit: str,
                   config: ResultsConfig, discussion: str,
                   real_motion: list[str] | None = None) -> str:
    """The Markdown page: every section of :data:`SECTIONS`, in order."""
    page = ResultsPage(reports, figures, commit, config, discussion, tuple(real_motion or ()))
    lines = [line for section in SECTIONS for line in section(page)]
    return "\n".join(lines).rstrip() + "\n"


def generate_results(doc: Path, config: ResultsConfig,
                     on_stage: Callable[[str, int], None] | None = None,
                     tick: Callable[[], None] | None = None) -> Path:
    """Evaluate the three sample datasets and write the page ``doc`` (and its images)."""
    doc = Path(doc)
    reports = {}
    for dataset in DATASETS:
        reports[dataset] = _evaluate(dataset, config, on_stage, tick)
    figures = _copy_figures(reports["multiple-tasks"], doc.parent / "images" / "results",
                            "mt" if config.preset == "default" else f"mt-{config.preset}")
    real_motion = None
    if config.real_motion:
        if on_stage:
            on_stage("== real motion (the shared Xsens recordings)", 0)
        real_motion = real_motion_section(config.recordings or shared_path(XSENS_RECORDINGS),
                                          config.work / "real_motion")
    commit = source_commit(Path(__file__).resolve().parents[2])
    text = render_results(reports, figures, commit, config, _kept_discussion(doc),
                          real_motion)
    write_text_atomically(doc, text)
    return doc


REAL_MOTION_TITLE = "## Real motion: the shared Xsens recordings"


def _shown(folder: Path) -> Path:
    """The recordings folder as the page may show it: no path of this machine."""
    return Path(XSENS_RECORDINGS) if folder == shared_path(XSENS_RECORDINGS) else Path(folder.name)


def _cm(value: float) -> str:
    return f"{value * 100:.2f}"


def _mm(value: float) -> str:
    return f"{value * 1000:.2f}"


def _s2_table(rows: list) -> list[str]:
    """Table S2 with the oracle, per recording and hand coordinate (mm), and a summary."""
    lines = ["| recording | channel | ProMP | delayed | oracle | delayed - ProMP | "
             "delayed - oracle | captured |", "|---|---|---|---|---|---|---|---|"]
    for row in rows:
        share = row.share
        lines.append(f"| {row.recording} | {row.channel} | {_mm(row.promp)} | "
                     f"{_mm(row.delayed)} | {_mm(row.oracle)} | {_mm(row.delayed - row.promp)} | "
                     f"{_mm(row.attainable)} | {'-' if share is None else f'{share:.2f}'} |")
    gained = sum(r.delayed - r.promp for r in rows)
    attainable = sum(r.attainable for r in rows)
    worse = sum(1 for r in rows if r.promp > r.delayed)
    oracle_worse = sum(1 for r in rows if r.oracle > r.delayed)
    total = (f" ({gained / attainable:.0%} of it)" if attainable > 0 else "")
    return lines + ["", f"Summed over the {len(rows)} rows, the ProMP reduces the feedback RMS "
                    f"by {gained * 1000:.2f} mm and the oracle by {attainable * 1000:.2f} mm"
                    f"{total}; the ProMP is worse than delayed on {worse} rows, the oracle on "
                    f"{oracle_worse}. `captured` is (delayed - ProMP) / (delayed - oracle), "
                    "left out (-) where the oracle gains less than 0.1 mm."]


def real_motion_section(recordings: Path, work: Path,
                        prepared: LeaveOneOut | None = None) -> list[str]:
    """The page's section on the shared Xsens recordings, leave-one-out: Table S1, the
    forecasts 1 s and 2 s ahead, Table S2 with the oracle bound, the falls. One line
    saying why when the recordings are absent. ``work`` keeps the logs and models
    (``prepared``: the leave-one-out of ``recordings`` already made, e.g. by a test)."""
    from itertools import pairwise

    from teleoplog.analysis.real_motion import (
        HOLD_S,
        ahead_medians,
        falls,
        prepare_leave_one_out,
        table_s1,
        table_s2,
    )
    from teleoplog.channels import HAND_CHANNELS
    from teleoplog.predict.interface import PredictorConfig
    from teleoplog.replay.config import DEFAULT_REFERENCE_LOWPASS_S

    recordings = Path(recordings)
    if not has_xsens_recordings(recordings):
        return [f"Real motion (the shared Xsens recordings): skipped, "
                f"{missing_reason(_shown(recordings))}.", ""]
    loo = prepared or prepare_leave_one_out(recordings, work)
    n = len(loo.references)
    replay = ReplayConfig().to_dict()
    window_s = PredictorConfig().recognition_window_ns / NS_PER_S
    lines = [REAL_MOTION_TITLE, "",
             f"The {n} \"put aside box\" recordings of one person (Xsens MVN, "
             f"`../shared/{XSENS_RECORDINGS}`, not in the repository; `putaside/k` is "
             f"`p{{k+1}}.csv`), imported at 100 Hz and retargeted to the iCub (S2); each is "
             f"predicted by a model trained on the other {n - 1} (leave-one-out). Replays: "
             f"the paper's delays ({delay_law(replay)}, backward {replay['backward_delay_s']:g} "
             f"s), seed {replay['seed']}, predictor defaults.", ""]
    s1 = table_s1(loo)
    portions = [p for p in TABLE_S1_PORTIONS if p in s1]
    lines += ["### Table S1, leave-one-out (cm)", "",
              "RMS of the prediction against the rest of the motion, mean over the held-out "
              f"recordings; `recognition` observes {window_s:g} s after the onset.", "",
              "| channel | " + " | ".join(TABLE_S1_LABELS[p] for p in portions) + " |",
              "|---|" + "---|" * len(portions)]
    for i, channel in enumerate(HAND_CHANNELS):
        lines.append(f"| {channel} | " + " | ".join(_cm(s1[p][i]) for p in portions) + " |")
    decreasing = sum(1 for i in range(len(HAND_CHANNELS))
                     if all(s1[a][i] > s1[b][i] for a, b in pairwise(portions)))
    lines += ["", f"The error decreases at every step on {decreasing} of "
              f"{len(HAND_CHANNELS)} hand coordinates; after half of the motion it is below "
              f"the no-observation error on "
              f"{int(np.sum(s1['half'] < s1['no_obs']))} of {len(HAND_CHANNELS)}.", ""]
    ahead = ahead_medians(loo)
    lines += ["### Forecasts 1 s and 2 s ahead (hands, cm)", "",
              "S30 error of the point predicted ahead, median over the held-out recordings' "
              "hand coordinates (pooled).", "",
              "| ahead | ProMP | delayed | ProMP / delayed |", "|---|---|---|---|"]
    for key, methods in ahead.items():
        lines.append(f"| {key[:-1]} s | {_cm(methods['promp'])} | {_cm(methods['delayed'])} | "
                     f"{methods['promp'] / methods['delayed']:.2f} |")
    lines += ["", "The ProMP's median is "
              + "; ".join(f"{m['promp'] / m['delayed']:.0%} of the delayed one's "
                          f"{k[:-1]} s ahead"
                          for k, m in ahead.items()) + ".", ""]
    lines += ["### Table S2 with the oracle bound (mm)", "",
              "Feedback RMS against the non-delayed trajectory per recording and hand "
              "coordinate, kinematic robot side. The oracle is a perfect predictor from the "
              "first moment the design allows (`teleoplog.predict.oracle`): the delayed "
              f"signal until an observation sent {window_s:g} s after the onset has arrived, "
              "then the operator's true value tau_b ahead, blended in as the ProMP is "
              "(S27, S28).", ""]
    for held in (False, True):
        title = (f"With the final pose held {HOLD_S:g} s longer" if held
                 else "The recordings as they are")
        lines += [f"#### {title}", "", *_s2_table(table_s2(loo, held)), ""]
    default, paper = falls(loo), falls(loo, reference_lowpass_s=0.0)
    replays = 2 * n
    lines += ["### Falls (simulated robot side)", "",
              f"ProMP and delayed on the {n} recordings ({replays} replays), MuJoCo robot "
              "side.", "",
              "| reference low-pass | falls | where |", "|---|---|---|",
              f"| {DEFAULT_REFERENCE_LOWPASS_S:g} s (default) | {len(default)} of {replays} | "
              f"{', '.join(default) or '-'} |",
              f"| 0 (the paper's) | {len(paper)} of {replays} | {', '.join(paper) or '-'} |",
              "", f"With the default options the robot falls on {len(default)} of {replays} "
              f"replays; without the reference low-pass on {len(paper)}.", ""]
    return lines
