"""The robot side of a replay: a MuJoCo iCub that executes the joint commands with physics.

The whole-body controller's 32 joint position commands (100 Hz) drive PID servos on a
floating-base iCub (icub-models URDF) standing on a floor; the logs then hold what a
robot would really have done (joint states, base pose, centre of mass, foot forces,
falls, tracking error) and what its cameras saw.
"""

from teleoplog.sim.cameras import CamerasUnavailable, rendering_unavailable_reason
from teleoplog.sim.config import CameraConfig, SimConfig
from teleoplog.sim.joints import CONTROLLED_JOINTS, HOME_JOINTS
from teleoplog.sim.model import JointServo, ModelConfig, export_mjcf, load_robot_model
from teleoplog.sim.simulator import RobotSimulator
from teleoplog.sim.state import RobotState
from teleoplog.sim.stream import CameraFrame, SimulationResult, simulate_joint_stream

__all__ = [
    "CONTROLLED_JOINTS",
    "CameraFrame",
    "HOME_JOINTS",
    "CameraConfig",
    "CamerasUnavailable",
    "JointServo",
    "ModelConfig",
    "RobotSimulator",
    "RobotState",
    "SimConfig",
    "SimulationResult",
    "export_mjcf",
    "load_robot_model",
    "rendering_unavailable_reason",
    "simulate_joint_stream",
]
