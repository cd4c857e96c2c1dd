"""Camera frames of a replay as encoded images: the robot's (at capture time) and the
operator's view of them (at display time, after the backward delay and jitter buffer, S7)."""

from __future__ import annotations

import rerun as rr

from teleoplog.viz import entities as e
from teleoplog.viz.replay_data import CameraStream
from teleoplog.viz.timeline import Timebase


def media_type(image_format: str) -> str:
    """The MIME type of a sensor_msgs/CompressedImage ``format`` ('jpeg', 'png', 'rgb8; jpeg
    compressed bgr8'...)."""
    return "image/png" if "png" in image_format.lower() else "image/jpeg"


def camera_path(camera: CameraStream) -> str:
    """The entity of one camera's frames."""
    return f"{e.CAMERAS}/{camera.side}/{camera.name}"


def log_camera(recording: rr.RecordingStream, camera: CameraStream, time: Timebase) -> None:
    """Every frame of one camera, columnar, at its stamps."""
    if not camera.frames:
        return
    recording.send_columns(camera_path(camera), indexes=time.indexes(camera.stamps_ns),
                           columns=rr.EncodedImage.columns(
                               blob=list(camera.frames),
                               media_type=[media_type(f) for f in camera.formats]))
