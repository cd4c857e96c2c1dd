"""The paper's Table S2 from replay summaries: feedback RMS, compensated vs not."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from teleoplog.channels import is_cartesian


def _stats(values: Sequence[float]) -> dict[str, float]:
    array = np.asarray(values, dtype=np.float64)
    return {"mean": float(np.nanmean(array)), "std": float(np.nanstd(array)),
            "n": int(np.isfinite(array).sum())}


def table_s2(compensated: Sequence[Mapping[str, Any]], delayed: Sequence[Mapping[str, Any]],
             channels: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Per channel: mean +- std over motions of the feedback RMS with and without compensation."""
    table = {}
    for channel in channels:
        with_c = _stats([s["feedback_rms"][channel] for s in compensated])
        without = _stats([s["feedback_rms"][channel] for s in delayed])
        ratio = with_c["mean"] / without["mean"] if without["mean"] > 0 else float("nan")
        table[channel] = {"compensation": with_c, "no_compensation": without, "ratio": ratio,
                          "unit": "m" if is_cartesian(channel) else "rad"}
    return table


def format_table_s2(table: Mapping[str, Mapping[str, Any]], title: str = "") -> str:
    """Text rendering: Cartesian channels in cm, postures in rad, as in the paper."""
    lines = [title] if title else []
    lines.append(f"{'channel':<16} {'compensation':>16} {'no compensation':>18} {'ratio':>7}")
    for channel, row in table.items():
        scale, unit = (100.0, "cm") if row["unit"] == "m" else (1.0, "rad")
        c, d = row["compensation"], row["no_compensation"]
        lines.append(f"{channel:<16} {c['mean'] * scale:>7.3f}±{c['std'] * scale:<6.3f}{unit:>3}"
                     f" {d['mean'] * scale:>8.3f}±{d['std'] * scale:<6.3f}{unit:>3}"
                     f" {row['ratio']:>7.2f}")
    return "\n".join(lines)
