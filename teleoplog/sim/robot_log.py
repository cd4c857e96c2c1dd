"""Simulate a logged joint-command stream and write what the robot did as an MCAP log.

Input: a sensor_msgs/JointState topic (``/robot/joint_states`` of a kinematic replay by
default) holding the controller's joint commands. Output topics (world frame, SI):

============================== ============================== ===============================
topic                          type                           content
============================== ============================== ===============================
``/robot/joint_states``        sensor_msgs/JointState         measured position, velocity,
                                                              effort (servo torque, N m)
``/robot/joint_commands``      sensor_msgs/JointState         the commands executed (clamped
                                                              to the joint limits)
``/robot/tracking_error``      sensor_msgs/JointState         position = command - measured
``/robot/base_pose``           geometry_msgs/PoseStamped      root_link in ``world``
``/robot/com``                 geometry_msgs/PointStamped     centre of mass in ``world``
``/robot/status``              teleoplog_msgs/RobotStatus     fallen flag, normal foot forces
``/robot/foot_force/left``     geometry_msgs/WrenchStamped    the floor's force on the foot
``/robot/foot_force/right``    geometry_msgs/WrenchStamped    (``world`` axes, torque 0)
``/tf``                        tf2_msgs/TFMessage             root_link, hands, head, soles
``/robot/camera/<name>/        sensor_msgs/CompressedImage    ``head`` and ``third_person``
compressed``                                                  frames (jpeg or png)
============================== ============================== ===============================

Every state is stamped (header and log time) with the simulation clock at the end of
the tick its command was held for. Metadata: ``provenance`` and ``simulation`` (the
summary). The same inputs and configuration give a byte-identical file on one machine.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.log import LogReader, LogWriter
from teleoplog.log import messages as m
from teleoplog.log import topics as tp
from teleoplog.log import types as t
from teleoplog.log.time_base import for_output_of
from teleoplog.provenance import provenance
from teleoplog.sim.config import SimConfig
from teleoplog.sim.joints import CONTROLLED_JOINTS
from teleoplog.sim.stream import SimulationResult, simulate_joint_stream
from teleoplog.timebase import NS_PER_S

JOINT_COMMANDS = "/robot/joint_commands"
TRACKING_ERROR = "/robot/tracking_error"
BASE_POSE = "/robot/base_pose"
COM = "/robot/com"
FOOT_FORCE_PREFIX = "/robot/foot_force"
WRENCH_STAMPED = "geometry_msgs/msg/WrenchStamped"
SIMULATION_SUMMARY = "simulation"


def camera_topic(camera: str) -> str:
    """The CompressedImage topic of a camera."""
    return f"{tp.CAMERA_PREFIX}/{camera}/compressed"


def read_joint_stream(path: Path | str, topic: str = tp.ROBOT_JOINT_STATES
                      ) -> tuple[np.ndarray, tuple[str, ...], np.ndarray]:
    """Stamps (T,) ns, joint names and positions (T, J) of a JointState topic."""
    reader = LogReader(path)
    reader.expect_type(topic, t.JOINT_STATE)
    columns = reader.columns(topic, "position")
    return columns.stamps_ns, tuple(columns.names), columns.values


def summarize(result: SimulationResult) -> dict[str, Any]:
    """The ``simulation`` metadata: duration, fall, tracking, cameras (no wall-clock)."""
    rms = result.tracking_rms()
    worst = int(np.argmax(rms))
    fall = result.fall_time_ns
    return {
        "ticks": len(result),
        "duration_s": float((result.time_ns[-1] - result.time_ns[0]) / NS_PER_S),
        "fell": result.fell,
        "fall_time_ns": fall,
        "tracking_rms_rad": {n: float(v) for n, v in zip(result.joint_names, rms, strict=True)},
        "worst_tracking_joint": result.joint_names[worst],
        "worst_tracking_rms_rad": float(rms[worst]),
        "camera_frames": len(result.frames),
        "cameras_unavailable": result.cameras_unavailable_reason,
    }


def _wrench(stamp_ns: int, force: np.ndarray) -> Any:
    vector = t.message_class("geometry_msgs/msg/Vector3")
    x, y, z = (float(v) for v in force)
    return t.message_class(WRENCH_STAMPED)(
        header=m.header(stamp_ns, "world"),
        wrench=t.message_class("geometry_msgs/msg/Wrench")(
            force=vector(x=x, y=y, z=z), torque=vector(x=0.0, y=0.0, z=0.0)),
    )


def write_robot_stream(writer: LogWriter, result: SimulationResult) -> None:
    """Append every stream of ``result`` to an open log (topics: module docstring)."""
    status_cls = t.message_class(t.ROBOT_STATUS)
    names = result.joint_names
    error = result.tracking_error
    frames = sorted(result.frames, key=lambda frame: frame.time_ns)  # merged in by time
    next_frame = 0
    for i, now in enumerate(result.time_ns.tolist()):
        while next_frame < len(frames) and frames[next_frame].time_ns <= now:
            _write_frame(writer, frames[next_frame])
            next_frame += 1
        writer.write(tp.ROBOT_JOINT_STATES, t.JOINT_STATE, m.joint_state(
            now, names, result.q[i], result.qdot[i], result.effort[i]), now)
        writer.write_joint_state(JOINT_COMMANDS, now, names, result.command[i])
        writer.write_joint_state(TRACKING_ERROR, now, names, error[i])
        writer.write(BASE_POSE, t.POSE_STAMPED, m.pose_stamped(
            now, result.base_position[i], result.base_quaternion_xyzw[i]), now)
        writer.write(COM, t.POINT_STAMPED, m.point_stamped(now, result.com[i]), now)
        writer.write(tp.ROBOT_STATUS, t.ROBOT_STATUS, status_cls(
            header=m.header(now), fallen=bool(result.fallen[i]),
            left_contact_force=float(result.left_foot_force[i, 2]),
            right_contact_force=float(result.right_foot_force[i, 2]),
            relaxed_constraints=[]), now)
        for side, forces in (("left", result.left_foot_force), ("right", result.right_foot_force)):
            writer.write(f"{FOOT_FORCE_PREFIX}/{side}", WRENCH_STAMPED, _wrench(now, forces[i]),
                         now)
        if result.frame_poses is not None:
            transforms = [m.transform_stamped(now, "world", name, pose[:3], pose[3:])
                          for name, pose in zip(result.frame_names, result.frame_poses[i],
                                                strict=True)]
            writer.write(tp.TF, t.TF_MESSAGE, m.tf_message(transforms), now)
    for frame in frames[next_frame:]:
        _write_frame(writer, frame)


def _write_frame(writer: LogWriter, frame: Any) -> None:
    writer.write(camera_topic(frame.camera), t.COMPRESSED_IMAGE, m.compressed_image(
        frame.time_ns, frame.data, frame.image_format, frame.camera), frame.time_ns)


def config_record(config: SimConfig) -> dict[str, Any]:
    """The configuration as plain data for the provenance record."""
    return dataclasses.asdict(config)


def simulate_log(
    joint_log: Path | str,
    out: Path | str,
    config: SimConfig | None = None,
    topic: str = tp.ROBOT_JOINT_STATES,
    start_from_first_command: bool = True,
) -> tuple[Path, dict[str, Any]]:
    """Simulate the joint commands of ``joint_log`` and write the robot log ``out``.

    Joints the topic names that are not among the 32 controlled ones (eyes, fingers of
    a recorded robot) are left out and listed in the summary's ``ignored_joints``.
    Returns the output path and the summary (also stored as ``simulation`` metadata).
    """
    config = config or SimConfig()
    joint_log = Path(joint_log)
    stamps, names, positions = read_joint_stream(joint_log, topic)
    keep = [i for i, name in enumerate(names) if name in CONTROLLED_JOINTS]
    if not keep:
        raise ConfigError(f"topic {topic!r} of {joint_log} names none of the controlled joints")
    ignored = [name for name in names if name not in CONTROLLED_JOINTS]
    result = simulate_joint_stream(stamps, [names[i] for i in keep], positions[:, keep], config,
                                   start_from_first_command=start_from_first_command)
    summary = summarize(result) | {"ignored_joints": ignored}
    record = provenance("simulate", {"topic": topic, "start_from_first_command":
                                     start_from_first_command, **config_record(config)},
                        inputs=[joint_log])
    time_base = for_output_of(LogReader(joint_log).time_base,
                              int(stamps[0]) if len(stamps) else None)
    with LogWriter(out, metadata={"provenance": record, SIMULATION_SUMMARY: summary},
                   time_base=time_base) as writer:
        write_robot_stream(writer, result)
    return Path(out), summary
