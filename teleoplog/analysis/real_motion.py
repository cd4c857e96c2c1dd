"""The predictor on real motion: the shared Xsens recordings, leave-one-out (issue 20).

The recordings (``data/xsens_putasidebox`` below the shared folder,
:mod:`teleoplog.data.shared`) are imported (Xsens MVN, 100 Hz), retargeted to the iCub (S2)
and, for each, a model is trained on the others (:func:`prepare_leave_one_out`). From that:

- :func:`table_s1`: Table S1 on the held-out recordings (hand coordinates);
- :func:`ahead_medians`: the point predicted 1 s and 2 s ahead (S30, Fig. S7/S8);
- :func:`table_s2`: the feedback error of the ProMP, the delayed signal and the oracle
  (:mod:`teleoplog.predict.oracle`), with the share of the attainable gain captured;
- :func:`falls`: the simulated robot's falls.

Every replay is the paper's setting (:class:`~teleoplog.replay.config.ReplayConfig`'s
defaults, seed 0): deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from teleoplog.analysis.ahead import AheadConfig, ahead_errors, horizon_key
from teleoplog.analysis.forecast import ProMPForecaster
from teleoplog.analysis.motions import load_test_motions
from teleoplog.analysis.portions import portion_errors
from teleoplog.analysis.tables import TABLE_S1_PORTIONS
from teleoplog.channels import HAND_CHANNELS
from teleoplog.data.shared import has_xsens_recordings
from teleoplog.errors import ConfigError

HOLD_S = 2.5
"""The final pose held this much longer: an operator who stops (issue 20)."""
TASK = "putaside"
"""The task label of the "put aside box" recordings."""
S2_PREDICTORS = ("promp", "delayed", "oracle")
FALL_PREDICTORS = ("promp", "delayed")


@dataclass(frozen=True)
class LeaveOneOut:
    """The retargeted recordings and, for each, a model trained on the others."""

    references: tuple[Path, ...]
    models: tuple[Path, ...]
    held: tuple[Path, ...]
    """The same recordings with their last sample repeated for HOLD_S more."""

    @property
    def names(self) -> tuple[str, ...]:
        """The recordings' names: ``putaside/0`` ... (``pN.csv`` in natural order, from 0)."""
        return tuple(f"{TASK}/{p.stem}" for p in self.references)


def prepare_leave_one_out(recordings: Path, work: Path) -> LeaveOneOut:
    """Import (Xsens, 100 Hz), retarget (S2) and train one model per held-out recording,
    into the folder ``work`` (made if needed)."""
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.data.importers.xsens import import_xsens
    from teleoplog.promp.training import train_model
    from teleoplog.retarget.logs import retarget_log

    recordings, work = Path(recordings), Path(work)
    if not has_xsens_recordings(recordings):
        raise ConfigError(f"{recordings}: no Xsens recording (p*.csv) there")
    work.mkdir(parents=True, exist_ok=True)
    human = import_xsens([recordings], work / "human", task=TASK)
    references = [retarget_log(log, work / "ref" / log.name)[0]
                  for log in sorted(human, key=lambda p: int(p.stem))]
    if len(references) < 2:
        raise ConfigError(f"{recordings}: leave-one-out needs at least 2 recordings")
    demonstrations = load_demonstrations(references)
    models = []
    for held_out in range(len(references)):
        path = work / f"model_without_{held_out}.npz"
        train_model([d for i, d in enumerate(demonstrations) if i != held_out]).save(path)
        models.append(path)
    held = tuple(held_final_pose(path, work / "held" / path.name) for path in references)
    return LeaveOneOut(tuple(references), tuple(models), held)


def held_final_pose(source: Path, target: Path, hold_s: float = HOLD_S) -> Path:
    """``source`` with its last sample repeated for ``hold_s`` more, at its sample period."""
    from teleoplog.data.demo_logs import load_demonstration
    from teleoplog.log import LogReader, LogWriter
    from teleoplog.log.topics import OPERATOR_REFERENCE

    demo = load_demonstration(source)
    period = int(np.median(np.diff(demo.stamps_ns)))
    extra = int(round(hold_s * 1e9 / period))
    stamps = np.concatenate([demo.stamps_ns, demo.stamps_ns[-1] + period * np.arange(1, extra + 1)])
    values = np.concatenate([demo.values, np.repeat(demo.values[-1:], extra, axis=0)])
    target.parent.mkdir(parents=True, exist_ok=True)
    metadata = {"demonstration": dict(LogReader(source).metadata()["demonstration"])}
    with LogWriter(target, metadata=metadata) as writer:
        for stamp, row in zip(stamps.tolist(), values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, demo.channels, row)
    return target


def _folds(loo: LeaveOneOut):
    """(held-out reference, its model, the motions of the reference, a forecaster)."""
    from teleoplog.promp.model import ProMPModel

    for reference, model_path in zip(loo.references, loo.models, strict=True):
        model = ProMPModel.load(model_path)
        motions, _ = load_test_motions([reference], model.channels, model.segmentation)
        yield reference, model, motions, ProMPForecaster(model)


def table_s1(loo: LeaveOneOut) -> dict[str, np.ndarray]:
    """Table S1 leave-one-out: portion -> the mean over the held-out recordings of the RMS
    on the 6 hand coordinates (:data:`~teleoplog.channels.HAND_CHANNELS` order, m)."""
    errors: dict[str, list[np.ndarray]] = {p: [] for p in TABLE_S1_PORTIONS}
    for _, model, motions, forecaster in _folds(loo):
        columns = [model.channels.index(c) for c in HAND_CHANNELS]
        for motion in motions:
            for error in portion_errors(motion, forecaster):
                errors[error.portion].append(error.rms[columns])
    return {p: np.mean(v, axis=0) for p, v in errors.items() if v}


def ahead_medians(loo: LeaveOneOut, horizons_s: Sequence[float] = (1.0, 2.0),
                  ) -> dict[str, dict[str, float]]:
    """Fig. S7/S8 leave-one-out: horizon key (``"1s"``) -> method (promp, delayed) -> the
    median S30 error over the held-out recordings' hand coordinates, pooled (m)."""
    config = AheadConfig(horizons_s=tuple(horizons_s), channels=HAND_CHANNELS)
    pooled: dict[str, dict[str, list[np.ndarray]]] = {
        horizon_key(h): {"promp": [], "delayed": []} for h in horizons_s}
    for _, _, motions, forecaster in _folds(loo):
        for result in ahead_errors(motions, forecaster, config, grouping="none"):
            for method, samples in pooled[horizon_key(result.horizon_s)].items():
                samples.append(result.samples(method, None))               # S30
    return {key: {m: float(np.nanmedian(np.concatenate(v))) for m, v in methods.items()}
            for key, methods in pooled.items()}


@dataclass(frozen=True)
class S2Row:
    """Table S2 on one recording and hand coordinate: feedback RMS per predictor (m)."""

    recording: str
    channel: str
    promp: float
    delayed: float
    oracle: float

    @property
    def attainable(self) -> float:
        """delayed - oracle: the gain a perfect predictor gets under the same design."""
        return self.delayed - self.oracle

    @property
    def share(self) -> float | None:
        """(delayed - promp) / (delayed - oracle): the attainable gain captured (None when
        the oracle gains less than 0.1 mm, a share of nothing)."""
        if not self.attainable > 1e-4:
            return None
        return (self.delayed - self.promp) / self.attainable


def feedback_rms(log: Path, model: Path, predictor: str, **options) -> dict[str, float]:
    """The feedback RMS per hand coordinate of one replay (Table S2; NaN if none)."""
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    _, summary = replay_log(log, None, model, ReplayConfig(predictor=predictor, **options))
    rms = summary["feedback_rms"]
    return {c: math.nan if rms.get(c) is None else float(rms[c]) for c in HAND_CHANNELS}


def table_s2(loo: LeaveOneOut, held: bool = False) -> list[S2Row]:
    """Table S2 per recording (as it is, or with the final pose ``held``) and hand
    coordinate: the ProMP, the delayed signal and the oracle."""
    logs = loo.held if held else loo.references
    rows = []
    for name, log, model in zip(loo.names, logs, loo.models, strict=True):
        rms = {p: feedback_rms(log, model, p) for p in S2_PREDICTORS}
        rows += [S2Row(name, c, rms["promp"][c], rms["delayed"][c], rms["oracle"][c])
                 for c in HAND_CHANNELS]
    return rows


def falls(loo: LeaveOneOut, reference_lowpass_s: float | None = None) -> list[str]:
    """The replays (ProMP and delayed) on which the simulated robot fell: ``"putaside/1
    promp at 3.20 s"``; ``reference_lowpass_s`` None is the default, 0 the paper's."""
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    fell = []
    for name, reference, model in zip(loo.names, loo.references, loo.models, strict=True):
        for predictor in FALL_PREDICTORS:
            config = ReplayConfig(predictor=predictor, robot_side="simulated",
                                  reference_lowpass_s=reference_lowpass_s)
            _, summary = replay_log(reference, None, model, config)
            if summary["fell_at_s"] is not None:
                fell.append(f"{name} {predictor} at {summary['fell_at_s']:.2f} s")
    return fell
