"""`teleoplog simulate`: a joint-command log in, the simulated robot's log out."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.errors import TeleoplogError
from teleoplog.log import LogReader, LogWriter
from teleoplog.sim import CONTROLLED_JOINTS, CameraConfig, SimConfig
from teleoplog.sim.cameras import rendering_unavailable_reason
from teleoplog.sim.encoding import decode_frame
from teleoplog.sim.motions import minimum_jerk_waypoints
from teleoplog.sim.robot_log import camera_topic, simulate_log
from teleoplog_cli.commands.sim import simulate

PER_TICK_TOPICS = {
    "/robot/joint_states": "sensor_msgs/msg/JointState",
    "/robot/joint_commands": "sensor_msgs/msg/JointState",
    "/robot/tracking_error": "sensor_msgs/msg/JointState",
    "/robot/base_pose": "geometry_msgs/msg/PoseStamped",
    "/robot/com": "geometry_msgs/msg/PointStamped",
    "/robot/status": "teleoplog_msgs/msg/RobotStatus",
    "/robot/foot_force/left": "geometry_msgs/msg/WrenchStamped",
    "/robot/foot_force/right": "geometry_msgs/msg/WrenchStamped",
    "/tf": "tf2_msgs/msg/TFMessage",
}


@pytest.fixture(scope="module")
def joint_log(tmp_path_factory):
    """A JointState log of commands, joints in a shuffled order, starting at 3 s."""
    stamps, positions = minimum_jerk_waypoints(
        [{}, {"l_shoulder_pitch": -1.0, "torso_pitch": 0.2, "neck_yaw": 0.3}], [0.6],
        start_ns=3_000_000_000)
    order = list(np.random.default_rng(5).permutation(len(CONTROLLED_JOINTS)))
    names = [CONTROLLED_JOINTS[i] for i in order]
    path = tmp_path_factory.mktemp("logs") / "commands.mcap"
    with LogWriter(path) as writer:
        for stamp, row in zip(stamps.tolist(), positions[:, order], strict=True):
            writer.write_joint_state("/robot/joint_states", stamp, names, row)
    return path, stamps, names, positions[:, order]


@pytest.fixture(scope="module")
def robot_log(joint_log, tmp_path_factory):
    path = tmp_path_factory.mktemp("out") / "robot.mcap"
    _, summary = simulate_log(joint_log[0], path, SimConfig(cameras=CameraConfig(rate_hz=20)))
    return path, summary


def test_robot_log_has_every_stream_at_every_tick(joint_log, robot_log):
    _, stamps, names, commands = joint_log
    path, summary = robot_log
    reader = LogReader(path)
    topics = reader.topics()
    for topic, typename in PER_TICK_TOPICS.items():
        assert topics[topic].type == typename and topics[topic].count == len(stamps), topic
    measured = reader.columns("/robot/joint_states", "position")
    np.testing.assert_array_equal(measured.stamps_ns, stamps + 10_000_000)
    assert measured.names == CONTROLLED_JOINTS
    commanded = reader.columns("/robot/joint_commands", "position").select(names)
    np.testing.assert_allclose(commanded, commands)
    error = reader.columns("/robot/tracking_error", "position")
    np.testing.assert_allclose(error.values, commanded[:, [names.index(n) for n in
                                                           CONTROLLED_JOINTS]] - measured.values)
    assert 0 < np.abs(error.values).max() < 0.05  # physics: close, not exact
    pose = reader.columns("/robot/base_pose", "pose").values
    assert np.all(np.abs(pose[:, 2] - 0.611) < 0.02)
    assert not summary["fell"] and summary["ticks"] == len(stamps)
    assert reader.metadata_value("provenance", "command") == "simulate"
    assert reader.metadata_value("simulation", "fell") is False
    statuses = [msg for _, _, msg in reader.messages(["/robot/status"])]
    assert not any(s.fallen for s in statuses)
    assert all(s.left_contact_force > 50 and s.right_contact_force > 50 for s in statuses)


@pytest.mark.skipif(rendering_unavailable_reason() is not None,
                    reason=f"no offscreen GL: {rendering_unavailable_reason()}")
def test_robot_log_has_camera_frames(joint_log, robot_log):
    path, summary = robot_log
    reader = LogReader(path)
    for camera in ("head", "third_person"):
        messages = [msg for _, _, msg in reader.messages([camera_topic(camera)])]
        assert len(messages) == pytest.approx(0.6 * 20, abs=1.5)
        assert all(msg.format == "jpeg" and msg.header.frame_id == camera for msg in messages)
        first, last = (decode_frame(bytes(msg.data)) for msg in (messages[0], messages[-1]))
        assert first.shape == (120, 160, 3)
        assert np.abs(first.astype(int) - last.astype(int)).mean() > 1.0  # the robot moved
    assert summary["camera_frames"] == 2 * len(messages)


def test_same_inputs_give_the_same_file(joint_log, tmp_path):
    config = SimConfig(cameras=CameraConfig(rate_hz=20))
    first, _ = simulate_log(joint_log[0], tmp_path / "a.mcap", config)
    second, _ = simulate_log(joint_log[0], tmp_path / "b.mcap", config)
    assert first.read_bytes() == second.read_bytes()


def test_cli_simulate_writes_the_log_and_prints_a_summary(joint_log, tmp_path):
    out = tmp_path / "cli.mcap"
    result = CliRunner().invoke(simulate, [str(joint_log[0]), "--out", str(out), "--no-cameras",
                                           "--timestep", "0.001"])
    assert result.exit_code == 0, result.output
    assert "stayed standing" in result.output and "0 camera frames" in result.output
    reader = LogReader(out)
    assert not any(topic.startswith("/robot/camera") for topic in reader.topics())
    config = reader.metadata_value("provenance", "config")
    assert config["model"]["timestep"] == 0.001 and config["cameras"]["enabled"] is False


def test_cli_errors_are_teleoplog_errors(joint_log, tmp_path):
    runner = CliRunner()
    out = str(tmp_path / "x.mcap")
    missing_topic = runner.invoke(simulate, [str(joint_log[0]), "--out", out,
                                             "--topic", "/nope"])
    assert isinstance(missing_topic.exception, TeleoplogError)
    bad_size = runner.invoke(simulate, [str(joint_log[0]), "--out", out, "--camera-size", "big"])
    assert isinstance(bad_size.exception, TeleoplogError)
    assert not (tmp_path / "x.mcap").exists()


def test_joints_other_than_the_controlled_ones_are_ignored(tmp_path):
    path = tmp_path / "recorded.mcap"
    names = ["eyes_tilt", "l_elbow", "l_thumb_proximal"]
    with LogWriter(path) as writer:
        for k in range(20):
            writer.write_joint_state("/robot/joint_states", k * 10_000_000, names,
                                     np.array([0.1, 0.9 + 0.01 * k, 0.2]))
    _, summary = simulate_log(path, tmp_path / "out.mcap",
                              SimConfig(cameras=CameraConfig(enabled=False)))
    assert summary["ignored_joints"] == ["eyes_tilt", "l_thumb_proximal"]
    measured = LogReader(tmp_path / "out.mcap").columns("/robot/joint_states").column("l_elbow")
    assert measured[-1] == pytest.approx(1.09, abs=0.03)
    with LogWriter(tmp_path / "none.mcap") as writer:
        writer.write_joint_state("/robot/joint_states", 0, ["eyes_tilt"], np.zeros(1))
    with pytest.raises(TeleoplogError, match="none of the controlled joints"):
        simulate_log(tmp_path / "none.mcap", tmp_path / "never.mcap")
    assert not (tmp_path / "never.mcap").exists()


def test_the_main_cli_turns_errors_into_one_line(joint_log, tmp_path):
    try:
        from teleoplog_cli.main import cli
    except ImportError as error:  # another area's module is not merged yet
        pytest.skip(f"the main CLI does not import here: {error}")
    result = CliRunner().invoke(cli, ["simulate", str(joint_log[0]), "--out",
                                      str(tmp_path / "y.mcap"), "--topic", "/nope"])
    assert result.exit_code == 2
    assert result.output.count("\n") == 1 and "error" in result.output
