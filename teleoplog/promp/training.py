"""From demonstrations to a :class:`ProMPModel` (Appendix IV-B, S13-S16, S18's S_alpha)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from teleoplog.data.demonstration import Demonstration
from teleoplog.errors import ConfigError, name_list
from teleoplog.promp.basis import DEFAULT_N_BASIS, RBFBasis
from teleoplog.promp.learning import (
    DEFAULT_COVARIANCE_SHRINKAGE,
    DEFAULT_RIDGE,
    per_channel_statistics,
    ridge_weights,
    shrink_covariance,
    weight_mean_and_covariance,
)
from teleoplog.promp.model import ProMPModel
from teleoplog.promp.segmentation import SegmentationConfig, detect_motion
from teleoplog.promp.task_model import TaskModel
from teleoplog.promp.units import cartesian_mask

CARTESIAN_SCALE_FLOOR = 0.01
"""m: the smallest normalisation of a Cartesian channel in the S17/S18 distances."""
POSTURE_SCALE_FLOOR = float(np.deg2rad(1.0))
"""rad: the smallest normalisation of a posture channel in the S17/S18 distances."""


@dataclass(frozen=True)
class TrainConfig:
    """Options of :func:`train_model`.

    ``n_basis`` m and ``width`` h of the S13 basis (``None``: the centre spacing 1/(m-1)),
    ``ridge`` lambda of S15, ``joint_covariance``: also learn the full covariance of all
    channels' weights (beyond the paper, which has one independent ProMP per channel),
    ``segmentation``: the onset/end detector (it is stored in the model and reused online),
    ``min_demonstrations`` per task, ``covariance_shrinkage``: the share of the mean weight
    variance added to the diagonal of each learned Sigma_w (0: the plain S16 covariance;
    :func:`teleoplog.promp.learning.shrink_covariance`).
    """

    n_basis: int = DEFAULT_N_BASIS
    width: float | None = None
    ridge: float = DEFAULT_RIDGE
    joint_covariance: bool = False
    segmentation: SegmentationConfig = field(default_factory=SegmentationConfig)
    min_demonstrations: int = 2
    covariance_shrinkage: float = DEFAULT_COVARIANCE_SHRINKAGE

    def __post_init__(self) -> None:
        if not self.covariance_shrinkage >= 0:
            raise ConfigError(f"covariance_shrinkage must be >= 0, got "
                              f"{self.covariance_shrinkage}")
        if not (np.isfinite(self.ridge) and self.ridge >= 0):
            raise ConfigError(f"the ridge factor must be a finite number >= 0, got {self.ridge}")


@dataclass(frozen=True)
class MotionSegment:
    """A demonstration cut from motion onset to motion end, with its phase (v in [0, 1])."""

    phases: np.ndarray
    values: np.ndarray
    duration_ns: int


def as_demonstration(demo: object) -> Demonstration:
    """A validated :class:`Demonstration` from any object with its fields (``stamps_ns``,
    ``values``, ``channels``, ``task``, optionally ``source``), e.g. the log layer's."""
    if isinstance(demo, Demonstration):
        return demo
    try:
        return Demonstration(stamps_ns=demo.stamps_ns, values=demo.values,
                             channels=tuple(demo.channels), task=str(demo.task),
                             source=str(getattr(demo, "source", "") or ""))
    except AttributeError as error:
        raise ConfigError(f"not a demonstration: {error}") from None


def segment_demonstration(demo: Demonstration, channels: tuple[str, ...],
                          segmentation: SegmentationConfig, min_samples: int) -> MotionSegment:
    """Cut the rest before onset and after the end; phase 0 = onset, 1 = end."""
    values = demo.on_channels(channels)
    name = f"demonstration {demo.source or '?'} of task {demo.task!r}"
    bounds = detect_motion(demo.stamps_ns, values, channels, segmentation)
    if bounds is None:
        raise ConfigError(f"{name}: no motion detected (end-effector speed never exceeds "
                          f"{segmentation.speed_threshold} m/s)")
    onset, end = bounds
    if end - onset + 1 < min_samples:
        raise ConfigError(f"{name}: the motion has {end - onset + 1} samples, fewer than the "
                          f"{min_samples} basis functions")
    stamps = demo.stamps_ns[onset:end + 1]
    duration = int(stamps[-1] - stamps[0])
    phases = (stamps - stamps[0]).astype(np.float64) / duration
    return MotionSegment(phases=phases, values=values[onset:end + 1], duration_ns=duration)


def train_model(demonstrations: Sequence[Demonstration | object],
                config: TrainConfig | None = None) -> ProMPModel:
    """Learn one :class:`TaskModel` per task from its demonstrations (S15, S16).

    Every demonstration must have the same channels (in any order: they are re-ordered
    onto the first one's).
    For each demonstration, the motion is cut from its onset to its end and mapped to the
    phase v in [0, 1]; the weights of every channel are fitted by ridge regression (S15),
    and their mean and covariance form the ProMP (S16). Each task keeps the durations of
    its motions and S_alpha,k = {mean duration / duration_i} (S18).
    """
    config = config or TrainConfig()
    if not demonstrations:
        raise ConfigError("no demonstrations to train on")
    demonstrations = [as_demonstration(d) for d in demonstrations]
    basis = RBFBasis(config.n_basis, config.width)
    channels = demonstrations[0].channels
    for demo in demonstrations[1:]:
        _check_same_channels(demonstrations[0], demo)
    by_task: dict[str, list[Demonstration]] = {}
    for demo in demonstrations:
        by_task.setdefault(demo.task, []).append(demo)
    tasks = []
    all_values = []
    for name in sorted(by_task):
        demos = by_task[name]
        if len(demos) < config.min_demonstrations:
            raise ConfigError(f"task {name!r} has {len(demos)} demonstration(s); at least "
                              f"{config.min_demonstrations} are needed")
        segments = [segment_demonstration(d, channels, config.segmentation, basis.n_basis)
                    for d in demos]
        weights = np.stack([ridge_weights(s.phases, s.values, basis, config.ridge)
                            for s in segments])  # [D, C, m]
        mean, plain_cov = per_channel_statistics(weights)
        cov = shrink_covariance(plain_cov, config.covariance_shrinkage)
        joint_cov = None
        if config.joint_covariance:
            _, joint_cov = weight_mean_and_covariance(weights.reshape(len(segments), -1))
            m = basis.n_basis
            for c in range(len(channels)):                 # same diagonal blocks as cov
                block = slice(c * m, (c + 1) * m)
                joint_cov[block, block] = cov[c]
        durations = np.array([s.duration_ns for s in segments], dtype=np.int64)
        alphas = durations.mean() / durations
        tasks.append(TaskModel(name=name, channels=channels, weight_mean=mean,
                               weight_cov=cov, alphas=alphas, durations_ns=durations,
                               joint_weight_cov=joint_cov,
                               sources=tuple(d.source for d in demos)))
        all_values.extend(s.values for s in segments)
    return ProMPModel(channels=channels, basis=basis, tasks=tuple(tasks),
                      channel_scales=channel_scales(np.concatenate(all_values), channels),
                      segmentation=config.segmentation, ridge=config.ridge,
                      training_files=tuple(sorted({d.source for d in demonstrations
                                                   if d.source})),
                      covariance_shrinkage=config.covariance_shrinkage)


def _check_same_channels(first: Demonstration, other: Demonstration) -> None:
    """ConfigError unless ``other`` has the channels of ``first`` (in any order)."""
    lacking = [c for c in first.channels if c not in other.channels]
    extra = [c for c in other.channels if c not in first.channels]
    if not (lacking or extra):
        return
    parts = [f"lacks channels: {name_list(lacking)}"] if lacking else []
    if extra:
        parts.append(f"has channels {first.source or first.task} lacks: {name_list(extra)}")
    raise ConfigError(f"demonstration {other.source or other.task} {'; '.join(parts)} "
                      "(train on logs with the same channels)")



def channel_scales(values: np.ndarray, channels: Sequence[str]) -> np.ndarray:
    """Per-channel normalisation of the S17/S18 distances: the standard deviation of the
    channel over all training motions, floored at 1 cm (Cartesian) or 1 deg (posture)."""
    floor = np.where(cartesian_mask(channels), CARTESIAN_SCALE_FLOOR, POSTURE_SCALE_FLOOR)
    return np.maximum(values.std(axis=0), floor)
