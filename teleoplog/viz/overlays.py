"""The reference streams drawn over each other: 3D points and trails, per-channel plots, errors.

Streams (docs/log-format.md): the operator's ideal reference y(t) (ground truth), the
delayed observation y(t - tau_f) the robot has, the raw prediction y_hat(t + tau_b)
(S26), the blended reference the controller tracks (S27/S29), what the robot achieved,
and the feedback the operator sees (the achieved state after the backward delay, S7).
Every stream is logged at its own stamps, columnar (one ``send_columns`` per entity).
"""

from __future__ import annotations

import numpy as np
import rerun as rr

from teleoplog.analysis.metrics import interpolate_rows
from teleoplog.log import Columns
from teleoplog.timebase import NS_PER_S
from teleoplog.viz import entities as e
from teleoplog.viz.timeline import Timebase

TRAIL_S = 1.0
"""How much recent history a trail shows."""
TRAIL_POINTS = 26
"""At most this many points per trail (the history is subsampled)."""
HAND_RADIUS_M = 0.018
COM_RADIUS_M = 0.025


def _finite_rows(columns: Columns) -> Columns:
    keep = np.all(np.isfinite(columns.values), axis=1)
    if keep.all():
        return columns
    return Columns(columns.stamps_ns[keep], columns.values[keep], columns.names,
                   columns.log_times_ns[keep])


def body_positions(columns: Columns) -> np.ndarray:
    """[T, 3 bodies, 3] world positions of the hands and the CoM's ground projection."""
    rows = []
    for x, y, z in e.BODY_POINTS.values():
        xy = columns.select([x, y])
        height = columns.column(z) if z is not None else np.zeros(len(xy))
        rows.append(np.column_stack([xy, height]))
    return np.stack(rows, axis=1)


def trail_indices(stamps_ns: np.ndarray, window_s: float = TRAIL_S,
                  max_points: int = TRAIL_POINTS) -> np.ndarray:
    """For each row, the rows of its trail, oldest first: ``index[T, K]``.

    Row i's trail holds every ``stride``-th row within ``window_s`` before it, ending at
    row i itself. Every trail has K points: where the history is shorter (the start, or
    after a gap) the oldest row in the window is repeated, which draws nothing more.
    """
    n = len(stamps_ns)
    if n == 0:
        return np.zeros((0, max_points), np.intp)
    period = float(np.median(np.diff(stamps_ns))) if n > 1 else 1.0
    span = max(1, int(round(window_s * NS_PER_S / max(period, 1.0))))
    stride = max(1, int(np.ceil(span / (max_points - 1))))
    offsets = stride * np.arange(max_points - 1, -1, -1)
    index = np.arange(n)[:, None] - offsets[None, :]
    clipped = np.clip(index, 0, n - 1)
    valid = (index >= 0) & (stamps_ns[:, None] - stamps_ns[clipped] <= int(window_s * NS_PER_S))
    oldest = clipped[np.arange(n), np.argmax(valid, axis=1)]  # the last column is always valid
    return np.where(valid, clipped, oldest[:, None])


def log_points_and_trails(recording: rr.RecordingStream, source: str, columns: Columns,
                          time: Timebase) -> None:
    """The hands and the CoM of one stream: current points, and a trail of recent history."""
    columns = _finite_rows(columns)
    n = len(columns.stamps_ns)
    if n == 0:
        return
    positions = body_positions(columns)  # [T, B, 3]
    bodies = len(e.BODY_POINTS)
    color = e.SOURCE_COLORS[source]
    radii = [HAND_RADIUS_M if b != "com" else COM_RADIUS_M for b in e.BODY_POINTS]
    indexes = time.indexes(columns.stamps_ns)
    recording.log(f"{e.POINTS}/{source}", rr.Points3D.from_fields(
        colors=[color], radii=radii, labels=[f"{b} {source}" for b in e.BODY_POINTS],
        show_labels=False), static=True)
    recording.send_columns(f"{e.POINTS}/{source}", indexes=indexes, columns=rr.Points3D.columns(
        positions=positions.reshape(-1, 3)).partition([bodies] * n))
    index = trail_indices(columns.stamps_ns)  # [T, K]
    strips = positions[index].transpose(0, 2, 1, 3).reshape(n * bodies, index.shape[1], 3)
    recording.log(f"{e.TRAILS}/{source}", rr.LineStrips3D.from_fields(
        colors=[color], radii=[0.004]), static=True)
    recording.send_columns(f"{e.TRAILS}/{source}", indexes=indexes, columns=rr.LineStrips3D.columns(
        strips=strips).partition([bodies] * n))


def _series_style(recording: rr.RecordingStream, path: str, source: str, width: float) -> None:
    recording.log(path, rr.SeriesLines(colors=[e.SOURCE_COLORS[source]], names=[source],
                                       widths=[width]), static=True)


def log_channel_series(recording: rr.RecordingStream, source: str, columns: Columns,
                       time: Timebase) -> None:
    """One scalar series per channel of one stream, one row per message."""
    columns = _finite_rows(columns)
    if len(columns.stamps_ns) == 0:
        return
    indexes = time.indexes(columns.stamps_ns)
    width = 2.5 if source == "ideal" else 1.5
    for j, channel in enumerate(columns.names):
        path = e.plot_path(channel, source)
        _series_style(recording, path, source, width)
        recording.send_columns(path, indexes=indexes,
                               columns=rr.Scalars.columns(scalars=columns.values[:, j]))


def errors_against_ideal(ideal: Columns, seen: Columns) -> Columns:
    """``seen`` minus the ideal reference interpolated at its stamps, where the ideal exists.

    For the feedback this is what the operator sees against what the operator does at the
    same instant (the summary's ``feedback_rms_vs_operator``; with the IK, Table S2's
    ``feedback_rms`` compares with the robot's motion without delay, ``/robot/undelayed``).
    """
    seen = _finite_rows(seen)
    inside = (seen.stamps_ns >= ideal.stamps_ns[0]) & (seen.stamps_ns <= ideal.stamps_ns[-1])
    stamps = seen.stamps_ns[inside]
    if len(stamps) == 0:
        return Columns(stamps, np.zeros((0, len(seen.names))), seen.names, stamps)
    truth = interpolate_rows(ideal.stamps_ns, ideal.select(seen.names), stamps)
    return Columns(stamps, seen.values[inside] - truth, seen.names, seen.log_times_ns[inside])


def log_errors(recording: rr.RecordingStream, source: str, errors: Columns,
               time: Timebase) -> None:
    """Per-channel errors of one stream, plus the distance error of each hand and the CoM."""
    if len(errors.stamps_ns) == 0:
        return
    indexes = time.indexes(errors.stamps_ns)
    for j, channel in enumerate(errors.names):
        path = e.error_path(channel, source)
        _series_style(recording, path, source, 1.5)
        recording.send_columns(path, indexes=indexes,
                               columns=rr.Scalars.columns(scalars=errors.values[:, j]))
    distances = np.linalg.norm(body_positions(errors), axis=2)  # [T, B]
    for b, body in enumerate(e.BODY_POINTS):
        path = e.error_path(f"{body}_distance", source)
        _series_style(recording, path, source, 1.5)
        recording.send_columns(path, indexes=indexes,
                               columns=rr.Scalars.columns(scalars=distances[:, b]))
