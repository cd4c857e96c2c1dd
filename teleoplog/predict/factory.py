"""The factory of the predictors: one of four kinds by name.

- ``"delayed"``: the latest received observation y(t - tau_f) (no compensation),
  :class:`teleoplog.predict.baselines.DelayedPredictor`;
- ``"constant-velocity"``: the latest observation extrapolated by tau_f + tau_b at the
  velocity of the last observations, :class:`teleoplog.predict.baselines.ConstantVelocityPredictor`;
- ``"promp"``: the prescient predictor of Appendix IV (S17-S29),
  :class:`teleoplog.promp.prescient.PrescientPredictor`;
- ``"oracle"``: a perfect predictor from the first moment the design allows, given the
  operator's true trajectory, :class:`teleoplog.predict.oracle.OraclePredictor` (Table S2's
  bound).

All of them implement :class:`teleoplog.predict.interface.Predictor`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.predict.baselines import ConstantVelocityPredictor, DelayedPredictor
from teleoplog.predict.interface import Predictor, PredictorConfig

if TYPE_CHECKING:
    from teleoplog.promp.model import ProMPModel

PREDICTOR_KINDS = ("promp", "delayed", "constant-velocity", "oracle")


def make_predictor(kind: str, model: ProMPModel | None,
                   config: PredictorConfig | None = None,
                   channels: tuple[str, ...] | None = None,
                   truth: tuple[np.ndarray, np.ndarray] | None = None) -> Predictor:
    """A predictor of ``kind`` ("promp", "delayed", "constant-velocity" or "oracle").

    The baselines take their channels from ``model`` if given, else from ``channels``
    (default: the 20 reference channels). The oracle needs ``truth``: the operator's true
    trajectory (stamps [T] ns, values [T, C] on those channels); it detects the onset with
    the model's segmentation if a model is given.
    """
    config = config or PredictorConfig()
    if kind not in PREDICTOR_KINDS:
        raise ConfigError(f"unknown predictor {kind!r} (choose from {', '.join(PREDICTOR_KINDS)})")
    if kind == "promp":
        if model is None:
            raise ConfigError("the promp predictor needs a trained model (teleoplog train)")
        from teleoplog.promp.prescient import PrescientPredictor

        return PrescientPredictor(model, config)
    if channels is None:
        if model is not None:
            channels = model.channels
        else:
            from teleoplog.channels import REFERENCE_CHANNELS

            channels = REFERENCE_CHANNELS
    if kind == "oracle":
        if truth is None:
            raise ConfigError("the oracle predictor needs the operator's true trajectory")
        from teleoplog.predict.oracle import OraclePredictor

        segmentation = model.segmentation if model is not None else None
        return OraclePredictor(channels, truth[0], truth[1], config, segmentation)
    if kind == "delayed":
        return DelayedPredictor(channels, config)
    return ConstantVelocityPredictor(channels, config)
