"""The evaluation report as plain text (`teleoplog eval`'s default output)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from teleoplog.analysis.ahead import METHOD_LABELS
from teleoplog.analysis.evaluation import EvalReport
from teleoplog.analysis.render.cells import (
    Stats,
    Unit,
    ahead_cells,
    delay_label,
    mann_whitney_line,
    recognition_line,
    replays_line,
    sweep_cells,
    wilcoxon_line,
)
from teleoplog.analysis.tables import TABLE_S1_LABELS, TABLE_S1_PORTIONS


def format_table_s1(table: Mapping[str, Mapping[str, Any]], title: str = "") -> str:
    """Table S1 (:func:`~teleoplog.analysis.tables.table_s1`): cm or rad, mean±std."""
    lines = [title] if title else []
    first = next(iter(table.values()), {})
    portions = [p for p in TABLE_S1_PORTIONS if p in first]
    lines.append(f"{'channel':<16} {'unit':>4} " + " ".join(f"{TABLE_S1_LABELS[p]:>15}"
                                                           for p in portions))
    for channel, row in table.items():
        unit = Unit.of(row["unit"])
        lines.append(f"{channel:<16} {unit.label:>4} "
                     + " ".join(f"{Stats.of(row[p]).mean_std(unit):>15}" for p in portions))
    return "\n".join(lines)


def format_table_s2(table: Mapping[str, Mapping[str, Any]], title: str = "") -> str:
    """Table S2 (:func:`~teleoplog.analysis.tables.table_s2`): cm or rad, as the paper."""
    lines = [title] if title else []
    lines.append(f"{'channel':<16} {'compensation':>16} {'no compensation':>18} {'ratio':>7}")
    for channel, row in table.items():
        unit = Unit.of(row["unit"])  # its scale and label; 3 decimals in both units here
        c, d = row["compensation"], row["no_compensation"]
        scale, label = unit.scale, unit.label
        lines.append(f"{channel:<16} {c['mean'] * scale:>7.3f}±{c['std'] * scale:<6.3f}"
                     f"{label:>3} {d['mean'] * scale:>8.3f}±{d['std'] * scale:<6.3f}{label:>3}"
                     f" {row['ratio']:>7.2f}")
    return "\n".join(lines)


def format_ahead(group: str, rows: Mapping[str, Any]) -> str:
    """Fig. S7/S8 as text: median [q1, q3] per method, then the Mann-Whitney tests."""
    lines = []
    first = next(iter(rows.values()))
    for horizon in first:
        methods = list(first[horizon]["methods"])
        shown = Unit.of(first[horizon]["unit"]).label
        lines.append(f"Fig. S7/S8 ({group}): S30 error of the point predicted {horizon} "
                     f"ahead, median [q1, q3] ({shown})")
        lines.append(f"{'channel':<12}" + "".join(f"{METHOD_LABELS[m]:>24}" for m in methods))
        for channel, cells in rows.items():
            texts = ahead_cells(cells[horizon], methods)
            lines.append(f"{channel:<12}" + "".join(f"{t:>24}" for t in texts))
        lines.append(mann_whitney_line(rows, horizon))
        lines.append(wilcoxon_line(rows, horizon))
    return "\n".join(lines)


def format_sweep(rows: Sequence[Mapping[str, Any]]) -> str:
    """The delay sweep as text."""
    lines = [f"Delay sweep ({rows[0]['n_motions']} motions): feedback RMS, hands (cm) and "
             f"postures (rad), compensated vs delayed",
             f"{'round trip':>10} {'hands comp':>13} {'hands delayed':>14} {'ratio':>6} "
             f"{'post. comp':>13} {'post. delayed':>14} {'ratio':>6}"]
    for row in rows:
        c = sweep_cells(row)
        lines.append(f"{row['round_trip_s']:>9.2f}s {c[0]:>13} {c[1]:>14} {c[2]:>6} "
                     f"{c[3]:>13} {c[4]:>14} {c[5]:>6}")
    return "\n".join(lines)


def render_text(report: EvalReport) -> str:
    """Every table of the report as plain text (Cartesian channels in cm, postures in rad)."""
    out = []
    for group, table in report.table_s1.items():
        out.append(format_table_s1(table, f"Table S1 ({group}): prediction RMS after "
                                          f"observing part of the motion"))
        out.append(recognition_line(report.recognition.get(group, {})))
        out.append("")
    for group, table in report.table_s2.items():
        out.append(format_table_s2(table, f"Table S2 ({group}): feedback RMS against the "
                                          f"non-delayed motion, {delay_label(report.config)}"))
        out.append(replays_line(report.replays.get(group, {})))
        out.append("")
    for group, rows in report.ahead.items():
        out.append(format_ahead(group, rows))
        out.append("")
    if report.sweep:
        out.append(format_sweep(report.sweep))
        out.append("")
    out.extend(f"note: {n}" for n in report.notes)
    out.extend(f"figure: {f}" for f in report.figures)
    return "\n".join(out).rstrip() + "\n"


__all__ = ["format_ahead", "format_sweep", "format_table_s1", "format_table_s2", "render_text"]
