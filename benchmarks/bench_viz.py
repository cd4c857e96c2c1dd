"""`teleoplog view` on a 1136-tick IK replay; columnar overlays against per-row rr.log."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import rerun as rr

from teleoplog.replay.api import replay_log
from teleoplog.replay.config import ReplayConfig
from teleoplog.viz import entities as e
from teleoplog.viz import read_replay, write_rrd
from teleoplog.viz.overlays import log_channel_series
from teleoplog.viz.timeline import Timebase

SAMPLE = Path(__file__).resolve().parents[1] / "sample_logs" / "multiple-tasks" / "test"


def _overlays_columnar(data, path: Path, rows: int) -> None:
    recording = rr.RecordingStream("bench", recording_id="columnar")
    recording.save(path)
    time_base = Timebase(data.tick_ns)
    for source, columns in data.references.items():
        cut = type(columns)(columns.stamps_ns[:rows], columns.values[:rows], columns.names,
                            columns.log_times_ns[:rows])
        log_channel_series(recording, source, cut, time_base)
    recording.flush()
    recording.disconnect()


def _overlays_per_row(data, path: Path, rows: int) -> None:
    """The same scalars, one rr.log call per channel and row."""
    recording = rr.RecordingStream("bench", recording_id="per-row")
    recording.save(path)
    time_base = Timebase(data.tick_ns)
    for source, columns in data.references.items():
        for stamp, row in zip(columns.stamps_ns[:rows].tolist(), columns.values[:rows],
                              strict=True):
            time_base.set_time(recording, stamp)
            for channel, value in zip(columns.names, row.tolist(), strict=True):
                recording.log(e.plot_path(channel, source), rr.Scalars(value))
    recording.flush()
    recording.disconnect()


def _timed(function, *args) -> float:
    start = time.perf_counter()
    function(*args)
    return time.perf_counter() - start


def run(quick: bool) -> list[dict]:
    with tempfile.TemporaryDirectory() as folder:
        replay = Path(folder) / "replay.mcap"
        replay_log(SAMPLE / "pick_low" / "0.mcap", replay, None, ReplayConfig(predictor="delayed"))
        write_rrd(replay, Path(folder) / "warm.rrd")  # imports, URDF and typestore warm
        whole = min(_timed(write_rrd, replay, Path(folder) / f"v{k}.rrd") for k in range(2))
        data = read_replay(replay)
        ticks = len(data.tick_ns)
        rows = 300 if quick else ticks
        ours = _timed(_overlays_columnar, data, Path(folder) / "c.rrd", rows)
        peer = _timed(_overlays_per_row, data, Path(folder) / "r.rrd", rows)
    return [
        {"name": f"teleoplog view, {ticks}-tick IK replay", "value": whole, "unit": "s",
         "peer": None, "speedup": None},
        {"name": f"overlay scalars, {rows} rows x 6 streams x 20", "value": ours, "unit": "s",
         "peer": "per-row rr.log", "speedup": peer / ours},
    ]
