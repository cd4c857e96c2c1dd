"""Configuration of one replay; the defaults are the paper's setting (Table S2).

Forward delay tau_f ~ N(750 ms, 100 ms) per packet, backward delay tau_b = 750 ms with
no jitter and a jitter buffer of length 0 (S6-S10): a mean round trip of 1.5 s.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields
from typing import Any

from teleoplog.errors import ConfigError
from teleoplog.timebase import NS_PER_S

PREDICTORS = ("promp", "delayed", "constant-velocity", "oracle")
"""``oracle``: the perfect predictor given the replayed log's own stream (Table S2's
bound, :mod:`teleoplog.predict.oracle`)."""
ROBOT_SIDES = ("kinematic", "simulated")
PAPER_FORWARD_DELAY = "paper:tau_fd=0.75"
"""Table S2 / S6: tau_f = 750 ms + N(0, 2/15 x 750 ms = 100 ms)."""
PAPER_BACKWARD_DELAY_S = 0.75
"""Table S2 / S9: the backward delay equals the deterministic forward delay."""
MESH_URIS = ("file", "package")
DEFAULT_REFERENCE_LOWPASS_S = 0.2
"""The robot side's reference low-pass time constant by default (a deviation from the
paper, which has none: 0 restores it). Without it the simulated iCub falls on 9 of the 12
leave-one-out replays of the Xsens recordings at the paper's delays (docs/simulation.md,
"The default reference low-pass")."""


@dataclass(frozen=True)
class ReplayConfig:
    """Everything that decides a replay's output (with the input, the model and the seed)."""

    forward_delay: str = PAPER_FORWARD_DELAY
    forward_loss: str | None = None
    forward_duplicate: str | None = None
    delays_from: str | None = None
    """A robot-side log (or CSV of delays) whose recorded delays replace forward_delay."""
    backward_delay_s: float = PAPER_BACKWARD_DELAY_S
    backward_delay_model: str | None = None
    """A delay-model spec for a jittery backward channel (S4), replacing the constant
    backward_delay_s (None: constant, no jitter, as in S10)."""
    jitter_buffer_s: float = 0.0
    adaptive_buffer: bool = False
    predictor: str = "promp"
    ik: bool = True
    robot_side: str = "kinematic"
    undelayed_pass: bool = True
    """With the IK, also drive the robot side with the operator's stream and no network
    (Table S2's non-delayed trajectory, ``/robot/undelayed``; one more IK step per tick).
    Without it, ``feedback_rms`` is against the operator's stream."""
    reference_lowpass_s: float | None = None
    """> 0: the robot side's references pass a first-order low-pass of this time constant
    (the replay's and the non-delayed pass's alike; 0: none, as in the paper). None (the
    default) is DEFAULT_REFERENCE_LOWPASS_S with the IK and 0 without it (no robot
    dynamics to spare: the reference is achieved exactly); it is resolved on creation, so
    ``to_dict`` holds the value used."""
    controller_rate_hz: float = 50.0
    """The compensation sends references to the controller at 50 Hz (Appendix III-A)."""
    tick_rate_hz: float = 100.0
    tail_s: float = 0.5
    """Ticks run until every packet has arrived and been seen back, plus this."""
    robot_model: str = "iCubGazeboV2_7"
    mesh_uris: str = "file"
    """How ``/robot_description`` refers to the robot's meshes: ``file``, by ``file://`` URIs
    of this machine's icub-models (Rerun and Foxglove draw them); ``package``, by the URDF's
    own ``package://`` URIs (the output then holds no path of this machine, as the goldens
    do; a viewer draws the link frames, not the meshes)."""
    seed: int = 0
    predictor_options: dict[str, Any] = field(default_factory=dict)
    """:class:`~teleoplog.predict.interface.PredictorConfig` fields (S17-S29)."""
    ik_options: dict[str, Any] = field(default_factory=dict)
    """:class:`~teleoplog.control.config.IKConfig` fields of the robot side's IK (S1)."""

    def __post_init__(self) -> None:
        if self.predictor not in PREDICTORS:
            raise ConfigError(f"unknown predictor {self.predictor!r} "
                              f"(choose from {', '.join(PREDICTORS)})")
        if self.robot_side not in ROBOT_SIDES:
            raise ConfigError(f"unknown robot side {self.robot_side!r} "
                              f"(choose from {', '.join(ROBOT_SIDES)})")
        if self.mesh_uris not in MESH_URIS:
            raise ConfigError(f"unknown mesh URIs {self.mesh_uris!r} "
                              f"(choose from {', '.join(MESH_URIS)})")
        if self.robot_side == "simulated" and not self.ik:
            raise ConfigError("the simulated robot side needs the IK (drop --no-ik)")
        if self.reference_lowpass_s is None:
            object.__setattr__(self, "reference_lowpass_s",
                               DEFAULT_REFERENCE_LOWPASS_S if self.ik else 0.0)
        for name in ("backward_delay_s", "jitter_buffer_s", "tail_s", "reference_lowpass_s"):
            value = getattr(self, name)
            if not (value >= 0 and value < 3600):
                raise ConfigError(f"{name.replace('_s', '').replace('_', ' ')} must be "
                                  f"between 0 and 3600 s, got {value}")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ConfigError(f"the seed must be a whole number >= 0, got {self.seed!r}")
        if not self.tick_rate_hz > 0 or not self.controller_rate_hz > 0:
            raise ConfigError("rates must be positive")
        if self.tick_rate_hz % self.controller_rate_hz:
            raise ConfigError("the tick rate must be a multiple of the controller rate")
        if self.ik_options:
            from teleoplog.control.config import IKConfig

            known = {f.name for f in fields(IKConfig)}
            unknown = sorted(str(k) for k in self.ik_options if k not in known)
            if unknown:
                raise ConfigError(f"unknown IK option {unknown[0]!r}")
            IKConfig(**self.ik_options)  # its values checked here, not mid-replay

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> ReplayConfig:
        """A configuration from plain data (a manifest, a batch job); unknown keys refused."""
        if not isinstance(values, Mapping):
            raise ConfigError(f"a replay configuration is a mapping, got {type(values).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(str(k) for k in values if k not in known)
        if unknown:
            raise ConfigError(f"unknown replay option {unknown[0]!r} (known: "
                              f"{', '.join(sorted(known))})")
        try:
            return cls(**values)
        except TypeError as error:  # a value of the wrong kind, e.g. a list for a number
            raise ConfigError(f"bad replay configuration: {error}") from None

    @classmethod
    def preset(cls, name: str, **values: Any) -> ReplayConfig:
        """A configuration under preset ``name`` ("default" or "paper": the paper's S1 and
        S17-S29 as printed, docs/architecture.md); ``values`` as for the constructor, their
        ``predictor_options`` and ``ik_options`` over the preset's."""
        from teleoplog.predict.presets import preset_options

        predictor, ik = preset_options(name)
        predictor.update(values.pop("predictor_options", None) or {})
        ik.update(values.pop("ik_options", None) or {})
        return cls(**values, predictor_options=predictor, ik_options=ik)

    @property
    def tick_ns(self) -> int:
        """The tick period on the replay's integer-nanosecond clock."""
        return int(round(NS_PER_S / self.tick_rate_hz))

    @property
    def controller_every(self) -> int:
        """Ticks between two sends to the controller."""
        return int(round(self.tick_rate_hz / self.controller_rate_hz))

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the provenance record (``ik_options`` only when given: the records
        of the default IK stay as they were)."""
        values = asdict(self)
        if not values["ik_options"]:
            del values["ik_options"]
        return values
