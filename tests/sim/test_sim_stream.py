"""Executing a whole joint-command stream (what the replay and `teleoplog simulate` use)."""

from __future__ import annotations

import numpy as np
import pytest

from teleoplog.errors import ConfigError
from teleoplog.sim import (
    CONTROLLED_JOINTS,
    HOME_JOINTS,
    CameraConfig,
    RobotSimulator,
    SimConfig,
    simulate_joint_stream,
)
from teleoplog.sim.cameras import rendering_unavailable_reason
from teleoplog.sim.encoding import decode_frame
from teleoplog.sim.motions import minimum_jerk_waypoints
from teleoplog.timebase import TICK_NS

NO_CAMERAS = SimConfig(cameras=CameraConfig(enabled=False))


def test_result_has_one_row_per_command_stamped_at_the_end_of_its_tick(reaching_run):
    stamps, positions, result = reaching_run
    count = len(stamps)
    assert len(result) == count
    np.testing.assert_array_equal(result.time_ns, stamps + TICK_NS)
    for name in ("q", "qdot", "command", "effort"):
        assert getattr(result, name).shape == (count, 32), name
    assert result.base_position.shape == (count, 3)
    assert result.base_quaternion_xyzw.shape == (count, 4)
    np.testing.assert_allclose(np.linalg.norm(result.base_quaternion_xyzw, axis=1), 1.0)
    assert result.com.shape == result.left_foot_force.shape == (count, 3)
    assert result.fallen.dtype == bool and result.fall_time_ns is None
    np.testing.assert_allclose(result.command, positions)
    np.testing.assert_allclose(result.tracking_error, positions - result.q)


@pytest.mark.skipif(rendering_unavailable_reason() is not None,
                    reason=f"no offscreen GL: {rendering_unavailable_reason()}")
def test_camera_frames_come_at_the_camera_rate(reaching_run):
    stamps, _, result = reaching_run
    assert result.cameras_unavailable_reason is None
    for camera in ("head", "third_person"):
        frames = [f for f in result.frames if f.camera == camera]
        times = np.array([f.time_ns for f in frames])
        duration_s = (stamps[-1] - stamps[0]) / 1e9
        assert len(frames) == pytest.approx(duration_s * 10, abs=1.5)
        np.testing.assert_allclose(np.diff(times), 100_000_000, atol=TICK_NS)
        assert all(f.image_format == "jpeg" and f.data[:2] == b"\xff\xd8" for f in frames)
        image = decode_frame(frames[len(frames) // 2].data)
        assert image.shape == (frames[0].height, frames[0].width, 3) == (120, 160, 3)
        assert set(times) <= set(result.time_ns.tolist())


def test_stream_starts_from_its_first_command_and_joints_it_omits_stay_home():
    names = ["r_elbow", "torso_yaw"]
    start = {"r_elbow": 1.3, "torso_yaw": -0.3}
    stamps, full = minimum_jerk_waypoints([start, start | {"r_elbow": 1.0}], [0.3])
    columns = [CONTROLLED_JOINTS.index(n) for n in names]
    result = simulate_joint_stream(stamps, names, full[:, columns], NO_CAMERAS)
    assert result.q[0, columns[0]] == pytest.approx(1.3, abs=0.02)
    assert result.q[-1, columns[0]] == pytest.approx(1.0, abs=0.03)
    knee = CONTROLLED_JOINTS.index("l_knee")
    assert result.command[0, knee] == HOME_JOINTS["l_knee"]
    assert result.frames == [] and result.cameras_unavailable_reason is None
    from_home = simulate_joint_stream(stamps, names, full[:, columns], NO_CAMERAS,
                                      start_from_first_command=False)
    assert abs(from_home.q[0, columns[0]] - 1.3) > 0.2


def test_irregular_stamps_are_followed_on_the_physics_grid():
    rng = np.random.default_rng(11)
    intervals = TICK_NS + rng.integers(-3_000_000, 3_000_000, size=99)
    stamps = np.concatenate([[5_000_000_000], 5_000_000_000 + np.cumsum(intervals)])
    positions = np.tile(np.array([HOME_JOINTS[n] for n in CONTROLLED_JOINTS]),
                        (100, 1))
    result = simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, NO_CAMERAS)
    assert np.all(np.diff(result.time_ns) > 0)
    ends = np.append(stamps[1:], stamps[-1] + np.median(intervals))
    assert np.all(np.abs(result.time_ns - ends) <= 1_000_000)  # half a 2 ms physics step
    assert not result.fell


def test_a_simulator_can_be_reused_and_results_are_deterministic():
    stamps, positions = minimum_jerk_waypoints(
        [HOME_JOINTS, {"l_shoulder_roll": 1.0}], [0.4])
    sim = RobotSimulator(NO_CAMERAS)
    first = simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, simulator=sim)
    second = simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, NO_CAMERAS)
    np.testing.assert_array_equal(first.q, second.q)
    np.testing.assert_array_equal(first.left_foot_force, second.left_foot_force)
    with pytest.raises(ConfigError):
        simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, SimConfig(), simulator=sim)


@pytest.mark.parametrize("case", ["decreasing", "float_stamps", "shape", "nan", "empty"])
def test_malformed_streams_are_config_errors(case):
    stamps = np.arange(5, dtype=np.int64) * TICK_NS
    positions = np.zeros((5, 32))
    if case == "decreasing":
        stamps = stamps[::-1]
    elif case == "float_stamps":
        stamps = stamps.astype(float)
    elif case == "shape":
        positions = positions[:, :31]
    elif case == "nan":
        positions[2, 3] = np.nan
    elif case == "empty":
        stamps, positions = stamps[:0], positions[:0]
    with pytest.raises(ConfigError):
        simulate_joint_stream(stamps, CONTROLLED_JOINTS, positions, NO_CAMERAS)
