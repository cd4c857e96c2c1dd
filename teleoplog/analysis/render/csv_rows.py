"""The evaluation report as CSV (`teleoplog eval --csv`, report.csv): one row per cell."""

from __future__ import annotations

import csv
import io
from typing import Any

from teleoplog.analysis.evaluation import EvalReport
from teleoplog.analysis.motions import ALL
from teleoplog.analysis.tables import TABLE_S1_PORTIONS

STATISTICS = ("mean", "std", "median", "q1", "q3", "n")
HEADER = ("table", "group", "channel", "round_trip_s", "horizon", "condition", *STATISTICS,
          "p_value", "unit")


def _number(value: Any) -> str:
    return "" if value is None else f"{value:.6g}" if isinstance(value, float) else str(value)


def render_csv(report: EvalReport) -> str:
    """One row per cell: table, group, channel, condition and the statistics."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(HEADER)

    def row(table, group, channel, round_trip, horizon, condition, stats, unit, p=None):
        writer.writerow([table, group, channel, round_trip, horizon, condition,
                         *[_number(stats.get(c)) for c in STATISTICS], _number(p), unit])

    for group, table in report.table_s1.items():
        for channel, cells in table.items():
            for portion in TABLE_S1_PORTIONS:
                if portion in cells:
                    row("s1", group, channel, "", "", portion, cells[portion], cells["unit"])
    for group, table in report.table_s2.items():
        for channel, cells in table.items():
            for key in ("compensation", "no_compensation"):
                row("s2", group, channel, "", "", key, cells[key], cells["unit"])
    for group, rows in report.ahead.items():
        for channel, horizons in rows.items():
            for horizon, cell in horizons.items():
                for method, stats in cell["methods"].items():
                    row("ahead", group, channel, "", horizon, method, stats, cell["unit"])
                for test in cell["mann_whitney"]:
                    row("ahead_test", group, channel, "", horizon, f"{test['a']}|{test['b']}",
                        {}, "", test["p_value"])
                for test in cell.get("wilcoxon", []):
                    row("ahead_paired_test", group, channel, "", horizon,
                        f"{test['a']}|{test['b']}", {"n": test["n"]}, "", test["p_value"])
    for sweep_row in report.sweep:
        for channel, cells in sweep_row["channels"].items():
            for key in ("compensation", "no_compensation"):
                row("sweep", ALL, channel, sweep_row["round_trip_s"], "", key, cells[key],
                    cells["unit"])
    return buffer.getvalue()
