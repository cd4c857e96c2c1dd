"""The factory of the predictors: one of three kinds by name.

- ``"delayed"``: the latest received observation y(t - tau_f) (no compensation),
  :class:`teleoplog.predict.baselines.DelayedPredictor`;
- ``"constant-velocity"``: the latest observation extrapolated by tau_f + tau_b at the
  velocity of the last observations, :class:`teleoplog.predict.baselines.ConstantVelocityPredictor`;
- ``"promp"``: the prescient predictor of Appendix IV (S17-S29),
  :class:`teleoplog.promp.prescient.PrescientPredictor`.

All of them implement :class:`teleoplog.predict.interface.Predictor`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from teleoplog.errors import ConfigError
from teleoplog.predict.baselines import ConstantVelocityPredictor, DelayedPredictor
from teleoplog.predict.interface import Predictor, PredictorConfig

if TYPE_CHECKING:
    from teleoplog.promp.model import ProMPModel

PREDICTOR_KINDS = ("promp", "delayed", "constant-velocity")


def make_predictor(kind: str, model: ProMPModel | None,
                   config: PredictorConfig | None = None,
                   channels: tuple[str, ...] | None = None) -> Predictor:
    """A predictor of ``kind`` ("promp", "delayed" or "constant-velocity").

    The baselines take their channels from ``model`` if given, else from ``channels``
    (default: the 20 reference channels).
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
    if kind == "delayed":
        return DelayedPredictor(channels, config)
    return ConstantVelocityPredictor(channels, config)
