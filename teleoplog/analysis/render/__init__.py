"""Renderers of the evaluation report, one per format, kept out of the numerical modules.

:mod:`~teleoplog.analysis.evaluation` computes an :class:`EvalReport` (and its JSON form,
:meth:`EvalReport.to_json`); these modules only show it: :func:`render_text`,
:func:`render_markdown`, :func:`render_csv`, over the typed cells of :mod:`.cells`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from teleoplog import strict_json
from teleoplog.analysis.evaluation import EvalReport
from teleoplog.analysis.render.csv_rows import render_csv
from teleoplog.analysis.render.markdown import render_markdown
from teleoplog.analysis.render.text import render_text
from teleoplog.files.atomic import write_text_atomically


def render_json(report: EvalReport) -> str:
    """The report's JSON form (strict: no NaN), indented."""
    return strict_json.dumps(report.to_json(), indent=1)


RENDERERS: dict[str, Callable[[EvalReport], str]] = {
    "text": render_text, "markdown": render_markdown, "csv": render_csv, "json": render_json,
}
"""The renderer of each output format."""


def write_report(report: EvalReport, out_dir: Path) -> list[Path]:
    """report.json, report.md and report.csv under ``out_dir`` (each written atomically)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in (("report.json", render_json(report) + "\n"),
                       ("report.md", render_markdown(report)),
                       ("report.csv", render_csv(report))):
        path = out_dir / name
        write_text_atomically(path, text)
        written.append(path)
    return written


__all__ = ["RENDERERS", "render_csv", "render_json", "render_markdown", "render_text",
           "write_report"]
