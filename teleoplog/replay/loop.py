"""The 100 Hz tick loop of a replay: one integer-nanosecond clock drives everything.

Per tick ``t``: the forward channel's arrivals up to ``t`` reach the receiver, which
re-orders them and measures tau_f (S8); the predictor recognises, conditions and
anticipates (S17-S26) and blends (S27-S29); at 50 Hz the reference and its horizon go to
the controller, which in between ticks uses the horizon's next sample (S26); the robot
side executes it (IK, S1); its state goes back through the backward channel and the
operator's jitter buffer (S7), and what the operator sees is recorded as the feedback.
The backward delays do not depend on what is sent, so the backward channel's playout is
drawn once for every tick and the robot knows the buffer's current delay at each tick.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from teleoplog.net.backward import BackwardChannel
from teleoplog.net.channel import Deliveries, ForwardChannel
from teleoplog.net.config import parse_delay_model
from teleoplog.net.delay import ConstantDelay
from teleoplog.net.jitter_buffer import AdaptiveJitterBuffer, FixedJitterBuffer, Playout
from teleoplog.net.receiver import Receiver, ReceiverStats
from teleoplog.net.trace import TraceDelay
from teleoplog.predict.interface import Observation, Predictor, PredictorOutput
from teleoplog.replay.config import ReplayConfig
from teleoplog.replay.robot_side import RobotTick
from teleoplog.replay.stream import OperatorStream
from teleoplog.timebase import NS_PER_S, check_tick_span, seconds_to_ns


@dataclass
class TickRecord:
    """Per-tick arrays of a replay (T ticks, C channels)."""

    tick_ns: np.ndarray
    delayed: np.ndarray
    predicted: np.ndarray
    reference: np.ndarray
    achieved: np.ndarray
    beta: np.ndarray
    alpha: np.ndarray
    tau_f_ns: np.ndarray
    tau_b_ns: np.ndarray
    modes: list[str]
    tasks: list[str]
    task_distances: list[dict[str, float]]
    joint_names: tuple[str, ...]
    joint_positions: np.ndarray | None
    frames: dict[str, tuple[np.ndarray, np.ndarray]]
    relaxed: list[tuple[str, ...]]
    fallen: np.ndarray
    contact_forces: np.ndarray
    images: list[tuple[int, int, str, bytes, str]] = field(default_factory=list)
    """Camera frames: (tick index, tick time, camera, encoded bytes, format)."""


@dataclass
class ReplayResult:
    """Everything a replay produced."""

    config: ReplayConfig
    channels: tuple[str, ...]
    ideal: OperatorStream
    deliveries: Deliveries
    received_ns: np.ndarray
    """Robot clock at each delivery (the receiver's reading, S8)."""
    ticks: TickRecord
    playout: Playout
    receiver_stats: ReceiverStats
    feedback_ns: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    feedback: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    undelayed_ns: np.ndarray | None = None
    undelayed: np.ndarray | None = None
    """The robot side driven by the ideal stream with no network (Table S2's non-delayed
    trajectory) at the ticks ``undelayed_ns``; None without the IK (it is the stream)."""


def forward_channel(config: ReplayConfig, stream: OperatorStream | None = None) -> ForwardChannel:
    """The operator-to-robot channel of a configuration (a delay trace if given).

    A trace recorded from a log is laid on the stream's packets by sequence number, with
    its losses and duplicates (:mod:`teleoplog.net.trace`); given ``stream``, a trace of
    another stream is refused (ConfigError) instead of replaying unrelated delays.
    """
    if config.delays_from:
        source = Path(config.delays_from)
        delay = (TraceDelay.from_csv(source) if source.suffix.lower() == ".csv"
                 else TraceDelay.from_log(source))
    else:
        delay = parse_delay_model(config.forward_delay)
    if stream is not None and isinstance(delay, TraceDelay):
        delay.check_stream(stream.values, stream.channels)
    return ForwardChannel.from_specs(delay, config.forward_loss, config.forward_duplicate)


def check_network(config: ReplayConfig) -> None:
    """Build the forward and backward channels once: a bad delay, loss or duplication spec
    is refused before a batch or an evaluation starts, not once per replay."""
    forward_channel(config)
    backward_channel(config)


def backward_channel(config: ReplayConfig) -> BackwardChannel:
    """The robot-to-operator channel and the operator's jitter buffer (S7, S9, S10)."""
    tau_bd = seconds_to_ns(config.backward_delay_s)
    delay = (parse_delay_model(config.backward_delay_model) if config.backward_delay_model
             else ConstantDelay(tau_bd))
    length = seconds_to_ns(config.jitter_buffer_s)
    buffer = (AdaptiveJitterBuffer(delay.nominal_ns) if config.adaptive_buffer
              else FixedJitterBuffer(length, delay.nominal_ns))
    return BackwardChannel(delay, buffer)


def run_replay(
    stream: OperatorStream,
    predictor: Predictor,
    robot,
    config: ReplayConfig,
    progress: Callable[[int, int], None] | None = None,
) -> ReplayResult:
    """Replay ``stream`` through the network, the predictor and the robot side."""
    channels = tuple(predictor.channels)
    stream = stream.on_channels(channels)
    seeds = np.random.SeedSequence(config.seed).spawn(2)
    forward_rng, backward_rng = (np.random.default_rng(s) for s in seeds)

    deliveries = forward_channel(config, stream).transmit(stream.stamps_ns, forward_rng)
    receiver = Receiver(channels)
    receiver.feed(deliveries, stream.values)

    tick_ns = config.tick_ns
    backward = backward_channel(config)
    last_arrival = int(deliveries.arrive_ns.max()) if len(deliveries) else int(stream.stamps_ns[-1])
    horizon_end = max(last_arrival, int(stream.stamps_ns[-1]))
    back_ns = backward.delay.nominal_ns + seconds_to_ns(config.jitter_buffer_s)
    end = horizon_end + back_ns + seconds_to_ns(config.tail_s)
    check_tick_span(int(stream.stamps_ns[0]), end, tick_ns, "the replay")  # before allocating
    ticks = np.arange(int(stream.stamps_ns[0]), end + 1, tick_ns, dtype=np.int64)
    playout = backward.deliver(ticks, backward_rng)
    tau_b = _known_backward_delay(ticks, playout, back_ns)

    record = _allocate(len(ticks), len(channels))
    predictor.reset()
    state = robot.reset(stream.values[0])
    controller_reference = np.array(stream.values[0], dtype=np.float64)
    horizon, horizon_used = None, 0
    every = config.controller_every
    dt = tick_ns / NS_PER_S
    for i, now in enumerate(ticks.tolist()):
        observations = [Observation(p.send_ns, p.receive_ns, p.values)
                        for p in receiver.poll_list(now)]
        output = predictor.step(now, observations, int(tau_b[i]))
        if i % every == 0:
            if output.reference is not None:
                controller_reference = np.asarray(output.reference, dtype=np.float64)
                horizon, horizon_used = output.horizon, 0
        elif horizon is not None and horizon_used < len(horizon):
            controller_reference = np.asarray(horizon[horizon_used], dtype=np.float64)
            horizon_used += 1
        state = robot.step(controller_reference, dt)
        _store(record, i, output, controller_reference, state)
        if progress is not None:
            progress(i + 1, len(ticks))

    ticks_record = _finish(record, ticks, tau_b)
    result = ReplayResult(config, channels, stream, deliveries,
                          receiver_received_ns(deliveries), ticks_record, playout,
                          receiver.stats())
    result.feedback_ns = playout.play_ns.astype(np.int64)
    result.feedback = ticks_record.achieved[playout.index]
    return result


def receiver_received_ns(deliveries: Deliveries) -> np.ndarray:
    """Robot-clock receive stamps of every delivery (synchronised clocks, Appendix III-C)."""
    return deliveries.arrive_ns.astype(np.int64)


def _known_backward_delay(ticks: np.ndarray, playout: Playout, nominal_ns: int) -> np.ndarray:
    """tau_b the robot assumes at each tick: the delay of the latest frame played by then.

    With a fixed buffer this is the constant tau_b,D + d (S7, S9); with an adaptive one it
    follows the buffer's length as the operator side reports it.
    """
    if playout.play_ns.size == 0:
        return np.full(ticks.shape, nominal_ns, dtype=np.int64)
    order = np.argsort(playout.play_ns, kind="stable")
    played, delays = playout.play_ns[order], playout.delay_ns[order]
    latest = np.searchsorted(played, ticks, side="right") - 1
    return np.where(latest >= 0, delays[np.clip(latest, 0, None)], nominal_ns).astype(np.int64)


def _allocate(n: int, c: int) -> dict:
    nan = np.full((n, c), np.nan)
    return {"delayed": nan.copy(), "predicted": nan.copy(), "reference": nan.copy(),
            "achieved": nan.copy(), "beta": np.zeros((n, c)), "alpha": np.full(n, np.nan),
            "tau_f": np.full(n, -1, dtype=np.int64), "modes": [], "tasks": [],
            "distances": [], "joints": [], "joint_names": (), "frames": [], "relaxed": [],
            "fallen": np.zeros(n, dtype=bool), "forces": np.zeros((n, 2)), "images": []}


def _store(record: dict, i: int, output: PredictorOutput, reference: np.ndarray,
           state: RobotTick) -> None:
    if output.delayed is not None:
        record["delayed"][i] = output.delayed
    if output.predicted is not None:
        record["predicted"][i] = output.predicted
    record["reference"][i] = reference
    record["achieved"][i] = state.achieved
    record["beta"][i] = output.beta
    if output.alpha is not None:
        record["alpha"][i] = output.alpha
    if output.tau_f_ns is not None:
        record["tau_f"][i] = output.tau_f_ns
    record["modes"].append(output.mode)
    record["tasks"].append(output.task or "")
    record["distances"].append(dict(output.task_distances))
    if state.joint_positions is not None:
        record["joint_names"] = state.joint_names
        record["joints"].append(state.joint_positions)
    record["frames"].append(state.frames)
    record["relaxed"].append(state.relaxed)
    record["fallen"][i] = state.fallen
    record["forces"][i] = state.contact_forces
    record["images"].extend((i, camera, data, image_format)
                            for camera, data, image_format in state.images)


def _finish(record: dict, ticks: np.ndarray, tau_b: np.ndarray) -> TickRecord:
    frames: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    if record["frames"] and record["frames"][0]:
        for name in record["frames"][0]:
            matrices = np.array([f[name] for f in record["frames"]])
            quaternions = Rotation.from_matrix(matrices[:, :3, :3]).as_quat()  # x y z w
            frames[name] = (matrices[:, :3, 3].copy(), quaternions)
    joints = np.array(record["joints"]) if record["joints"] else None
    return TickRecord(
        tick_ns=ticks, delayed=record["delayed"], predicted=record["predicted"],
        reference=record["reference"], achieved=record["achieved"], beta=record["beta"],
        alpha=record["alpha"], tau_f_ns=record["tau_f"], tau_b_ns=tau_b,
        modes=record["modes"], tasks=record["tasks"], task_distances=record["distances"],
        joint_names=record["joint_names"], joint_positions=joints, frames=frames,
        relaxed=record["relaxed"], fallen=record["fallen"], contact_forces=record["forces"],
        images=[(i, int(ticks[i]), camera, data, fmt) for i, camera, data, fmt in record["images"]],
    )
