"""Turn a replay output into a Rerun recording (.rrd): the library side of `teleoplog view`."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import uuid
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("RUST_LOG", "off")  # Rerun's log lines would add lines to an error
import rerun as rr  # noqa: E402

from teleoplog.channels import CARTESIAN_CHANNELS
from teleoplog.control.robot import DEFAULT_MODEL
from teleoplog.errors import ConfigError
from teleoplog.files.atomic import AtomicFile
from teleoplog.log import topics as tp
from teleoplog.viz import entities as e
from teleoplog.viz.blueprint import build_blueprint
from teleoplog.viz.camera import camera_path, log_camera
from teleoplog.viz.overlays import (
    errors_against_ideal,
    log_channel_series,
    log_errors,
    log_points_and_trails,
)
from teleoplog.viz.predictor import log_network, log_predictor
from teleoplog.viz.replay_data import ReplayData, read_replay
from teleoplog.viz.robot import RobotScene, base_pose_from_tf, base_pose_on_ground
from teleoplog.viz.timeline import Timebase

APPLICATION_ID = "teleoplog"


@dataclass(frozen=True)
class ViewResult:
    """What :func:`write_rrd` wrote."""

    rrd: Path
    ticks: int
    robot_drawn: bool
    cameras: tuple[str, ...]
    notes: tuple[str, ...]


def default_rrd_path(replay_log: Path) -> Path:
    """``OUT.rrd`` beside ``OUT.mcap``."""
    return replay_log.with_suffix(".rrd")


def recording_id(path: Path) -> str:
    """A recording id derived from the input's bytes: the same replay opens as one recording."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return str(uuid.uuid5(uuid.NAMESPACE_URL, f"teleoplog-view:{digest}"))


def _summary_markdown(data: ReplayData, robot_note: str) -> str:
    reader_summary = data.summary
    lines = [f"# {data.path.name}", "", f"- ticks: {len(data.tick_ns)} "
             f"({(data.tick_ns[-1] - data.tick_ns[0]) / 1e9:.2f} s)"]
    modes = reader_summary.get("modes")
    if isinstance(modes, dict):
        lines.append("- modes: " + ", ".join(f"{m} {n}" for m, n in modes.items()))
    if reader_summary.get("task"):
        lines.append(f"- recognised task: {reader_summary['task']}")
    for key, label in (("feedback_rms_vs_operator", "vs the operator's stream (the plots)"),
                       ("feedback_rms", "vs the non-delayed motion (Table S2)")):
        rms = reader_summary.get(key)
        if isinstance(rms, dict):
            lines.append(f"- feedback RMS {label}: " + ", ".join(
                f"{k} {1000 * rms[k]:.1f} mm" for k in CARTESIAN_CHANNELS
                if isinstance(rms.get(k), float) and rms[k] == rms[k]))
    packets = reader_summary.get("packets")
    if isinstance(packets, dict):
        lines.append("- packets: " + ", ".join(f"{k} {v}" for k, v in packets.items()))
    lines += [f"- robot: {robot_note}", "", f"Colours: {e.COLOR_KEY}."]
    lines += [f"- note: {n}" for n in data.notes]
    return "\n".join(lines)


def _log_robot(recording: rr.RecordingStream, data: ReplayData, model: str,
               time: Timebase) -> tuple[bool, str]:
    """Draw the robot if the log has joint states; returns (drawn, a note for the summary)."""
    if data.joint_states is None or len(data.joint_states.stamps_ns) == 0:
        return False, (f"not drawn: no {tp.ROBOT_JOINT_STATES} (replayed without the IK); "
                       "the hands and CoM are drawn from the reference channels")
    scene = RobotScene(model)
    animated = {n for n in data.joint_states.names if n in scene.joints}
    if not animated:
        return False, f"not drawn: the joint states name no joint of {model}"
    scene.log_model(recording, animated)
    scene.log_joints(recording, data.joint_states, time)
    if data.frames is not None and len(data.frames.stamps_ns):
        xyz, quat = base_pose_from_tf(data.frames)
        scene.log_base(recording, data.frames.stamps_ns, xyz, quat, time)
        placed = "placed from /tf"
    else:
        xyz, quat = base_pose_on_ground(model, data.joint_states)
        scene.log_base(recording, data.joint_states.stamps_ns, xyz, quat, time)
        placed = "no /tf: placed with the soles on the ground"
    return True, f"{model}, {len(animated)} joints from {tp.ROBOT_JOINT_STATES}, {placed}"


def log_replay(recording: rr.RecordingStream, data: ReplayData,
               robot_model: str | None = None) -> ViewResult:
    """Log every view of a replay output into an open recording."""
    time = Timebase(data.tick_ns)
    # The named world frame (/tf's parent) is the 3D scene's root entity frame.
    recording.log(e.WORLD, rr.Transform3D(parent_frame=f"tf#{e.WORLD}",
                                          child_frame=e.WORLD_FRAME), static=True)
    recording.log(e.WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    model = robot_model or data.robot_model or DEFAULT_MODEL
    drawn, robot_note = _log_robot(recording, data, model, time)
    ideal = data.references["ideal"]
    for source, columns in data.references.items():
        log_points_and_trails(recording, source, columns, time)
        log_channel_series(recording, source, columns, time)
        if source in e.ERROR_SOURCES:
            log_errors(recording, source, errors_against_ideal(ideal, columns), time)
    log_network(recording, data, time)
    log_predictor(recording, data, time)
    for camera in data.cameras:
        log_camera(recording, camera, time)
    recording.log(e.NOTES, rr.TextDocument(_summary_markdown(data, robot_note),
                                           media_type=rr.MediaType.MARKDOWN), static=True)
    return ViewResult(Path(), len(data.tick_ns), drawn,
                      tuple(f"{c.side}/{c.name}" for c in data.cameras),
                      data.notes + (() if drawn else (f"robot {robot_note}",)))


def write_rrd(replay_log: Path, rrd: Path | None = None, *,
              robot_model: str | None = None) -> Path:
    """Write the Rerun recording of a replay output (default: ``OUT.rrd`` beside it).

    The file is written as a temporary ``.<rrd>.<pid>.<random>.partial`` (see
    :mod:`teleoplog.files.atomic`) and renamed when complete; on any error the partial file is
    removed and nothing is left under the final name. TeleoplogError
    (LogFormatError) for a file that is not MCAP or not a replay output.
    """
    return write_view(replay_log, rrd, robot_model=robot_model).rrd


def write_view(replay_log: Path, rrd: Path | None = None, *,
               robot_model: str | None = None) -> ViewResult:
    """:func:`write_rrd`, telling what was drawn (robot or not, cameras, notes)."""
    replay_log = Path(replay_log)
    rrd = Path(rrd) if rrd is not None else default_rrd_path(replay_log)
    if rrd.suffix.lower() != ".rrd":
        raise ConfigError(f"the recording must be a .rrd file, got {rrd.name}")
    if rrd.exists() and rrd.resolve() == replay_log.resolve():
        raise ConfigError(f"refusing to overwrite the input {replay_log} with its recording")
    data = read_replay(replay_log)
    channels = data.references["ideal"].names
    cameras = [camera_path(c) for c in data.cameras]
    _check_room(rrd)
    output = AtomicFile(rrd)
    recording = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id(replay_log),
                                   send_properties=False)
    try:
        try:
            recording.save(_rerun_path(output),
                           default_blueprint=build_blueprint(channels, cameras))
            recording.send_recording_name(replay_log.stem)
            result = log_replay(recording, data, robot_model)
            recording.flush()
        except RuntimeError as error:  # Rerun's file sink: "Failed to create file" (under
            # /proc), "File-writer thread shut down prematurely" (the disk filled up)
            raise ConfigError(f"cannot write the recording {rrd}: "
                              f"{str(error).splitlines()[0]}") from None
        recording.disconnect()
        output.commit()
    except BaseException:
        recording.disconnect()
        output.abort()
        raise
    return ViewResult(rrd, result.ticks, result.robot_drawn, result.cameras, result.notes)


MIN_FREE_BYTES = 1 << 20
"""The free space a recording's folder needs before Rerun opens the file (1 MiB): when the
disk fills before Rerun's first write, its file sink can hang in ``save`` (rerun-sdk
0.41); once it has started, a full disk is its RuntimeError, one line."""


def _check_room(rrd: Path) -> None:
    """ConfigError when the recording's folder has less than :data:`MIN_FREE_BYTES` free."""
    folder = rrd.parent if str(rrd.parent) else Path(".")
    try:
        stats = os.statvfs(folder)
    except OSError:
        return  # the folder's own error comes when the file is created
    free = stats.f_bavail * stats.f_frsize
    if free < MIN_FREE_BYTES:
        raise ConfigError(f"cannot write the recording {rrd}: {free} bytes free in {folder}, "
                          f"less than the {MIN_FREE_BYTES >> 20} MiB a recording starts with")


def _rerun_path(output: AtomicFile) -> str:
    """Where Rerun (which opens the file it writes itself, following links) writes: the
    temporary file already open, through ``/proc/self/fd`` where there is one (what its
    name points to then does not matter), else its exclusive, unique name."""
    fd_path = f"/proc/self/fd/{output.stream.fileno()}"
    return fd_path if os.path.exists(fd_path) else str(output.temporary)


def display_available() -> bool:
    """True where a viewer window can open (a desktop session, or DISPLAY/WAYLAND_DISPLAY)."""
    if sys.platform.startswith(("win", "darwin")):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer_executable() -> str:
    """The Rerun viewer that ships with rerun-sdk (beside this Python, else on PATH)."""
    beside = Path(sys.executable).parent / ("rerun.exe" if os.name == "nt" else "rerun")
    if beside.exists():
        return str(beside)
    found = shutil.which("rerun")
    if found is None:
        raise ConfigError("cannot find the Rerun viewer (`rerun`); install rerun-sdk")
    return found


def open_viewer(rrd: Path) -> subprocess.Popen:
    """Open a recording in a new Rerun viewer window (detached from this process)."""
    return subprocess.Popen([viewer_executable(), str(rrd)], stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


