"""The predictor's state and the network over time: delays, mode, task, beta, alpha.

- tau_f per packet (S8): receive - send of every packet of /robot/received;
- tau_b (S9): the backward delay the robot anticipates, per tick;
- mode and recognised task: state lanes (``StateChange``) and a text log of changes;
- beta per channel (S28), alpha (S18), and the S17 distance to each task, per tick.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from teleoplog.viz import entities as e
from teleoplog.viz.replay_data import ReplayData
from teleoplog.viz.timeline import Timebase

MODES: tuple[str, ...] = ("idle", "delayed", "recognising", "prescient", "fallback")
"""The predictor's modes (PredictorState.msg), in the order of their numeric code."""

TAU_F = f"{e.NETWORK}/tau_f"
TAU_B = f"{e.NETWORK}/tau_b"
MODE = f"{e.PREDICTOR}/mode"
MODE_CODE = f"{e.PREDICTOR}/mode_code"
TASK = f"{e.PREDICTOR}/task"
LOG = f"{e.PREDICTOR}/log"
BETA = f"{e.PREDICTOR}/beta"
ALPHA = f"{e.PREDICTOR}/alpha"
TASK_DISTANCES = f"{e.PREDICTOR}/task_distance"


def changes(values: Sequence[str]) -> np.ndarray:
    """Indices where a sequence of labels takes a new value (the first one included)."""
    if not values:
        return np.zeros(0, np.intp)
    labels = np.asarray(values, dtype=object)
    return np.flatnonzero(np.concatenate(([True], labels[1:] != labels[:-1])))


def _multi_series(recording: rr.RecordingStream, path: str, names: Sequence[str],
                  stamps_ns: np.ndarray, values: np.ndarray, time: Timebase) -> None:
    """A scalar entity with one named line per column; rows with a NaN are left out."""
    keep = np.all(np.isfinite(values), axis=1)
    if not keep.any() or not names:
        return
    recording.log(path, rr.SeriesLines(names=list(names)), static=True)
    recording.send_columns(path, indexes=time.indexes(stamps_ns[keep]), columns=rr.Scalars.columns(
        scalars=values[keep].reshape(-1)).partition([len(names)] * int(keep.sum())))


def log_network(recording: rr.RecordingStream, data: ReplayData, time: Timebase) -> None:
    """tau_f of every received packet (points) and tau_b per tick (line), in seconds."""
    if len(data.packets_receive_ns):
        recording.log(TAU_F, rr.SeriesPoints(names=["tau_f per packet (receive - send)"],
                                             colors=[(230, 60, 50)], marker_sizes=[2.0]),
                      static=True)
        recording.send_columns(TAU_F, indexes=time.indexes(data.packets_receive_ns),
                               columns=rr.Scalars.columns(scalars=data.tau_f_per_packet_s))
    trace = data.predictor
    recording.log(TAU_B, rr.SeriesLines(names=["tau_b (anticipated backward delay)"],
                                        colors=[(60, 130, 240)], widths=[2.0]), static=True)
    recording.send_columns(TAU_B, indexes=time.indexes(trace.stamps_ns),
                           columns=rr.Scalars.columns(scalars=trace.tau_b_s))


def log_predictor(recording: rr.RecordingStream, data: ReplayData, time: Timebase) -> None:
    """Mode and task lanes, a text log of their changes, beta, alpha and task distances."""
    trace = data.predictor
    stamps = trace.stamps_ns
    mode_at = changes(trace.modes)
    recording.send_columns(MODE, indexes=time.indexes(stamps[mode_at]),
                           columns=rr.StateChange.columns(state=[trace.modes[i] for i in mode_at]))
    codes = np.array([MODES.index(m) if m in MODES else len(MODES) for m in trace.modes], float)
    recording.log(MODE_CODE, rr.SeriesLines(names=["mode (" + ", ".join(
        f"{i} {m}" for i, m in enumerate(MODES)) + ")"], widths=[2.0]), static=True)
    recording.send_columns(MODE_CODE, indexes=time.indexes(stamps),
                           columns=rr.Scalars.columns(scalars=codes))
    task_at = changes(trace.tasks)
    recording.send_columns(TASK, indexes=time.indexes(stamps[task_at]),
                           columns=rr.StateChange.columns(state=[trace.tasks[i] for i in task_at]))
    events = sorted(set(mode_at.tolist()) | set(task_at.tolist()))
    texts = [f"mode {trace.modes[i]}" + (f", task {trace.tasks[i]}" if trace.tasks[i] else "")
             for i in events]
    levels = ["WARN" if trace.modes[i] == "fallback" else "INFO" for i in events]
    recording.send_columns(LOG, indexes=time.indexes(stamps[events]),
                           columns=rr.TextLog.columns(text=texts, level=levels))
    _multi_series(recording, BETA, trace.beta_names, stamps, trace.beta, time)
    _multi_series(recording, ALPHA, ["alpha (S18 time modulation)"], stamps,
                  trace.alpha[:, None], time)
    _multi_series(recording, TASK_DISTANCES, trace.task_names, stamps, trace.task_distances, time)
