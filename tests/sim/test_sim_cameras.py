"""The head and third-person cameras, their encoding, and the fallback without EGL."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.sim import CameraConfig, RobotSimulator, SimConfig
from teleoplog.sim.cameras import rendering_unavailable_reason
from teleoplog.sim.encoding import decode_frame, encode_frame, encode_png

REASON = rendering_unavailable_reason()
needs_rendering = pytest.mark.skipif(REASON is not None, reason=f"no offscreen GL: {REASON}")


@needs_rendering
def test_frames_are_small_rgb_images_with_content(simulator):
    frames = simulator.render_cameras()
    assert set(frames) == {"head", "third_person"}
    for name, frame in frames.items():
        assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8, name
        assert frame.std() > 10.0, name  # not a uniform image
        assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 50, name


@needs_rendering
def test_frames_change_when_the_robot_moves(simulator):
    before = simulator.render_cameras()
    again = simulator.render_cameras()
    for name in before:
        np.testing.assert_array_equal(before[name], again[name])  # same state, same image
    command = {"neck_pitch": 0.35, "neck_yaw": 0.6, "torso_yaw": 0.5,
               "l_shoulder_pitch": -1.2, "r_shoulder_pitch": -1.2}
    for _ in range(100):
        simulator.step(np.array(list(command.values())), list(command))
    after = simulator.render_cameras()
    for name in before:
        difference = np.abs(after[name].astype(int) - before[name].astype(int))
        assert difference.mean() > 2.0, name


def test_the_head_camera_looks_forward_and_turns_with_the_head(simulator):
    camera = simulator.model.camera("head").id

    def optical_axis() -> np.ndarray:
        return -simulator.data.cam_xmat[camera].reshape(3, 3)[:, 2]  # cameras look along -z

    axis = optical_axis()
    assert axis[0] > 0.98  # world x: forward
    assert simulator.data.cam_xmat[camera].reshape(3, 3)[2, 1] > 0.98  # image up is world up
    for _ in range(80):
        simulator.step(np.array([0.5]), ["neck_yaw"])
    axis = optical_axis()
    assert np.arctan2(axis[1], axis[0]) == pytest.approx(0.5, abs=0.05)  # turned left


@needs_rendering
def test_the_head_camera_sees_sky_above_and_floor_below(simulator):
    frame = simulator.render_cameras()["head"].astype(int)
    sky, floor = frame[:10], frame[-20:]
    assert sky[..., 2].mean() > sky[..., 0].mean() + 20  # blue sky
    assert sky.std(axis=(0, 1)).max() < 10  # a smooth gradient
    assert floor.std(axis=(0, 1)).min() > 30  # the checker floor has contrast


def test_camera_size_can_be_chosen_within_the_framebuffer():
    sim = RobotSimulator(SimConfig(cameras=CameraConfig(width=64, height=48)))
    sim.reset()
    frames = sim.render_cameras()
    if REASON is None:
        assert frames["head"].shape == (48, 64, 3)
    else:
        assert frames == {} and not sim.cameras_available
    sim.close()
    with pytest.raises(ConfigError):
        CameraConfig(width=4000)
    with pytest.raises(ConfigError):
        CameraConfig(rate_hz=0.0)
    with pytest.raises(ConfigError):
        CameraConfig(image_format="gif")


def test_png_encoding_is_lossless():
    rng = np.random.default_rng(3)
    frame = rng.integers(0, 256, size=(30, 40, 3), dtype=np.uint8)
    data = encode_png(frame)
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    np.testing.assert_array_equal(decode_frame(data), frame)
    data, image_format = encode_frame(frame, "png")
    assert image_format == "png"
    np.testing.assert_array_equal(decode_frame(data), frame)


def test_jpeg_encoding_is_close_to_the_frame():
    y, x = np.mgrid[0:60, 0:80]
    frame = np.stack([x * 3, y * 4, (x + y) * 2], -1).astype(np.uint8)
    data, image_format = encode_frame(frame, "jpeg", quality=90)
    assert image_format == "jpeg" and data[:2] == b"\xff\xd8"
    decoded = decode_frame(data)
    assert decoded.shape == frame.shape
    assert np.abs(decoded.astype(int) - frame.astype(int)).mean() < 3.0
    with pytest.raises(ConfigError):
        encode_frame(np.zeros((4, 4), np.uint8))


def test_without_egl_cameras_are_skipped_with_a_warning_and_physics_still_runs(tmp_path):
    """Broken stand-ins for the GL libraries make EGL fail in a child process."""
    for name in ("libEGL.so.1", "libEGL.so", "libGL.so.1", "libOpenGL.so.0", "libGLX.so.0"):
        (tmp_path / name).write_bytes(b"")
    script = textwrap.dedent("""
        import warnings
        import numpy as np
        from teleoplog.sim import CamerasUnavailable, RobotSimulator, SimConfig, CONTROLLED_JOINTS
        from teleoplog.sim.joints import home_vector
        sim = RobotSimulator(SimConfig())
        sim.reset()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            available = sim.cameras_available
        assert not available
        assert any(issubclass(w.category, CamerasUnavailable) for w in caught), caught
        assert sim.render_cameras() == {}
        state = sim.step(home_vector(), CONTROLLED_JOINTS)
        assert not state.fallen
        print("REASON:", sim.cameras_unavailable_reason)
    """)
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, LD_LIBRARY_PATH=str(tmp_path), MUJOCO_GL="egl",
               PYTHONPATH=os.pathsep.join([str(root), str(root / "cli")]))
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "REASON:" in done.stdout and "camera frames are skipped" in done.stdout
