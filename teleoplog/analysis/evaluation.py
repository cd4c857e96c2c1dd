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
:class:`EvalReport` gives its JSON form, :mod:`teleoplog.analysis.render` shows it as text,
Markdown or CSV (one renderer per format), and figures go to PNG files.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog import __version__
from teleoplog.analysis.ahead import (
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
from teleoplog.analysis.motions import GROUPINGS, EvalMotion, load_test_motions
from teleoplog.analysis.plots import (
    MATPLOTLIB_MISSING,
    ahead_boxplot,
    plotting_available,
    sweep_plot,
)
from teleoplog.analysis.portions import portion_errors
from teleoplog.analysis.tables import TABLE_S1_PORTIONS, table_s1
from teleoplog.batch import check_workers
from teleoplog.errors import ConfigError
from teleoplog.predict.interface import PredictorConfig
from teleoplog.promp.model import ProMPModel
from teleoplog.provenance import file_sha256
from teleoplog.replay.config import ReplayConfig
from teleoplog.replay.loop import check_network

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
        check_workers(self.workers)

    @property
    def predictor(self) -> PredictorConfig:
        return PredictorConfig(**self.replay.predictor_options)

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["replay"] = self.replay.to_dict()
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
    check_network(config.replay)  # a bad delay spec fails before Table S1, not after it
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
