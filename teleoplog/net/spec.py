"""Parsing of the small configuration specs the network models are built from.

A spec is ``KIND`` or ``KIND:key=value,key=value`` (a CLI string; the main parameter of
a kind may be given bare, ``constant:0.3`` or ``paper:0.75``), or a plain dict
``{"kind": KIND, key: value, ...}`` (a configuration file). Durations are in seconds
unless suffixed (``750ms``, ``20us``, ``5ns``, ``1.5s``); probabilities are fractions or
percentages (``0.01`` or ``1%``). Every mistake raises :class:`ConfigError` with one line.
"""

from __future__ import annotations

import math
import re
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from teleoplog.errors import ConfigError
from teleoplog.timebase import NS_PER_S

_DURATION_UNITS: dict[str, float] = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": float(NS_PER_S)}
POSITIONAL = "<value>"
"""The key of a bare first value, ``KIND:VALUE`` (e.g. ``constant:0.3``)."""
_DURATION = re.compile(r"(.*?)\s*(ns|us|ms|s)?")


@dataclass(frozen=True)
class Spec:
    """A parsed spec: a lower-case kind and its raw parameters (strings or numbers)."""

    kind: str
    params: dict[str, Any]
    text: str

    def take(self, allowed: set[str], positional: str | None = None) -> dict[str, Any]:
        """The parameters, after checking that none is outside ``allowed``.

        A bare value (``constant:0.3``) is the parameter ``positional``, when there is one.
        """
        params = dict(self.params)
        if POSITIONAL in params:
            if positional is None:
                raise ConfigError(f"{self.kind}: expected key=value, got "
                                  f"{params[POSITIONAL]!r} in {self.text!r}")
            if positional in params:
                raise ConfigError(f"{self.kind}: {positional!r} given twice in {self.text!r}")
            params[positional] = params.pop(POSITIONAL)
        unknown = sorted(set(params) - allowed)
        if unknown:
            expected = ", ".join(sorted(allowed)) or "none"
            raise ConfigError(
                f"{self.kind}: unknown parameter {unknown[0]!r} in {self.text!r} "
                f"(expected: {expected})"
            )
        return params

    def require(self, params: Mapping[str, Any], *names: str) -> None:
        """Raise if one of ``names`` is missing from ``params``."""
        for name in names:
            if name not in params:
                raise ConfigError(f"{self.kind}: missing parameter {name!r} in {self.text!r}")


def parse_spec(spec: str | Mapping[str, Any]) -> Spec:
    """Split ``KIND:k=v,...`` (or a dict with a ``kind`` key) into a :class:`Spec`."""
    if isinstance(spec, Mapping):
        params = {str(k).strip().lower(): v for k, v in spec.items()}
        kind = params.pop("kind", None)
        if not isinstance(kind, str) or not kind.strip():
            raise ConfigError(f"spec {dict(spec)!r} has no 'kind'")
        text = ",".join(f"{k}={v}" for k, v in params.items())
        return Spec(kind.strip().lower(), params, f"{kind}:{text}" if text else kind)
    if not isinstance(spec, str) or not spec.strip():
        raise ConfigError(f"empty or invalid spec {spec!r}")
    text = spec.strip()
    kind, _, rest = text.partition(":")
    kind = kind.strip().lower()
    if not kind:
        raise ConfigError(f"spec {text!r} has no kind before ':'")
    params: dict[str, Any] = {}
    for number, item in enumerate(filter(None, (part.strip() for part in rest.split(",")))):
        key, sep, value = item.partition("=")
        key = key.strip().lower()
        if not sep and number == 0:
            params[POSITIONAL] = item
            continue
        if not sep or not key or not value.strip():
            raise ConfigError(f"{kind}: expected key=value, got {item!r} in {text!r}")
        if key in params:
            raise ConfigError(f"{kind}: parameter {key!r} given twice in {text!r}")
        params[key] = value.strip()
    return Spec(kind, params, text)


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool):
        raise ConfigError(f"{what}: expected a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{what}: expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise ConfigError(f"{what}: expected a finite number, got {value!r}")
    return number


def parse_duration_ns(value: Any, what: str, *, allow_negative: bool = False) -> int:
    """A duration (seconds, or with a unit suffix ns/us/ms/s) as integer nanoseconds."""
    scale = float(NS_PER_S)
    if isinstance(value, str):
        match = _DURATION.fullmatch(value.strip().lower())
        if match and match.group(2):
            value, scale = match.group(1), _DURATION_UNITS[match.group(2)]
    ns = _number(value, what) * scale
    if not allow_negative and ns < 0:
        raise ConfigError(f"{what}: a delay cannot be negative, got {value!r}")
    if abs(ns) > 2**62:
        raise ConfigError(f"{what}: duration {value!r} is out of range")
    return int(round(ns))


def parse_probability(value: Any, what: str) -> float:
    """A probability in [0, 1], given as a fraction or a percentage (``1%``)."""
    scale = 1.0
    if isinstance(value, str) and value.strip().endswith("%"):
        value, scale = value.strip()[:-1], 0.01
    p = _number(value, what) * scale
    if not 0.0 <= p <= 1.0:
        raise ConfigError(f"{what}: a probability must be in [0, 1], got {p:g}")
    return p


def parse_float(value: Any, what: str, *, low: float | None = None,
                high: float | None = None, open_high: bool = False) -> float:
    """A finite float, optionally bounded (``high`` excluded when ``open_high``)."""
    x = _number(value, what)
    if low is not None and x < low:
        raise ConfigError(f"{what}: must be >= {low:g}, got {x:g}")
    if high is not None and (x > high or (open_high and x >= high)):
        bound = "<" if open_high else "<="
        raise ConfigError(f"{what}: must be {bound} {high:g}, got {x:g}")
    return x


def parse_int(value: Any, what: str, *, low: int | None = None) -> int:
    """An integer, optionally bounded below."""
    x = _number(value, what)
    if x != int(x):
        raise ConfigError(f"{what}: expected an integer, got {value!r}")
    if low is not None and x < low:
        raise ConfigError(f"{what}: must be >= {low}, got {int(x)}")
    return int(x)


def format_seconds(ns: int) -> str:
    """Nanoseconds as the shortest exact seconds string (for specs that round-trip)."""
    return f"{ns / NS_PER_S:.9f}".rstrip("0").rstrip(".") or "0"


class SpecModel(ABC):
    """A model built from a spec, that can say the spec that rebuilds it."""

    kind: str

    @abstractmethod
    def params(self) -> dict[str, Any]:
        """The parameters, in the units of the spec (seconds for durations)."""

    def to_spec(self) -> str:
        """The CLI spec that rebuilds this model."""
        params = ",".join(f"{k}={v}" for k, v in self.params().items())
        return f"{self.kind}:{params}" if params else self.kind

    def to_dict(self) -> dict[str, Any]:
        """A plain dict (for provenance metadata) that the model's parser accepts."""
        return {"kind": self.kind, **self.params()}
