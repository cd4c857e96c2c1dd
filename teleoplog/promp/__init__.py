"""Probabilistic movement primitives for prescient teleoperation (Appendix IV, S11-S26).

One concept per module: :mod:`~teleoplog.data.demonstration` (the training input),
:mod:`~teleoplog.promp.basis` (S13), :mod:`~teleoplog.promp.segmentation` (motion onset),
:mod:`~teleoplog.promp.learning` (S15, S16), :mod:`~teleoplog.promp.task_model` and
:mod:`~teleoplog.promp.model` (the learned model and its file format),
:mod:`~teleoplog.promp.training` (demonstrations to model),
:mod:`~teleoplog.promp.recognition` (S17), :mod:`~teleoplog.promp.time_modulation` (S18),
:mod:`~teleoplog.promp.conditioning` (S19-S22), :mod:`~teleoplog.promp.anticipation`
(S23-S26) and :mod:`~teleoplog.promp.prescient` (the predictor that ties them together).
"""

from teleoplog.data.demonstration import Demonstration
from teleoplog.promp.basis import RBFBasis
from teleoplog.promp.conditioning import ChannelwisePosterior, JointPosterior
from teleoplog.promp.model import FORMAT_VERSION, ProMPModel
from teleoplog.promp.segmentation import SegmentationConfig, detect_motion
from teleoplog.promp.task_model import TaskModel
from teleoplog.promp.training import TrainConfig, train_model

__all__ = [
    "FORMAT_VERSION",
    "ChannelwisePosterior",
    "Demonstration",
    "JointPosterior",
    "ProMPModel",
    "RBFBasis",
    "SegmentationConfig",
    "TaskModel",
    "TrainConfig",
    "detect_motion",
    "train_model",
]
