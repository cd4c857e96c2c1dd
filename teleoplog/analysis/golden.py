"""Golden-log regression: re-run recorded replays and diff them against committed outputs.

A manifest (JSON) names the model's training logs and the cases::

    {"model": {"train": ["../multiple-tasks/train"], "onset_speed": 0.02},
     "tolerance": ["1e-6", "/predictor/state:alpha=1e-4"],
     "cases": [{"name": "bottle_promp_ik", "input": "../multiple-tasks/test/...mcap",
                "config": {"predictor": "promp", "seed": 0}}]}

Paths are relative to the manifest's folder; each case's golden output is
``<folder>/<name>.mcap``. Inputs are only read and may lie outside the folder (the shipped
manifest reads ``../multiple-tasks``); outputs never leave it: a case name is a plain file
name, and an output never replaces an input. ``update`` rewrites them (on purpose: after
a change whose effect on the outputs was reviewed); ``check`` replays into a scratch
folder and compares with :func:`teleoplog.analysis.diff.diff_logs`: floating-point noise
passes, a changed topic, channel, count or mode fails.
"""

from __future__ import annotations

import json
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from teleoplog import strict_json
from teleoplog.analysis.diff import DiffReport, ToleranceRules, diff_logs
from teleoplog.errors import ConfigError

DEFAULT_TOLERANCES = ("1e-6",)
_PLAIN_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]*")
"""A case name: its golden output ``<name>.mcap`` stays in the manifest's folder."""


@dataclass(frozen=True)
class GoldenCase:
    """One replay whose output is kept."""

    name: str
    input: Path
    config: dict[str, Any]


@dataclass(frozen=True)
class GoldenManifest:
    """The cases, the model's training data and the tolerances of a golden folder."""

    folder: Path
    train: tuple[Path, ...]
    onset_speed: float | None
    tolerances: tuple[str, ...]
    cases: tuple[GoldenCase, ...]

    @classmethod
    def load(cls, path: Path) -> GoldenManifest:
        """Read and validate a manifest."""
        try:
            raw = strict_json.loads(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"no golden manifest at {path}") from None
        except json.JSONDecodeError as error:
            raise ConfigError(f"{path} is not valid JSON: {error.msg} (line {error.lineno})"
                              ) from None
        except UnicodeDecodeError as error:
            raise ConfigError(f"{path} is not valid JSON: not UTF-8 text (byte "
                              f"{error.start})") from None
        folder = Path(path).resolve().parent
        try:
            model = raw.get("model", {})
            cases = tuple(GoldenCase(str(c["name"]), folder / c["input"], dict(c.get("config", {})))
                          for c in raw["cases"])
            train = tuple(folder / p for p in model.get("train", []))
        except (KeyError, TypeError, AttributeError) as error:
            raise ConfigError(f"{path}: malformed golden manifest ({error})") from None
        names = [c.name for c in cases]
        if len(set(names)) != len(names) or not all(_PLAIN_NAME.fullmatch(n) for n in names):
            raise ConfigError(f"{path}: case names must be unique plain file names "
                              "(letters, digits, '_', '-', '.'; not starting with '.')")
        tolerances = raw.get("tolerance", DEFAULT_TOLERANCES)
        if not isinstance(tolerances, list | tuple) or not all(isinstance(t, str)
                                                                 for t in tolerances):
            raise ConfigError(f"{path}: 'tolerance' must be a list of strings")
        return cls(folder, train, model.get("onset_speed"), tuple(tolerances), cases)

    def golden_path(self, case: GoldenCase) -> Path:
        """Where a case's golden output lives."""
        return self.folder / f"{case.name}.mcap"


def _train(manifest: GoldenManifest, out: Path) -> Path:
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.promp.segmentation import SegmentationConfig
    from teleoplog.promp.training import TrainConfig, train_model

    config = TrainConfig() if manifest.onset_speed is None else TrainConfig(
        segmentation=SegmentationConfig(speed_threshold=manifest.onset_speed))
    path = out / "golden_model.npz"
    train_model(load_demonstrations(list(manifest.train)), config).save(path)
    return path


def _replay_cases(manifest: GoldenManifest, out_dir: Path, scratch: Path) -> list[Path]:
    from teleoplog.replay.api import replay_log
    from teleoplog.replay.config import ReplayConfig

    model = _train(manifest, scratch) if manifest.train else None
    written = []
    for case in manifest.cases:
        target = out_dir / f"{case.name}.mcap"
        config = ReplayConfig.from_dict(case.config)
        replay_log(case.input, target, model if config.predictor == "promp" else None, config)
        written.append(target)
    return written


def update_goldens(manifest_path: Path) -> list[Path]:
    """Re-generate every golden output of a manifest."""
    manifest = GoldenManifest.load(manifest_path)
    with tempfile.TemporaryDirectory() as scratch:
        return _replay_cases(manifest, manifest.folder, Path(scratch))


def check_goldens(manifest_path: Path) -> list[DiffReport]:
    """Replay every case into a scratch folder and diff it with its golden output."""
    manifest = GoldenManifest.load(manifest_path)
    tolerances = ToleranceRules.parse(list(manifest.tolerances))
    with tempfile.TemporaryDirectory() as scratch:
        fresh = _replay_cases(manifest, Path(scratch), Path(scratch))
        return [diff_logs(manifest.golden_path(case), path, tolerances=tolerances)
                for case, path in zip(manifest.cases, fresh, strict=True)]
