"""Execute a whole joint-command stream: the robot side of a replay, tick by tick.

Command k (stamped ``stamps_ns[k]``) is held until the next stamp (the last one for
the median interval); the state measured at the end of that interval is stamped with
the simulation clock, which starts at ``stamps_ns[0]``. Intervals are rounded to whole
physics steps. Camera frames are rendered at ``cameras.rate_hz`` (the first tick at or
after each frame time) and encoded for sensor_msgs/CompressedImage.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.sim.config import SimConfig
from teleoplog.sim.encoding import encode_frame
from teleoplog.sim.joints import CONTROLLED_JOINTS, joint_indices
from teleoplog.sim.simulator import RobotSimulator
from teleoplog.sim.state import RobotState
from teleoplog.timebase import NS_PER_S, TICK_NS


@dataclass(frozen=True)
class CameraFrame:
    """One encoded camera image (``image_format``: CompressedImage.format)."""

    time_ns: int
    camera: str
    data: bytes
    image_format: str
    width: int
    height: int


@dataclass
class SimulationResult:
    """Per-tick arrays of everything the simulated robot measured, and its camera frames.

    Joint arrays are (T, 32) in the order of ``joint_names``; forces are the floor's
    force on each foot in the world frame (N); ``command`` is what the servos were
    asked (clamped to the joint limits); ``tracking_error`` = command - q.
    """

    time_ns: np.ndarray
    joint_names: tuple[str, ...]
    q: np.ndarray
    qdot: np.ndarray
    command: np.ndarray
    effort: np.ndarray
    base_position: np.ndarray
    base_quaternion_xyzw: np.ndarray
    com: np.ndarray
    left_foot_force: np.ndarray
    right_foot_force: np.ndarray
    fallen: np.ndarray
    frame_names: tuple[str, ...] = ()
    frame_poses: np.ndarray | None = None
    """(T, F, 7) world poses (x y z qx qy qz qw) of the URDF frames ``frame_names``."""
    frames: list[CameraFrame] = field(default_factory=list)
    cameras_unavailable_reason: str | None = None

    @property
    def tracking_error(self) -> np.ndarray:
        """Commanded minus measured joint positions (T, 32, rad)."""
        return self.command - self.q

    def tracking_rms(self) -> np.ndarray:
        """Root-mean-square tracking error of each joint over the stream (32, rad)."""
        return np.sqrt(np.mean(self.tracking_error**2, axis=0))

    @property
    def fell(self) -> bool:
        """True if the robot fell at any tick."""
        return bool(self.fallen.any())

    @property
    def fall_time_ns(self) -> int | None:
        """Stamp of the first tick at which the robot counted as fallen (None: never)."""
        fallen = np.flatnonzero(self.fallen)
        return int(self.time_ns[fallen[0]]) if len(fallen) else None

    def __len__(self) -> int:
        return len(self.time_ns)

    @classmethod
    def from_states(cls, states: Sequence[RobotState], frames: list[CameraFrame],
                    cameras_unavailable_reason: str | None = None) -> SimulationResult:
        """Stack per-tick states into arrays."""
        def stack(attribute: str) -> np.ndarray:
            return np.array([getattr(state, attribute) for state in states])

        return cls(
            time_ns=np.array([state.time_ns for state in states], dtype=np.int64),
            joint_names=CONTROLLED_JOINTS,
            q=stack("q"), qdot=stack("qdot"), command=stack("command"), effort=stack("effort"),
            base_position=stack("base_position"),
            base_quaternion_xyzw=stack("base_quaternion_xyzw"),
            com=stack("com"),
            left_foot_force=stack("left_foot_force"), right_foot_force=stack("right_foot_force"),
            fallen=np.array([state.fallen for state in states], dtype=bool),
            frame_names=states[0].frame_names, frame_poses=stack("frame_poses"),
            frames=frames, cameras_unavailable_reason=cameras_unavailable_reason,
        )


def _check_stream(stamps_ns: np.ndarray, joint_names: Sequence[str],
                  positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    stamps = np.asarray(stamps_ns)
    if stamps.ndim != 1 or len(stamps) == 0:
        raise ConfigError("the joint stream has no samples")
    if not np.issubdtype(stamps.dtype, np.integer):
        raise ConfigError("joint stream stamps must be integer nanoseconds")
    stamps = stamps.astype(np.int64)
    if np.any(np.diff(stamps) <= 0):
        raise ConfigError("joint stream stamps must be strictly increasing")
    positions = np.asarray(positions, dtype=float)
    if positions.shape != (len(stamps), len(joint_names)):
        raise ConfigError(
            f"joint positions have shape {positions.shape}, expected "
            f"({len(stamps)}, {len(joint_names)}) for the stamps and joint names"
        )
    if not np.all(np.isfinite(positions)):
        raise ConfigError("joint positions contain NaN or infinite values")
    return stamps, positions


def simulate_joint_stream(
    stamps_ns: np.ndarray,
    joint_names: Sequence[str],
    positions: np.ndarray,
    config: SimConfig | None = None,
    *,
    start_from_first_command: bool = True,
    simulator: RobotSimulator | None = None,
) -> SimulationResult:
    """Execute a joint-command stream (T commands of the named joints) on the simulated iCub.

    The robot first settles in the posture of the first command (or the home posture
    if ``start_from_first_command`` is False); joints the stream does not name stay at
    home. A ``simulator`` may be passed to reuse its renderer (its config is used).
    """
    stamps, positions = _check_stream(stamps_ns, joint_names, positions)
    indices = joint_indices(joint_names)
    if simulator is not None and config is not None and simulator.config != config:
        raise ConfigError("pass either a simulator or a config, not both different")
    sim = simulator or RobotSimulator(config)
    config = sim.config
    initial = None
    if start_from_first_command:
        initial = dict(zip(joint_names, positions[0], strict=True))
    sim.reset(initial, time_ns=int(stamps[0]))

    timestep_ns = round(sim.model.opt.timestep * NS_PER_S)
    intervals = np.diff(stamps)
    last_interval = int(np.median(intervals)) if len(intervals) else TICK_NS
    ends = np.append(stamps[1:], stamps[-1] + last_interval) - stamps[0]
    step_counts = np.diff(np.concatenate([[0], np.maximum(np.rint(ends / timestep_ns), 1)]))
    step_counts = np.maximum(step_counts, 1).astype(int)

    cameras = config.cameras
    frame_period_ns = round(NS_PER_S / cameras.rate_hz)
    render = cameras.enabled and sim.cameras_available
    next_frame_ns = int(stamps[0])
    frames: list[CameraFrame] = []
    states = []
    for k in range(len(stamps)):
        state = sim.step_substeps(positions[k], indices, int(step_counts[k]))
        states.append(state)
        if render and state.time_ns >= next_frame_ns:
            for name, image in sim.render_cameras().items():
                data, image_format = encode_frame(image, cameras.image_format,
                                                  cameras.jpeg_quality)
                frames.append(CameraFrame(state.time_ns, name, data, image_format,
                                          image.shape[1], image.shape[0]))
            while next_frame_ns <= state.time_ns:
                next_frame_ns += frame_period_ns
    reason = sim.cameras_unavailable_reason if cameras.enabled else None
    return SimulationResult.from_states(states, frames, reason)
