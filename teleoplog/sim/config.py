"""Configuration of a simulation: the model, the cameras, when the robot counts as fallen."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.sim.model import MAX_CAMERA_SIZE, ModelConfig

IMAGE_FORMATS = ("jpeg", "png")


@dataclass(frozen=True)
class CameraConfig:
    """The robot's cameras: image size, rate and encoding (sensor_msgs/CompressedImage)."""

    enabled: bool = True
    width: int = 160
    height: int = 120
    rate_hz: float = 10.0
    image_format: str = "jpeg"
    jpeg_quality: int = 85

    def __post_init__(self) -> None:
        if not (0 < self.width <= MAX_CAMERA_SIZE[0] and 0 < self.height <= MAX_CAMERA_SIZE[1]):
            raise ConfigError(
                f"camera size must be within 1x1 and {MAX_CAMERA_SIZE[0]}x{MAX_CAMERA_SIZE[1]}, "
                f"got {self.width}x{self.height}"
            )
        if not (np.isfinite(self.rate_hz) and 0 < self.rate_hz <= 100):
            raise ConfigError(f"camera rate must be in (0, 100] Hz, got {self.rate_hz}")
        if self.image_format not in IMAGE_FORMATS:
            raise ConfigError(
                f"image format must be one of {', '.join(IMAGE_FORMATS)}, got {self.image_format!r}"
            )
        if not (1 <= self.jpeg_quality <= 95):
            raise ConfigError(f"JPEG quality must be in [1, 95], got {self.jpeg_quality}")


@dataclass(frozen=True)
class SimConfig:
    """A simulation of the iCub executing joint commands.

    ``settle_time_s``: physics time the robot stands in its initial posture at reset.
    The robot is *fallen* (and stays so) once its base is more than
    ``fall_height_drop_m`` below where its joints would hold it standing flat on a sole
    (a tilt of the whole robot, not a crouch), or neither foot has pressed the
    floor with more than ``contact_force_threshold_n`` for ``contact_loss_s``, or a body
    part other than the feet touches the floor.
    ``cache_dir``: where to keep the compiled model (``.mjb``) between processes; None
    keeps it in this process only.
    """

    model: ModelConfig = field(default_factory=ModelConfig)
    cameras: CameraConfig = field(default_factory=CameraConfig)
    settle_time_s: float = 1.0
    fall_height_drop_m: float = 0.2
    contact_loss_s: float = 0.05
    contact_force_threshold_n: float = 1.0
    cache_dir: Path | None = None

    def __post_init__(self) -> None:
        for name in ("settle_time_s", "contact_loss_s", "contact_force_threshold_n"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ConfigError(f"{name} must be a finite non-negative number, got {value}")
        if not (np.isfinite(self.fall_height_drop_m) and self.fall_height_drop_m > 0):
            raise ConfigError(f"fall_height_drop_m must be positive, got {self.fall_height_drop_m}")
