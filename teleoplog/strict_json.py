"""Strict JSON for every document teleoplog prints or writes: no NaN or Infinity.

Python's ``json`` writes ``NaN`` and ``Infinity``, which JSON does not have (JSON.parse,
jq and most other readers reject them). Every non-finite float becomes ``null``: a
figure that does not exist (an RMS over no samples, a value undefined in one log).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np


def finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float (also in dicts, lists, tuples) as None."""
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_or_none(v) for v in value]
    return value


def dumps(value: Any, **options: Any) -> str:
    """``json.dumps`` of ``value`` with non-finite floats as null (strict JSON)."""
    return json.dumps(finite_or_none(value), allow_nan=False, **options)


def loads(text: str | bytes) -> Any:
    """``json.loads``, with a document nested deeper than the parser's recursion limit
    (``[[[[...``) refused as :class:`json.JSONDecodeError` like any other bad JSON,
    instead of a RecursionError."""
    try:
        return json.loads(text)
    except RecursionError:
        raise json.JSONDecodeError("nested too deeply", str(text[:0]), 0) from None
