"""The typed cells of the evaluation's tables and their formatting, shared by every format.

A table cell is a statistics record (mean, std, median, quartiles, count) in the SI unit
of its channel; :class:`Stats` reads one from the report, :class:`Unit` shows it as the
paper does (Cartesian channels in cm with 2 decimals, postures in rad with 3).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from teleoplog.analysis.ahead import METHOD_LABELS
from teleoplog.analysis.tables import TABLE_S1_LABELS


@dataclass(frozen=True)
class Unit:
    """How a channel's values are shown: ``scale`` from SI, ``label``, ``digits``."""

    scale: float
    label: str
    digits: int

    @classmethod
    def of(cls, si_unit: str) -> Unit:
        """Cartesian channels ("m") in cm, 2 decimals; postures ("rad") in rad, 3."""
        return cls(100.0, "cm", 2) if si_unit == "m" else cls(1.0, "rad", 3)

    def value(self, value: float | None) -> str:
        """One value, or "-" when there is none."""
        return "-" if value is None else f"{value * self.scale:.{self.digits}f}"


@dataclass(frozen=True)
class Stats:
    """One table cell: statistics over motions, in the channel's SI unit (None: no data)."""

    mean: float | None = None
    std: float | None = None
    median: float | None = None
    q1: float | None = None
    q3: float | None = None
    n: int = 0

    @classmethod
    def of(cls, cell: Mapping[str, Any] | None) -> Stats:
        """The statistics of a report's cell (its other keys are ignored)."""
        if not cell:
            return cls()
        return cls(**{f.name: cell[f.name] for f in fields(cls) if f.name in cell})

    def mean_std(self, unit: Unit) -> str:
        """``mean±std``, or "-" without a mean."""
        if self.mean is None:
            return "-"
        return f"{unit.value(self.mean)}±{unit.value(self.std)}"

    def quartiles(self, unit: Unit) -> str:
        """``median [q1, q3]``."""
        return f"{unit.value(self.median)} [{unit.value(self.q1)}, {unit.value(self.q3)}]"


def ratio_text(ratio: float | None) -> str:
    """A compensated / delayed ratio, 2 decimals, or "-"."""
    return f"{ratio:.2f}" if ratio is not None and np.isfinite(ratio) else "-"


def p_text(value: float | None) -> str:
    """A p-value, 2 significant digits, or "-"."""
    return "-" if value is None else f"{value:.2g}"


def recognition_line(accuracy: Mapping[str, Any]) -> str:
    """How often the task was recognised, per Table S1 portion."""
    if not accuracy:
        return ""
    parts = [f"{TABLE_S1_LABELS[p]} {a['correct']}/{a['n']}" for p, a in accuracy.items()]
    return "task recognised correctly: " + ", ".join(parts)


def replays_line(replays: Mapping[str, Any]) -> str:
    """What the compensated replays did: ticks by predictor mode, main task right."""
    if not replays:
        return ""
    shares = ", ".join(f"{mode} {100 * share:.0f}%"
                       for mode, share in replays["mode_share"].items())
    return (f"compensated replays: ticks by predictor mode {shares}; main task right in "
            f"{replays['task_correct']}/{replays['n']}")


def mann_whitney_line(rows: Mapping[str, Any], horizon: str) -> str:
    """The Mann-Whitney U tests of a horizon on the pooled channels, in one line."""
    pooled = list(rows)[-1]
    return f"Mann-Whitney U ({pooled}, two-sided): " + "; ".join(
        f"{METHOD_LABELS[t['a']]} vs {METHOD_LABELS[t['b']]} p = {p_text(t['p_value'])}"
        + (f" (lower: {METHOD_LABELS[t['better']]})" if t.get("better") in METHOD_LABELS
           else "")
        for t in rows[pooled][horizon]["mann_whitney"])


def wilcoxon_line(rows: Mapping[str, Any], horizon: str) -> str:
    """The paired Wilcoxon signed-rank tests of a horizon on the pooled channels ("" when
    the report has none)."""
    pooled = list(rows)[-1]
    tests = rows[pooled][horizon].get("wilcoxon")
    if not tests:
        return ""
    seeds = (", LSTM seeds averaged" if any("lstm" in (t["a"], t["b"]) for t in tests)
             else "")
    return (f"Wilcoxon signed-rank ({pooled}, two-sided, paired by trajectory and "
            f"coordinate{seeds}): " + "; ".join(
                f"{METHOD_LABELS[t['a']]} vs {METHOD_LABELS[t['b']]} p = {p_text(t['p_value'])}"
                f" (n = {t['n']})"
                + (f" (lower: {METHOD_LABELS[t['better']]})" if t.get("better") in METHOD_LABELS
                   else "")
                for t in tests))


def ahead_cells(cell: Mapping[str, Any], methods: Sequence[str]) -> list[str]:
    """One channel's ``median [q1, q3]`` per method at one horizon."""
    unit = Unit.of(cell["unit"])
    return [Stats.of(cell["methods"][m]).quartiles(unit) for m in methods]


def sweep_cells(row: Mapping[str, Any]) -> list[str]:
    """One round trip of the sweep: hands and postures, compensated, delayed, ratio."""
    cells = []
    for name, unit in (("hands", Unit.of("m")), ("postures", Unit.of("rad"))):
        if name not in row:
            cells += ["-", "-", "-"]
            continue
        part = row[name]
        cells += [Stats.of(part[key]).mean_std(unit) for key in ("compensation",
                                                                 "no_compensation")]
        cells.append("-" if part["ratio"] is None else f"{part['ratio']:.2f}")
    return cells


def delay_label(config: Mapping[str, Any]) -> str:
    """The Table S2 delays of a report's configuration record."""
    replay = config.get("eval", {}).get("replay", {})
    forward = replay.get("delays_from") or replay.get("forward_delay")
    return f"forward delay {forward}, backward {replay.get('backward_delay_s')} s"
