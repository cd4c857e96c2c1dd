"""Offscreen rendering of the robot's cameras (EGL by default, see teleoplog.sim._mujoco).

Where no OpenGL context can be made (no EGL library, no display), the cameras are
skipped: a :class:`CamerasUnavailable` warning is issued once and ``available`` is False.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from teleoplog.sim._mujoco import mujoco
from teleoplog.sim.model import CAMERA_NAMES


class CamerasUnavailable(UserWarning):
    """Offscreen rendering is not possible here; camera frames are skipped."""


_FAILURE: str | None = None
"""Why the last attempt to render failed (a context failure does not heal in-process)."""


def rendering_unavailable_reason() -> str | None:
    """None when cameras can render in this process, else why not (tries once)."""
    global _FAILURE
    if _FAILURE is None:
        try:
            model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
            with mujoco.Renderer(model, 8, 8) as renderer:
                renderer.render()
        except Exception as error:  # mujoco raises several kinds for a missing GL
            _FAILURE = (
                f"offscreen rendering with MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r} "
                f"failed ({type(error).__name__}: {error}); camera frames are skipped "
                "(install libegl1 and libgl1 / libegl-mesa0, or set MUJOCO_GL=osmesa)"
            )
        else:
            _FAILURE = ""
    return _FAILURE or None


class CameraRig:
    """The head and third-person cameras of one simulation, rendered at HxW."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self.width, self.height = width, height
        self._renderer = None
        reason = rendering_unavailable_reason()
        if reason is not None:
            warnings.warn(reason, CamerasUnavailable, stacklevel=3)
            self.unavailable_reason: str | None = reason
            return
        self._renderer = mujoco.Renderer(model, height, width)
        self.unavailable_reason = None

    @property
    def available(self) -> bool:
        """True when frames can be rendered."""
        return self._renderer is not None

    def render(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """One HxWx3 uint8 frame per camera name; empty when unavailable."""
        if self._renderer is None:
            return {}
        frames = {}
        for name in CAMERA_NAMES:
            self._renderer.update_scene(data, camera=name)
            frames[name] = self._renderer.render().copy()
        return frames

    def close(self) -> None:
        """Release the OpenGL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
