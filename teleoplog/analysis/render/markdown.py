"""The evaluation report as Markdown (`teleoplog eval --markdown`, report.md)."""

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
    ratio_text,
    recognition_line,
    replays_line,
    sweep_cells,
    wilcoxon_line,
)
from teleoplog.analysis.tables import TABLE_S1_LABELS, TABLE_S1_PORTIONS


def markdown_table_s1(table: Mapping[str, Mapping[str, Any]]) -> str:
    """Table S1 (:func:`~teleoplog.analysis.tables.table_s1`) in Markdown."""
    first = next(iter(table.values()), {})
    portions = [p for p in TABLE_S1_PORTIONS if p in first]
    lines = ["| channel | unit | " + " | ".join(TABLE_S1_LABELS[p] for p in portions) + " |",
             "|---|---|" + "---|" * len(portions)]
    for channel, row in table.items():
        unit = Unit.of(row["unit"])
        lines.append(f"| {channel} | {unit.label} | "
                     + " | ".join(Stats.of(row[p]).mean_std(unit) for p in portions) + " |")
    return "\n".join(lines)


def markdown_table_s2(table: Mapping[str, Mapping[str, Any]]) -> str:
    """Table S2 (:func:`~teleoplog.analysis.tables.table_s2`) in Markdown."""
    lines = ["| channel | unit | compensation | no compensation | ratio |",
             "|---|---|---|---|---|"]
    for channel, row in table.items():
        unit = Unit.of(row["unit"])
        lines.append(f"| {channel} | {unit.label} | "
                     f"{Stats.of(row['compensation']).mean_std(unit)} | "
                     f"{Stats.of(row['no_compensation']).mean_std(unit)} | "
                     f"{ratio_text(row.get('ratio'))} |")
    return "\n".join(lines)


def markdown_ahead(rows: Mapping[str, Any]) -> str:
    """Fig. S7/S8 in Markdown: median [q1, q3] per method, then the Mann-Whitney tests."""
    lines = []
    first = next(iter(rows.values()))
    for horizon in first:
        methods = list(first[horizon]["methods"])
        lines += [f"Point predicted {horizon} ahead: S30 error, median [q1, q3] "
                  f"({Unit.of(first[horizon]['unit']).label})", "",
                  "| channel | " + " | ".join(METHOD_LABELS[m] for m in methods) + " |",
                  "|---|" + "---|" * len(methods)]
        for channel, cells in rows.items():
            lines.append(f"| {channel} | " + " | ".join(ahead_cells(cells[horizon], methods))
                         + " |")
        lines += ["", mann_whitney_line(rows, horizon), "", wilcoxon_line(rows, horizon), ""]
    return "\n".join(lines).rstrip()


def markdown_sweep(rows: Sequence[Mapping[str, Any]]) -> str:
    """The delay sweep in Markdown."""
    lines = [f"{rows[0]['n_motions']} motions; hands in cm, postures in rad.", "",
             "| round trip (s) | hands, compensated | hands, delayed | ratio | "
             "postures, compensated | postures, delayed | ratio |",
             "|---|---|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row['round_trip_s']:.2f} | " + " | ".join(sweep_cells(row)) + " |")
    return "\n".join(lines)


def render_markdown(report: EvalReport) -> str:
    """Every table of the report in Markdown."""
    out = []
    for group, table in report.table_s1.items():
        out += [f"### Table S1 ({group})", "", markdown_table_s1(table), "",
                recognition_line(report.recognition.get(group, {})), ""]
    for group, table in report.table_s2.items():
        out += [f"### Table S2 ({group}), {delay_label(report.config)}", "",
                markdown_table_s2(table), "", replays_line(report.replays.get(group, {})),
                ""]
    for group, rows in report.ahead.items():
        out += [f"### Prediction ahead, Fig. S7/S8 ({group})", "", markdown_ahead(rows), ""]
    if report.sweep:
        out += ["### Delay sweep", "", markdown_sweep(report.sweep), ""]
    out += [f"- note: {n}" for n in report.notes]
    out += [f"- figure: `{f}`" for f in report.figures]
    return "\n".join(out).rstrip() + "\n"
