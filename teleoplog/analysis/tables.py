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


def _scaled(stats: Mapping[str, Any], scale: float, digits: int) -> str:
    if stats.get("mean") is None:
        return "-"
    return f"{stats['mean'] * scale:.{digits}f}±{stats['std'] * scale:.{digits}f}"


def _unit_scale(unit: str) -> tuple[float, str, int]:
    """Cartesian channels in cm (2 decimals), postures in rad (3 decimals), as the paper."""
    return (100.0, "cm", 2) if unit == "m" else (1.0, "rad", 3)


def format_table_s1(table: Mapping[str, Mapping[str, Any]], title: str = "") -> str:
    """Text rendering of :func:`table_s1`: Cartesian channels in cm, postures in rad."""
    lines = [title] if title else []
    first = next(iter(table.values()), {})
    portions = [p for p in TABLE_S1_PORTIONS if p in first]
    lines.append(f"{'channel':<16} {'unit':>4} " + " ".join(f"{TABLE_S1_LABELS[p]:>15}"
                                                           for p in portions))
    for channel, row in table.items():
        scale, unit, digits = _unit_scale(row["unit"])
        lines.append(f"{channel:<16} {unit:>4} "
                     + " ".join(f"{_scaled(row[p], scale, digits):>15}" for p in portions))
    return "\n".join(lines)


def markdown_table_s1(table: Mapping[str, Mapping[str, Any]]) -> str:
    """Markdown rendering of :func:`table_s1`."""
    first = next(iter(table.values()), {})
    portions = [p for p in TABLE_S1_PORTIONS if p in first]
    lines = ["| channel | unit | " + " | ".join(TABLE_S1_LABELS[p] for p in portions) + " |",
             "|---|---|" + "---|" * len(portions)]
    for channel, row in table.items():
        scale, unit, digits = _unit_scale(row["unit"])
        lines.append(f"| {channel} | {unit} | "
                     + " | ".join(_scaled(row[p], scale, digits) for p in portions) + " |")
    return "\n".join(lines)


def markdown_table_s2(table: Mapping[str, Mapping[str, Any]]) -> str:
    """Markdown rendering of :func:`table_s2`."""
    lines = ["| channel | unit | compensation | no compensation | ratio |",
             "|---|---|---|---|---|"]
    for channel, row in table.items():
        scale, unit, digits = _unit_scale(row["unit"])
        ratio = row.get("ratio")
        ratio_text = f"{ratio:.2f}" if ratio is not None and np.isfinite(ratio) else "-"
        lines.append(f"| {channel} | {unit} | {_scaled(row['compensation'], scale, digits)} | "
                     f"{_scaled(row['no_compensation'], scale, digits)} | {ratio_text} |")
    return "\n".join(lines)
