"""PNG figures of the evaluation: the Fig. S7/S8 boxplots and the delay sweep.

Plotting needs matplotlib (optional): without it :func:`plotting_available` is False and
the callers skip the figures with :data:`MATPLOTLIB_MISSING` as a note.
"""

from __future__ import annotations

import importlib.util
import io
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.analysis.ahead import METHOD_LABELS, AheadErrors, horizon_key
from teleoplog.files.atomic import write_bytes_atomically

MATPLOTLIB_MISSING = "figures skipped: matplotlib is not installed (pip install matplotlib)"
METHOD_COLOURS = {"promp": "#1f77b4", "lstm": "#ff7f0e", "constant_velocity": "#2ca02c",
                  "delayed": "#d62728"}


def plotting_available() -> bool:
    """Whether matplotlib is importable."""
    return importlib.util.find_spec("matplotlib") is not None


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(figure, path: Path) -> Path:
    """Write a PNG atomically (whole or not at all, umask honoured); no timestamps in it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    png = io.BytesIO()
    figure.savefig(png, format="png", dpi=110, metadata={"Software": None})
    write_bytes_atomically(path, png.getvalue())
    return path


def ahead_boxplot(errors: AheadErrors, path: Path, title: str | None = None) -> Path:
    """Fig. S7 / S8 (a): boxplots of the S30 error per hand coordinate and method (cm)."""
    plt = _pyplot()
    methods = [m for m in METHOD_LABELS if m in errors.errors]
    channels = errors.channels
    figure, axis = plt.subplots(figsize=(1.6 + 1.5 * len(channels), 4.2))
    width = 0.8 / len(methods)
    for j, method in enumerate(methods):
        data = []
        for c in range(len(channels)):
            values = errors.samples(method, c) * 100.0
            data.append(values[np.isfinite(values)])
        positions = np.arange(len(channels)) + (j - (len(methods) - 1) / 2) * width
        boxes = axis.boxplot(data, positions=positions, widths=width * 0.85,
                             patch_artist=True, showfliers=True,
                             flierprops={"markersize": 2})
        for box in boxes["boxes"]:
            box.set_facecolor(METHOD_COLOURS.get(method, "grey"))
            box.set_alpha(0.75)
        for median in boxes["medians"]:
            median.set_color("black")
        axis.plot([], [], color=METHOD_COLOURS.get(method, "grey"), lw=6,
                  label=METHOD_LABELS[method])
    axis.set_xticks(np.arange(len(channels)))
    axis.set_xticklabels([c.replace("_", " ") for c in channels])
    axis.set_ylabel("mean absolute error (cm), S30")
    axis.set_title(title or f"Prediction error, {horizon_key(errors.horizon_s)} ahead")
    axis.grid(axis="y", alpha=0.3)
    axis.legend(fontsize=8)
    figure.tight_layout()
    try:
        return _save(figure, path)
    finally:
        plt.close(figure)


def sweep_plot(rows: Sequence[dict[str, Any]], path: Path, title: str | None = None) -> Path:
    """Feedback error against the mean round-trip delay, compensated vs delayed."""
    plt = _pyplot()
    panels = [name for name in ("hands", "postures") if name in rows[0]]
    figure, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.8),
                                squeeze=False)
    delays = np.array([row["round_trip_s"] for row in rows])
    for axis, name in zip(axes[0], panels, strict=True):
        scale, unit = (100.0, "cm") if name == "hands" else (1.0, "rad")
        for key, label, colour in (("compensation", "compensated (ProMP)", "#1f77b4"),
                                   ("no_compensation", "delayed", "#d62728")):
            mean = np.array([row[name][key]["mean"] for row in rows], dtype=float) * scale
            std = np.array([row[name][key]["std"] for row in rows], dtype=float) * scale
            axis.plot(delays, mean, marker="o", ms=3, color=colour, label=label)
            axis.fill_between(delays, mean - std, mean + std, color=colour, alpha=0.15)
        axis.set_xlabel("mean round-trip delay (s)")
        axis.set_ylabel(f"feedback RMS error ({unit})")
        axis.set_title("hand positions" if name == "hands" else "postures")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    try:
        return _save(figure, path)
    finally:
        plt.close(figure)
