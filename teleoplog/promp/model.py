"""The trained predictor model: the ProMPs of every task, and its file format.

File format (``format_version`` 1): a NumPy ``.npz`` archive (a zip of ``.npy`` arrays) that
loads with ``allow_pickle=False``. It holds

- ``header``: a 0-d unicode array, a JSON object with ``format`` =
  ``"teleoplog-promp-model"``, ``format_version``, ``channels`` (names, in column order),
  ``channel_scales`` (the per-channel normalisation of the S17/S18 distances),
  ``basis`` (``{"kind": "normalised-rbf", "n_basis": m, "width": h}``), ``ridge_lambda``,
  ``covariance_shrinkage`` (how Sigma_w was regularised; absent in older files: 0),
  ``covariance`` (``"per-channel"`` or ``"joint"``), ``segmentation`` (the onset detector
  used to cut the demonstrations: ``speed_threshold`` m/s, ``velocity_window_ns``,
  ``motion_channels``), ``tasks`` (a list of ``{"name", "n_demonstrations",
  "durations_ns", "mean_duration_ns", "alphas", "sources"}``) and ``training_files``;
- per task j (in the order of ``tasks``): ``task{j}_weight_mean`` float64 [C, m],
  ``task{j}_weight_cov`` float64 [C, m, m] and, if ``covariance`` is ``"joint"``,
  ``task{j}_joint_weight_cov`` float64 [C m, C m].
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from teleoplog import strict_json
from teleoplog.errors import ModelError
from teleoplog.files.atomic import save_npz_atomically
from teleoplog.promp.basis import RBFBasis
from teleoplog.promp.segmentation import SegmentationConfig
from teleoplog.promp.task_model import TaskModel

FORMAT_NAME = "teleoplog-promp-model"
FORMAT_VERSION = 1


@dataclass(frozen=True)
class ProMPModel:
    """K task models over the same channels and basis, plus how they were learned."""

    channels: tuple[str, ...]
    basis: RBFBasis
    tasks: tuple[TaskModel, ...]
    channel_scales: np.ndarray
    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    ridge: float = 1e-12
    training_files: tuple[str, ...] = ()
    covariance_shrinkage: float = 0.0
    """The share of the mean weight variance added to each Sigma_w when it was learned."""

    def __post_init__(self) -> None:
        if not self.tasks:
            raise ModelError("a model needs at least one task")
        for task in self.tasks:
            if task.channels != self.channels:
                raise ModelError(f"task {task.name!r} is not on the model's channels")
        names = [t.name for t in self.tasks]
        if len(set(names)) != len(names):
            raise ModelError("task names in a model must be unique")

    @property
    def task_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tasks)

    @property
    def has_joint_covariance(self) -> bool:
        return all(t.joint_weight_cov is not None for t in self.tasks)

    def task(self, name: str) -> TaskModel:
        for task in self.tasks:
            if task.name == name:
                return task
        raise ModelError(f"no task {name!r} in the model (tasks: {', '.join(self.task_names)})")

    # ----------------------------------------------------------------- file format
    def header(self) -> dict:
        """The JSON header of the model file."""
        seg = self.segmentation
        return {
            "format": FORMAT_NAME,
            "format_version": FORMAT_VERSION,
            "channels": list(self.channels),
            "channel_scales": [float(s) for s in self.channel_scales],
            "basis": {"kind": "normalised-rbf", "n_basis": self.basis.n_basis,
                      "width": self.basis.width},
            "ridge_lambda": self.ridge,
            "covariance_shrinkage": self.covariance_shrinkage,
            "covariance": "joint" if self.has_joint_covariance else "per-channel",
            "segmentation": {
                "speed_threshold": seg.speed_threshold,
                "velocity_window_ns": int(seg.velocity_window_ns),
                "motion_channels": (list(seg.motion_channels)
                                    if seg.motion_channels is not None else None),
            },
            "tasks": [{
                "name": t.name,
                "n_demonstrations": t.n_demonstrations,
                "durations_ns": [int(d) for d in t.durations_ns],
                "mean_duration_ns": t.mean_duration_ns,
                "alphas": [float(a) for a in t.alphas],
                "sources": list(t.sources),
            } for t in self.tasks],
            "training_files": list(self.training_files),
        }

    def save(self, path: str | Path) -> None:
        """Write the model to ``path`` (.npz), atomically (temporary file, then rename)."""
        path = Path(path)
        header = self.header()
        arrays: dict[str, np.ndarray] = {"header": np.array(json.dumps(header, indent=1))}
        for j, task in enumerate(self.tasks):
            arrays[f"task{j}_weight_mean"] = task.weight_mean
            arrays[f"task{j}_weight_cov"] = task.weight_cov
            if header["covariance"] == "joint":
                arrays[f"task{j}_joint_weight_cov"] = task.joint_weight_cov
        save_npz_atomically(path, arrays)

    @classmethod
    def load(cls, path: str | Path) -> ProMPModel:
        """Read a model file; any problem raises :class:`ModelError` with one line."""
        path = Path(path)
        if not path.is_file():
            raise ModelError(f"model file not found: {path}")
        arrays = _read_archive(path)
        try:
            return _from_arrays(arrays)
        except ModelError as error:
            raise ModelError(f"{path}: {error}") from None
        except (KeyError, TypeError, ValueError, json.JSONDecodeError) as error:
            raise ModelError(f"{path}: malformed model file ({type(error).__name__}: "
                             f"{error})") from None


ZIP_MAGICS = (b"PK\x03\x04", b"PK\x05\x06")
"""How a ``.npz`` archive (a zip file, empty or not) begins."""


def _read_archive(path: Path) -> dict[str, np.ndarray]:
    """The arrays of a model file, never unpickling anything; ModelError in teleoplog's own
    words (numpy's would suggest loading the file unsafely)."""
    not_a_model = f"{path}: not a teleoplog model file"
    try:
        with open(path, "rb") as stream:
            magic = stream.read(4)
    except OSError as error:
        raise ModelError(f"{path}: cannot read the model file ({error.strerror})") from None
    if magic not in ZIP_MAGICS:
        raise ModelError(f"{not_a_model} (not an .npz archive: `teleoplog train` writes "
                         f"one)") from None
    try:
        with np.load(path, allow_pickle=False) as archive:
            return {name: archive[name] for name in archive.files}
    except ValueError as error:
        if "allow_pickle" in str(error):  # numpy refused an object array
            raise ModelError(f"{not_a_model} (it holds Python objects; a model holds "
                             f"plain arrays only, and teleoplog never runs code from a "
                             f"file)") from None
        raise ModelError(f"{not_a_model} (an unreadable array in the archive)") from None
    except (zipfile.BadZipFile, OSError, EOFError):
        raise ModelError(f"{not_a_model} (a damaged or truncated .npz archive)") from None


def _from_arrays(arrays: dict[str, np.ndarray]) -> ProMPModel:
    if "header" not in arrays:
        raise ModelError("not a teleoplog model file (no header)")
    header = strict_json.loads(str(arrays["header"][()]))
    if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
        raise ModelError("not a teleoplog model file (wrong format name)")
    version = header.get("format_version")
    if not isinstance(version, int):
        raise ModelError("model file has no integer format_version")
    if version > FORMAT_VERSION:
        raise ModelError(f"model format_version {version} is newer than this teleoplog "
                         f"supports ({FORMAT_VERSION}); upgrade teleoplog")
    if version < 1:
        raise ModelError(f"unknown model format_version {version}")
    channels = tuple(str(c) for c in header["channels"])
    n_channels = len(channels)
    basis_header = header["basis"]
    if basis_header.get("kind") != "normalised-rbf":
        raise ModelError(f"unknown basis kind {basis_header.get('kind')!r}")
    basis = RBFBasis(int(basis_header["n_basis"]), float(basis_header["width"]))
    m = basis.n_basis
    joint = header["covariance"] == "joint"
    if header["covariance"] not in ("joint", "per-channel"):
        raise ModelError(f"unknown covariance kind {header['covariance']!r}")
    tasks = []
    for j, entry in enumerate(header["tasks"]):
        mean = _array(arrays, f"task{j}_weight_mean", (n_channels, m))
        cov = _array(arrays, f"task{j}_weight_cov", (n_channels, m, m))
        joint_cov = (_array(arrays, f"task{j}_joint_weight_cov",
                            (n_channels * m, n_channels * m)) if joint else None)
        alphas = np.array(entry["alphas"], dtype=np.float64)
        durations = np.array(entry["durations_ns"], dtype=np.int64)
        if len(alphas) == 0 or len(alphas) != len(durations) or np.any(durations <= 0) \
                or not np.all(np.isfinite(alphas)) or np.any(alphas <= 0):
            raise ModelError(f"task {entry.get('name')!r}: bad alphas or durations")
        tasks.append(TaskModel(name=str(entry["name"]), channels=channels, weight_mean=mean,
                               weight_cov=cov, alphas=alphas, durations_ns=durations,
                               joint_weight_cov=joint_cov,
                               sources=tuple(str(s) for s in entry.get("sources", []))))
    scales = np.array(header["channel_scales"], dtype=np.float64)
    if scales.shape != (n_channels,) or not np.all(scales > 0):
        raise ModelError("channel_scales must be one positive number per channel")
    seg = header["segmentation"]
    motion = seg.get("motion_channels")
    segmentation = SegmentationConfig(
        speed_threshold=float(seg["speed_threshold"]),
        velocity_window_ns=int(seg["velocity_window_ns"]),
        motion_channels=tuple(motion) if motion is not None else None)
    return ProMPModel(channels=channels, basis=basis, tasks=tuple(tasks),
                      channel_scales=scales, segmentation=segmentation,
                      ridge=float(header["ridge_lambda"]),
                      training_files=tuple(str(f) for f in header.get("training_files", [])),
                      covariance_shrinkage=float(header.get("covariance_shrinkage", 0.0)))


def _array(arrays: dict[str, np.ndarray], name: str, shape: tuple[int, ...]) -> np.ndarray:
    if name not in arrays:
        raise ModelError(f"missing array {name}")
    array = arrays[name]
    if array.dtype != np.float64 or array.shape != shape:
        raise ModelError(f"array {name} has {array.dtype} {array.shape}, expected "
                         f"float64 {shape}")
    if not np.all(np.isfinite(array)):
        raise ModelError(f"array {name} contains NaN or infinity")
    return array
