"""The paper's Table S2 from replay summaries: feedback RMS, compensated vs not."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from teleoplog.channels import is_cartesian
from teleoplog.errors import ConfigError


def _stats(values: Sequence[float]) -> dict[str, float]:
    array = np.asarray(values, dtype=np.float64)
    return {"mean": float(np.nanmean(array)), "std": float(np.nanstd(array)),
            "n": int(np.isfinite(array).sum())}


def table_s2(compensated: Sequence[Mapping[str, Any]], delayed: Sequence[Mapping[str, Any]],
             channels: Sequence[str], key: str = "feedback_rms") -> dict[str, dict[str, Any]]:
    """Per channel: mean +- std over motions of the feedback RMS with and without compensation.

    ``key`` is the replay summary's figure: ``feedback_rms`` (against the non-delayed
    trajectory, as in the paper) or ``feedback_rms_vs_operator``. The summaries'
    ``feedback_rms`` must all be against the same trajectory (``feedback_reference``: the
    robot without delay, or the operator's stream when the non-delayed pass was skipped).
    """
    if key == "feedback_rms":
        references = {s.get("feedback_reference") for s in (*compensated, *delayed)}
        if len(references) > 1:
            raise ConfigError("the summaries' feedback_rms are against different trajectories "
                              f"({', '.join(sorted(str(r) for r in references))}); replay "
                              "them all with (or all without) the non-delayed pass")
    table = {}
    for channel in channels:
        with_c = _stats([s[key][channel] for s in compensated])
        without = _stats([s[key][channel] for s in delayed])
        ratio = with_c["mean"] / without["mean"] if without["mean"] > 0 else float("nan")
        table[channel] = {"compensation": with_c, "no_compensation": without, "ratio": ratio,
                          "unit": "m" if is_cartesian(channel) else "rad"}
    return table


TABLE_S1_PORTIONS = ("no_obs", "recognition", "quarter", "half")
TABLE_S1_LABELS = {"no_obs": "no obs", "recognition": "recognition",
                   "quarter": "1/4 motion", "half": "1/2 motion"}


def table_s1(per_motion: Sequence[Mapping[str, Mapping[str, float]]],
             channels: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Per channel: mean +- std over motions of the prediction RMS after each portion.

    ``per_motion[i][portion][channel]`` is motion i's RMS (m or rad); a portion missing
    for a motion (too short to predict anything after it) is left out of its statistics.
    """
    portions = [p for p in TABLE_S1_PORTIONS if any(p in m for m in per_motion)]
    table = {}
    for channel in channels:
        row: dict[str, Any] = {}
        for portion in portions:
            values = [m[portion][channel] for m in per_motion if portion in m]
            row[portion] = _stats(values) if values else {"mean": None, "std": None, "n": 0}
        row["unit"] = "m" if is_cartesian(channel) else "rad"
        table[channel] = row
    return table
