"""Build delay and loss models from CLI spec strings or plain dicts.

>>> parse_delay_model("paper:tau_fd=0.75")        # S6: N(0.75 s, 0.1 s)
>>> parse_delay_model("normal:mean=750ms,std=100ms")
>>> parse_delay_model({"kind": "pareto-normal", "mean": 0.1, "jitter": 0.02})
>>> parse_loss_model("gilbert-elliott:p=0.01,r=0.25")
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from teleoplog.errors import ConfigError
from teleoplog.net.delay import (
    ConstantDelay,
    CorrelatedNormalDelay,
    DelayModel,
    NormalDelay,
    PaperDelay,
    UniformDelay,
)
from teleoplog.net.loss import BernoulliLoss, GilbertElliottLoss, LossModel, NoLoss
from teleoplog.net.netem import ParetoDelay, ParetoNormalDelay
from teleoplog.net.spec import Spec, parse_spec
from teleoplog.net.trace import TraceDelay
from teleoplog.timebase import NS_PER_S

MAX_DELAY_S = 3600
"""The longest deterministic delay a delay model may have (1 h; the tick loops stop at 24 h)."""

DELAY_KINDS: dict[str, Callable[[Spec], DelayModel]] = {
    "constant": ConstantDelay.from_spec,
    "const": ConstantDelay.from_spec,
    "paper": PaperDelay.from_spec,
    "normal": NormalDelay.from_spec,
    "gaussian": NormalDelay.from_spec,
    "uniform": UniformDelay.from_spec,
    "pareto": ParetoDelay.from_spec,
    "pareto-normal": ParetoNormalDelay.from_spec,
    "paretonormal": ParetoNormalDelay.from_spec,
    "correlated-normal": CorrelatedNormalDelay.from_spec,
    "ar1": CorrelatedNormalDelay.from_spec,
    "trace": TraceDelay.from_spec,
}
LOSS_KINDS: dict[str, Callable[[Spec], LossModel]] = {
    "none": NoLoss.from_spec,
    "bernoulli": BernoulliLoss.from_spec,
    "random": BernoulliLoss.from_spec,
    "independent": BernoulliLoss.from_spec,
    "gilbert-elliott": GilbertElliottLoss.from_spec,
    "gilbert": GilbertElliottLoss.from_spec,
    "ge": GilbertElliottLoss.from_spec,
    "gemodel": GilbertElliottLoss.from_spec,
}


def _build(kinds: Mapping[str, Callable[[Spec], Any]], what: str,
           spec: str | Mapping[str, Any]) -> Any:
    parsed = parse_spec(spec)
    builder = kinds.get(parsed.kind)
    if builder is None:
        names = ", ".join(sorted(kinds))
        raise ConfigError(f"unknown {what} kind {parsed.kind!r} in {parsed.text!r} "
                          f"(expected one of: {names})")
    return builder(parsed)


def parse_delay_model(spec: str | Mapping[str, Any] | DelayModel) -> DelayModel:
    """A delay model from ``KIND:key=value,...`` or ``{"kind": KIND, ...}``; raises ConfigError."""
    if isinstance(spec, DelayModel):
        return spec
    model = _build(DELAY_KINDS, "delay model", spec)
    if model.nominal_ns > MAX_DELAY_S * NS_PER_S:
        raise ConfigError(f"the delay model {spec!r} delays by {model.nominal_ns / NS_PER_S:g} s, "
                          f"over the limit of {MAX_DELAY_S} s")
    return model


def parse_loss_model(spec: str | Mapping[str, Any] | LossModel | None) -> LossModel:
    """A loss model from a spec (None or ``none``: no loss); a bare number is Bernoulli's p."""
    if spec is None:
        return NoLoss()
    if isinstance(spec, LossModel):
        return spec
    if isinstance(spec, str) and ":" not in spec and spec.strip().lower() not in LOSS_KINDS:
        return _build(LOSS_KINDS, "loss model", f"bernoulli:p={spec}")
    return _build(LOSS_KINDS, "loss model", spec)
