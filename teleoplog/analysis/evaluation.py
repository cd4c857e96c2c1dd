"""`teleoplog eval`: the paper's figures of merit on a test set (Tables S1, S2, Fig. S7/S8).

:func:`run_evaluation` loads the test motions, then computes

- ``table_s1``: the prediction error after observing portions of each motion
  (:mod:`teleoplog.analysis.portions`);
- ``table_s2``: the feedback error with and without compensation under delay
  (:mod:`teleoplog.analysis.feedback`, replays in parallel);
- ``ahead``: the error of the point predicted 1 s and 2 s ahead by the ProMP, the LSTM,
  constant velocity and the delayed trajectory, with Mann-Whitney U tests
  (:mod:`teleoplog.analysis.ahead`, :mod:`teleoplog.analysis.lstm`);
- optionally ``sweep``: the feedback error against the round-trip delay.

Every table maps group (scenario by default) -> channel -> statistics; the
:class:`EvalReport` renders them as JSON, text, Markdown or CSV, and figures go to PNG files.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog import __version__, strict_json
from teleoplog.analysis.ahead import (
    METHOD_LABELS,
    AheadConfig,
    AheadErrors,
    ahead_errors,
    ahead_table,
    horizon_key,
)
from teleoplog.analysis.feedback import (
    grouped_table_s2,
    motion_groups,
    replay_modes,
    run_feedback_replays,
    run_sweep,
)
from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.lstm import LSTM_MISSING, LSTMConfig, torch_available, trained_lstm
from teleoplog.analysis.motions import ALL, GROUPINGS, EvalMotion, load_test_motions
from teleoplog.analysis.plots import (
    MATPLOTLIB_MISSING,
    ahead_boxplot,
    plotting_available,
    sweep_plot,
)
from teleoplog.analysis.portions import portion_errors
from teleoplog.analysis.tables import (
    TABLE_S1_LABELS,
    TABLE_S1_PORTIONS,
    format_table_s1,
    format_table_s2,
    markdown_table_s1,
    markdown_table_s2,
    table_s1,
)
from teleoplog.atomic import write_text_atomically
from teleoplog.errors import ConfigError
from teleoplog.predictors import PredictorConfig
from teleoplog.promp.model import ProMPModel
from teleoplog.provenance import file_sha256
from teleoplog.replay.config import ReplayConfig

PARTS = ("s1", "s2", "ahead")
Stage = Callable[[str, int], None]
Tick = Callable[[], None]


@dataclass(frozen=True)
class EvalConfig:
    """What `teleoplog eval` computes and how.

    ``replay``: the network and robot of the Table S2 replays (default: the paper's
    delays, ReplayConfig's defaults); its ``predictor_options`` also configure the
    forecasts of Table S1 and Fig. S7/S8. ``grouping``: rows by "scenario" (bottle
    reaching / box handling, as the paper), "task" or "none". ``limit``: at most that
    many test motions (taken in turn from each task). ``lstm``: None skips the LSTM.
    ``sweep_s``: round trips of the delay sweep (empty: no sweep), on at most
    ``sweep_limit`` motions (default: ``limit``).
    """

    replay: ReplayConfig = field(default_factory=ReplayConfig)
    grouping: str = "scenario"
    limit: int | None = None
    workers: int = 1
    parts: tuple[str, ...] = PARTS
    ahead: AheadConfig = field(default_factory=AheadConfig)
    lstm: LSTMConfig | None = field(default_factory=LSTMConfig)
    sweep_s: tuple[float, ...] = ()
    sweep_limit: int | None = None

    def __post_init__(self) -> None:
        if self.grouping not in GROUPINGS:
            raise ConfigError(f"unknown grouping {self.grouping!r} "
                              f"(choose from {', '.join(GROUPINGS)})")
        unknown = [p for p in self.parts if p not in PARTS]
        if unknown:
            raise ConfigError(f"unknown part {unknown[0]!r} (choose from {', '.join(PARTS)})")
        if self.workers < 1:
            raise ConfigError(f"--workers must be at least 1 (got {self.workers})")

    @property
    def predictor(self) -> PredictorConfig:
        return PredictorConfig(**self.replay.predictor_options)

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["parts"] = list(self.parts)
        data["sweep_s"] = list(self.sweep_s)
        return data


@dataclass
class EvalReport:
    """Everything `teleoplog eval` found (see the module docstring)."""

    config: dict[str, Any]
    motions: list[EvalMotion]
    table_s1: dict[str, Any] = field(default_factory=dict)
    recognition: dict[str, Any] = field(default_factory=dict)
    table_s2: dict[str, Any] = field(default_factory=dict)
    replays: dict[str, Any] = field(default_factory=dict)
    ahead: dict[str, Any] = field(default_factory=dict)
    sweep: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    figures: list[str] = field(default_factory=list)
    ahead_errors: list[AheadErrors] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready form: tables map group -> channel -> statistics."""
        counts: dict[str, int] = {}
        for motion in self.motions:
            counts[motion.task] = counts.get(motion.task, 0) + 1
        return _finite({"table_s1": self.table_s1, "table_s2": self.table_s2, "ahead": self.ahead,
                "config": self.config, "recognition": self.recognition, "replays": self.replays,
                "sweep": self.sweep,
                "motions": {"n": len(self.motions), "by_task": counts,
                            "sources": [str(m.source) for m in self.motions]},
                "notes": self.notes, "figures": self.figures})

    # ------------------------------------------------------------------ text
    def format_text(self) -> str:
        """Plain-text tables (Cartesian channels in cm, postures in rad)."""
        out = []
        for group, table in self.table_s1.items():
            out.append(format_table_s1(table, f"Table S1 ({group}): prediction RMS after "
                                              f"observing part of the motion"))
            out.append(_recognition_line(self.recognition.get(group, {})))
            out.append("")
        for group, table in self.table_s2.items():
            out.append(format_table_s2(table, f"Table S2 ({group}): feedback RMS against the "
                                              f"non-delayed motion, {self._delay_label()}"))
            out.append(replays_line(self.replays.get(group, {})))
            out.append("")
        for group, rows in self.ahead.items():
            out.append(_format_ahead(group, rows))
            out.append("")
        if self.sweep:
            out.append(_format_sweep(self.sweep))
            out.append("")
        out.extend(f"note: {n}" for n in self.notes)
        out.extend(f"figure: {f}" for f in self.figures)
        return "\n".join(out).rstrip() + "\n"

    def format_markdown(self) -> str:
        """The same tables in Markdown."""
        out = []
        for group, table in self.table_s1.items():
            out += [f"### Table S1 ({group})", "", markdown_table_s1(table), "",
                    _recognition_line(self.recognition.get(group, {})), ""]
        for group, table in self.table_s2.items():
            out += [f"### Table S2 ({group}), {self._delay_label()}", "",
                    markdown_table_s2(table), "", replays_line(self.replays.get(group, {})),
                    ""]
        for group, rows in self.ahead.items():
            out += [f"### Prediction ahead, Fig. S7/S8 ({group})", "", _markdown_ahead(rows),
                    ""]
        if self.sweep:
            out += ["### Delay sweep", "", markdown_sweep(self.sweep), ""]
        out += [f"- note: {n}" for n in self.notes]
        out += [f"- figure: `{f}`" for f in self.figures]
        return "\n".join(out).rstrip() + "\n"

    def format_csv(self) -> str:
        """One row per cell: table, group, channel, condition and the statistics."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        columns = ["mean", "std", "median", "q1", "q3", "n"]
        writer.writerow(["table", "group", "channel", "round_trip_s", "horizon", "condition",
                         *columns, "p_value", "unit"])

        def row(table, group, channel, round_trip, horizon, condition, stats, unit, p=None):
            writer.writerow([table, group, channel, round_trip, horizon, condition,
                             *[_csv_number(stats.get(c)) for c in columns], _csv_number(p),
                             unit])

        for group, table in self.table_s1.items():
            for channel, cells in table.items():
                for portion in TABLE_S1_PORTIONS:
                    if portion in cells:
                        row("s1", group, channel, "", "", portion, cells[portion],
                            cells["unit"])
        for group, table in self.table_s2.items():
            for channel, cells in table.items():
                for key in ("compensation", "no_compensation"):
                    row("s2", group, channel, "", "", key, cells[key], cells["unit"])
        for group, rows in self.ahead.items():
            for channel, horizons in rows.items():
                for horizon, cell in horizons.items():
                    for method, stats in cell["methods"].items():
                        row("ahead", group, channel, "", horizon, method, stats, cell["unit"])
                    for test in cell["mann_whitney"]:
                        row("ahead_test", group, channel, "", horizon,
                            f"{test['a']}|{test['b']}", {}, "", test["p_value"])
                    for test in cell.get("wilcoxon", []):
                        row("ahead_paired_test", group, channel, "", horizon,
                            f"{test['a']}|{test['b']}", {"n": test["n"]}, "",
                            test["p_value"])
        for sweep_row in self.sweep:
            for channel, cells in sweep_row["channels"].items():
                for key in ("compensation", "no_compensation"):
                    row("sweep", ALL, channel, sweep_row["round_trip_s"], "", key, cells[key],
                        cells["unit"])
        return buffer.getvalue()

    def _delay_label(self) -> str:
        replay = self.config.get("eval", {}).get("replay", {})
        forward = replay.get("delays_from") or replay.get("forward_delay")
        return f"forward delay {forward}, backward {replay.get('backward_delay_s')} s"


def _finite(value: Any) -> Any:
    """The same data with every NaN or infinity replaced by None (valid JSON)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, np.generic):
        return _finite(value.item())
    return value


def _csv_number(value: Any) -> str:
    return "" if value is None else f"{value:.6g}" if isinstance(value, float) else str(value)


def _recognition_line(accuracy: dict[str, Any]) -> str:
    if not accuracy:
        return ""
    parts = [f"{TABLE_S1_LABELS[p]} {a['correct']}/{a['n']}" for p, a in accuracy.items()]
    return "task recognised correctly: " + ", ".join(parts)


def replays_line(replays: dict[str, Any]) -> str:
    if not replays:
        return ""
    shares = ", ".join(f"{mode} {100 * share:.0f}%"
                       for mode, share in replays["mode_share"].items())
    return (f"compensated replays: ticks by predictor mode {shares}; main task right in "
            f"{replays['task_correct']}/{replays['n']}")


def _cm(stats: dict[str, Any], key: str, unit: str) -> str:
    value = stats.get(key)
    if value is None:
        return "-"
    return f"{value * 100:.2f}" if unit == "m" else f"{value:.3f}"


def _format_ahead(group: str, rows: dict[str, Any]) -> str:
    lines = []
    first = next(iter(rows.values()))
    for horizon in first:
        methods = list(first[horizon]["methods"])
        unit = first[horizon]["unit"]
        shown = "cm" if unit == "m" else "rad"
        lines.append(f"Fig. S7/S8 ({group}): S30 error of the point predicted {horizon} "
                     f"ahead, median [q1, q3] ({shown})")
        lines.append(f"{'channel':<12}" + "".join(f"{METHOD_LABELS[m]:>24}" for m in methods))
        for channel, cells in rows.items():
            cell = cells[horizon]
            texts = [f"{_cm(cell['methods'][m], 'median', cell['unit'])} "
                     f"[{_cm(cell['methods'][m], 'q1', cell['unit'])}, "
                     f"{_cm(cell['methods'][m], 'q3', cell['unit'])}]" for m in methods]
            lines.append(f"{channel:<12}" + "".join(f"{t:>24}" for t in texts))
        lines.append(_mann_whitney_line(rows, horizon))
        lines.append(_wilcoxon_line(rows, horizon))
    return "\n".join(lines)


def _mann_whitney_line(rows: dict[str, Any], horizon: str) -> str:
    """The Mann-Whitney U tests of a horizon on the pooled channels, in one line."""
    pooled = list(rows)[-1]
    return f"Mann-Whitney U ({pooled}, two-sided): " + "; ".join(
        f"{METHOD_LABELS[t['a']]} vs {METHOD_LABELS[t['b']]} p = {_p(t['p_value'])}"
        + (f" (lower: {METHOD_LABELS[t['better']]})" if t.get("better") in METHOD_LABELS
           else "")
        for t in rows[pooled][horizon]["mann_whitney"])


def _wilcoxon_line(rows: dict[str, Any], horizon: str) -> str:
    """The paired Wilcoxon signed-rank tests of a horizon on the pooled channels."""
    pooled = list(rows)[-1]
    tests = rows[pooled][horizon].get("wilcoxon")
    if not tests:
        return ""
    seeds = (", LSTM seeds averaged" if any("lstm" in (t["a"], t["b"]) for t in tests)
             else "")
    return (f"Wilcoxon signed-rank ({pooled}, two-sided, paired by trajectory and "
            f"coordinate{seeds}): " + "; ".join(
                f"{METHOD_LABELS[t['a']]} vs {METHOD_LABELS[t['b']]} p = {_p(t['p_value'])}"
                f" (n = {t['n']})"
                + (f" (lower: {METHOD_LABELS[t['better']]})" if t.get("better") in METHOD_LABELS
                   else "")
                for t in tests))


def _p(value: float | None) -> str:
    return "-" if value is None else f"{value:.2g}"


def _markdown_ahead(rows: dict[str, Any]) -> str:
    lines = []
    first = next(iter(rows.values()))
    for horizon in first:
        methods = list(first[horizon]["methods"])
        lines += [f"Point predicted {horizon} ahead: S30 error, median [q1, q3] "
                  f"({'cm' if first[horizon]['unit'] == 'm' else 'rad'})", "",
                  "| channel | " + " | ".join(METHOD_LABELS[m] for m in methods) + " |",
                  "|---|" + "---|" * len(methods)]
        for channel, cells in rows.items():
            cell = cells[horizon]
            lines.append(f"| {channel} | " + " | ".join(
                f"{_cm(cell['methods'][m], 'median', cell['unit'])} "
                f"[{_cm(cell['methods'][m], 'q1', cell['unit'])}, "
                f"{_cm(cell['methods'][m], 'q3', cell['unit'])}]" for m in methods) + " |")
        lines += ["", _mann_whitney_line(rows, horizon), "", _wilcoxon_line(rows, horizon), ""]
    return "\n".join(lines).rstrip()


def _sweep_cells(row: dict[str, Any]) -> list[str]:
    cells = []
    for name, scale, digits in (("hands", 100.0, 2), ("postures", 1.0, 3)):
        if name not in row:
            cells += ["-", "-", "-"]
            continue
        part = row[name]
        for key in ("compensation", "no_compensation"):
            stats = part[key]
            cells.append("-" if stats["mean"] is None else
                         f"{stats['mean'] * scale:.{digits}f}±{stats['std'] * scale:.{digits}f}")
        cells.append("-" if part["ratio"] is None else f"{part['ratio']:.2f}")
    return cells


def _format_sweep(rows: Sequence[dict[str, Any]]) -> str:
    lines = [f"Delay sweep ({rows[0]['n_motions']} motions): feedback RMS, hands (cm) and "
             f"postures (rad), compensated vs delayed",
             f"{'round trip':>10} {'hands comp':>13} {'hands delayed':>14} {'ratio':>6} "
             f"{'post. comp':>13} {'post. delayed':>14} {'ratio':>6}"]
    for row in rows:
        c = _sweep_cells(row)
        lines.append(f"{row['round_trip_s']:>9.2f}s {c[0]:>13} {c[1]:>14} {c[2]:>6} "
                     f"{c[3]:>13} {c[4]:>14} {c[5]:>6}")
    return "\n".join(lines)


def markdown_sweep(rows: Sequence[dict[str, Any]]) -> str:
    lines = [f"{rows[0]['n_motions']} motions; hands in cm, postures in rad.", "",
             "| round trip (s) | hands, compensated | hands, delayed | ratio | "
             "postures, compensated | postures, delayed | ratio |",
             "|---|---|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row['round_trip_s']:.2f} | " + " | ".join(_sweep_cells(row)) + " |")
    return "\n".join(lines)


# ---------------------------------------------------------------------- the run
def _training_motions(model: ProMPModel, train_paths: Sequence[Path] | None,
                      notes: list[str]) -> list[EvalMotion] | None:
    """The LSTM's training motions: ``train_paths``, else the model's training files."""
    if train_paths:
        paths = list(train_paths)
    else:
        paths = [Path(p) for p in model.training_files]
        if not paths or not all(p.is_file() for p in paths):
            notes.append("LSTM skipped: the model's training logs are not found from here; "
                         "give them with --train")
            return None
    motions, skipped = load_test_motions(paths, model.channels, model.segmentation)
    notes.extend(f"LSTM training: {s}" for s in skipped)
    return motions


def _s1(report: EvalReport, motions: Sequence[EvalMotion], forecaster: ProMPForecaster,
        grouping: str, tick: Tick | None) -> None:
    per_motion, correct = [], []
    for motion in motions:
        errors = portion_errors(motion, forecaster)
        per_motion.append({e.portion: dict(zip(motion.channels, e.rms.tolist(), strict=True))
                           for e in errors})
        correct.append({e.portion: e.correct for e in errors})
        if tick:
            tick()
    short = sum(1 for m in per_motion if "recognition" not in m)
    if short:
        report.notes.append(f"Table S1: {short} motion(s) shorter than the recognition "
                            f"window have no 'recognition' entry")
    for group, indices in motion_groups(motions, grouping).items():
        report.table_s1[group] = table_s1([per_motion[i] for i in indices],
                                          forecaster.model.channels)
        report.recognition[group] = {
            p: {"correct": sum(1 for i in indices if correct[i].get(p)),
                "n": sum(1 for i in indices if p in correct[i])}
            for p in TABLE_S1_PORTIONS if p != "no_obs"}


def _ahead(report: EvalReport, motions: Sequence[EvalMotion], model: ProMPModel,
           forecaster: ProMPForecaster, config: EvalConfig, train_paths, out_dir,
           on_stage: Stage | None, tick: Tick | None) -> None:
    lstms = None
    if config.lstm is not None:
        if not torch_available():
            report.notes.append(LSTM_MISSING)
        else:
            training = _training_motions(model, train_paths, report.notes)
            if training:
                channels = config.ahead.channels_of(model.channels)
                lstms = {}
                for horizon in config.ahead.horizons_s:
                    if on_stage:
                        on_stage(f"LSTM baseline {horizon_key(horizon)}: {config.lstm.n_seeds}"
                                 f" seeds x {len(channels)} coordinates, {config.lstm.epochs} "
                                 f"epochs on {len(training)} training motions",
                                 config.lstm.epochs)
                    lstms[horizon] = trained_lstm(
                        training, channels, horizon, config.lstm,
                        cache_dir=Path(out_dir) / "lstm" if out_dir else None,
                        progress=(lambda done, total: tick()) if tick else None)
    if on_stage:
        on_stage(f"predictions ahead (Fig. S7/S8) on {len(motions)} motions", len(motions))
    results = ahead_errors(motions, forecaster, config.ahead, config.grouping, lstms,
                           progress=(lambda done, total: tick()) if tick else None)
    for result in results:
        skipped = int(np.isnan(result.errors["delayed"][:, 0]).sum())
        if skipped:
            report.notes.append(f"prediction {horizon_key(result.horizon_s)} ahead: "
                                f"{skipped} motion(s) shorter than the horizon left out")
    report.ahead_errors = results
    report.ahead = ahead_table(results)


def run_evaluation(paths: Sequence[Path | str], model_path: Path, config: EvalConfig,
                   out_dir: Path | None = None, train_paths: Sequence[Path] | None = None,
                   on_stage: Stage | None = None, tick: Tick | None = None) -> EvalReport:
    """Evaluate the model on the test logs (see the module docstring).

    ``out_dir`` receives the Table S2 replays, the LSTM cache and the figures (PNG);
    ``on_stage(label, total)`` and ``tick()`` report progress.
    """
    model = ProMPModel.load(model_path)
    predictor_config = config.predictor
    forecaster = ProMPForecaster(model, predictor_config)
    motions, skipped = load_test_motions(paths, model.channels, model.segmentation,
                                         config.limit)
    record = {"tool": "teleoplog", "version": __version__, "command": "eval",
              "model": {"path": str(model_path), "sha256": file_sha256(Path(model_path)),
                        "tasks": list(model.task_names)},
              "logs": [str(p) for p in paths], "eval": config.to_dict(),
              "predictor": asdict(predictor_config)}
    report = EvalReport(config=record, motions=motions, notes=list(skipped))
    if "s1" in config.parts:
        if on_stage:
            on_stage(f"Table S1 on {len(motions)} motions", len(motions))
        _s1(report, motions, forecaster, config.grouping, tick)
    if "s2" in config.parts:
        if on_stage:
            on_stage(f"Table S2: replaying {len(motions)} motions with and without "
                     f"compensation", 2 * len(motions))
        replays = Path(out_dir) / "replays" if out_dir else None
        summaries = run_feedback_replays(motions, Path(model_path), config.replay,
                                         config.workers, replays,
                                         on_result=(lambda r: tick()) if tick else None)
        report.table_s2 = grouped_table_s2(motions, summaries, model.channels, config.grouping)
        report.replays = replay_modes(motions, summaries, config.grouping)
    if "ahead" in config.parts:
        _ahead(report, motions, model, forecaster, config, train_paths, out_dir, on_stage,
               tick)
    if config.sweep_s:
        limit = config.sweep_limit or config.limit
        sweep_motions = motions if limit is None or limit >= len(motions) else \
            load_test_motions(paths, model.channels, model.segmentation, limit)[0]
        if on_stage:
            on_stage(f"delay sweep: {len(config.sweep_s)} round trips x "
                     f"{len(sweep_motions)} motions x 2", 2 * len(config.sweep_s)
                     * len(sweep_motions))
        report.sweep = run_sweep(sweep_motions, Path(model_path), config.replay,
                                 config.sweep_s, model.channels, config.workers,
                                 on_result=(lambda r: tick()) if tick else None)
    if out_dir is not None:
        write_figures(report, Path(out_dir))
    return report


def write_figures(report: EvalReport, out_dir: Path) -> list[str]:
    """The boxplots of Fig. S7/S8 and the sweep plot as PNG files under ``out_dir``."""
    if not report.ahead_errors and not report.sweep:
        return []
    if not plotting_available():
        report.notes.append(MATPLOTLIB_MISSING)
        return []
    written = []
    for errors in report.ahead_errors:
        name = f"ahead_{horizon_key(errors.horizon_s)}.png"
        written.append(str(ahead_boxplot(errors, out_dir / name,
                                         f"Prediction error, {horizon_key(errors.horizon_s)} "
                                         f"ahead ({len(errors.groups)} motions)")))
    if report.sweep:
        written.append(str(sweep_plot(report.sweep, out_dir / "sweep.png",
                                      "Feedback error against the round-trip delay")))
    report.figures.extend(written)
    return written


def write_report(report: EvalReport, out_dir: Path) -> list[Path]:
    """report.json, report.md and report.csv under ``out_dir`` (each written atomically)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in (("report.json", strict_json.dumps(report.to_json(), indent=1) + "\n"),
                       ("report.md", report.format_markdown()),
                       ("report.csv", report.format_csv())):
        path = out_dir / name
        write_text_atomically(path, text)
        written.append(path)
    return written


def with_delays(config: EvalConfig, forward_delay: str | None,
                backward_delay_s: float | None) -> EvalConfig:
    """The configuration with other Table S2 delays."""
    replay = config.replay
    if forward_delay is not None:
        replay = replace(replay, forward_delay=forward_delay)
    if backward_delay_s is not None:
        replay = replace(replay, backward_delay_s=backward_delay_s)
    return replace(config, replay=replay)
