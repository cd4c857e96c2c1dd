"""Real-time factor of the MuJoCo iCub executing a whole-body motion, with and without
cameras; model build and cached load times.

Peers, measured in the same run: a 1 ms physics step (twice as fine as the default
2 ms) for the physics, and the full-resolution meshes with 4x multisampling for the
cameras (what the model would render without teleoplog.sim.meshes' decimation).
"""

from __future__ import annotations

import tempfile
import time
import warnings
from pathlib import Path

from teleoplog.sim import (
    CONTROLLED_JOINTS,
    CameraConfig,
    ModelConfig,
    RobotSimulator,
    SimConfig,
    load_robot_model,
    simulate_joint_stream,
)
from teleoplog.sim.cameras import CamerasUnavailable, rendering_unavailable_reason
from teleoplog.sim.model import _compile
from teleoplog.sim.motions import reaching_motion


def _realtime_factor(config: SimConfig, stamps, positions) -> tuple[float, int]:
    sim = RobotSimulator(config)  # the model is compiled here, outside the timing
    if config.cameras.enabled:
        sim.cameras_available  # noqa: B018 - makes the OpenGL context outside the timing
    start = time.perf_counter()
    result = simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, simulator=sim)
    elapsed = time.perf_counter() - start
    sim.close()
    duration = len(stamps) * 0.01
    return duration / elapsed, len(result.frames)


def run(quick: bool) -> list[dict]:
    move_s = 1.0 if quick else 4.0
    stamps, positions = reaching_motion(duration_s=move_s, hold_s=move_s / 2)
    rows = []
    no_cameras = CameraConfig(enabled=False)
    ours, _ = _realtime_factor(SimConfig(cameras=no_cameras), stamps, positions)
    fine, _ = _realtime_factor(SimConfig(model=ModelConfig(timestep=0.001), cameras=no_cameras),
                               stamps, positions)
    rows.append({"name": "physics, 2 ms steps, no cameras", "value": ours,
                 "unit": "x realtime", "peer": "1 ms physics steps", "speedup": ours / fine})
    reason = rendering_unavailable_reason()
    if reason is None:
        for rate in (10.0, 30.0):
            cameras = CameraConfig(rate_hz=rate)
            with_cameras, frames = _realtime_factor(SimConfig(cameras=cameras), stamps, positions)
            full = SimConfig(model=ModelConfig(visual_mesh_cell_m=0.0, render_samples=4),
                             cameras=cameras)
            peer, _ = _realtime_factor(full, stamps, positions)
            rows.append({"name": f"with 2 cameras 160x120 at {rate:g} Hz ({frames} frames)",
                         "value": with_cameras, "unit": "x realtime",
                         "peer": "full meshes, 4x MSAA", "speedup": with_cameras / peer})
    else:
        warnings.warn(reason, CamerasUnavailable, stacklevel=1)
    config = ModelConfig(timestep=0.0021)  # a configuration no other row compiled
    start = time.perf_counter()
    _compile(config)
    compile_s = time.perf_counter() - start
    with tempfile.TemporaryDirectory() as folder:
        load_robot_model(config, Path(folder))  # writes the .mjb
        load_robot_model.cache_clear()
        start = time.perf_counter()
        load_robot_model(config, Path(folder))
        cached_s = time.perf_counter() - start
    rows.append({"name": "model from URDF (decimate + compile)", "value": compile_s,
                 "unit": "s", "peer": None, "speedup": None})
    rows.append({"name": "model from the .mjb cache", "value": cached_s, "unit": "s",
                 "peer": "compile from URDF", "speedup": compile_s / cached_s})
    return rows
