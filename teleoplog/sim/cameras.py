"""Offscreen rendering of the robot's cameras (EGL unless MUJOCO_GL says otherwise).

The OpenGL context is made here from the backend named by ``MUJOCO_GL`` at the time
the cameras are created (teleoplog.sim sets it to ``egl`` when unset), so rendering
works even if mujoco was imported earlier with another default. Where no context can
be made (no EGL library, no display) the cameras are skipped: a
:class:`CamerasUnavailable` warning says why and ``available`` is False.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from teleoplog.sim._mujoco import GL_IMPORT_ERROR, mujoco
from teleoplog.sim.model import CAMERA_NAMES

_MAX_SCENE_GEOMS = 1000


class CamerasUnavailable(UserWarning):
    """Offscreen rendering is not possible here; camera frames are skipped."""


def _gl_context_class():
    backend = os.environ.get("MUJOCO_GL", "egl").strip().lower() or "egl"
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend in ("glfw", "glx", "enable", "enabled", "on", "true", "1"):
        from mujoco.glfw import GLContext
    else:
        raise RuntimeError(f"MUJOCO_GL={backend!r} does not allow offscreen rendering")
    return GLContext


class _OffscreenRenderer:
    """One OpenGL context and MuJoCo render context for fixed-size RGB frames."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self._model = model
        self._gl = _gl_context_class()(width, height)
        self._gl.make_current()
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=_MAX_SCENE_GEOMS)
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._pixels = np.zeros((height, width, 3), dtype=np.uint8)

    def render(self, data: mujoco.MjData, camera_id: int) -> np.ndarray:
        self._gl.make_current()
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._context)
        return np.flipud(self._pixels).copy()  # OpenGL's first row is the bottom one

    def close(self) -> None:
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
            self._gl.free()


_INSTALL_HINT = (
    "on Debian: apt-get install libegl1 libgl1 libegl-mesa0, "
    "or MUJOCO_GL=osmesa with libosmesa6"
)
_FAILURE: str | None = None
"""Why rendering is impossible in this process ("" when it works; None: not tried)."""


def rendering_unavailable_reason() -> str | None:
    """None when cameras can render in this process, else why not (tried once)."""
    global _FAILURE
    if _FAILURE is None and GL_IMPORT_ERROR is not None:
        _FAILURE = f"{GL_IMPORT_ERROR}; camera frames are skipped ({_INSTALL_HINT})"
    if _FAILURE is None:
        try:
            model = mujoco.MjModel.from_xml_string(
                "<mujoco><worldbody><camera name='probe'/></worldbody></mujoco>")
            renderer = _OffscreenRenderer(model, 8, 8)
            renderer.render(mujoco.MjData(model), 0)
            renderer.close()
        except Exception as error:  # missing libraries raise ImportError, OSError, ...
            _FAILURE = (
                f"offscreen rendering (MUJOCO_GL={os.environ.get('MUJOCO_GL', '')}) failed: "
                f"{type(error).__name__}: {error}; camera frames are skipped ({_INSTALL_HINT})"
            )
        else:
            _FAILURE = ""
    return _FAILURE or None


class CameraRig:
    """The head and third-person cameras of one simulation, rendered at HxW."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int) -> None:
        self.width, self.height = width, height
        self._camera_ids = {name: model.camera(name).id for name in CAMERA_NAMES}
        self._renderer: _OffscreenRenderer | None = None
        self.unavailable_reason = rendering_unavailable_reason()
        if self.unavailable_reason is not None:
            warnings.warn(self.unavailable_reason, CamerasUnavailable, stacklevel=3)
            return
        self._renderer = _OffscreenRenderer(model, width, height)

    @property
    def available(self) -> bool:
        """True when frames can be rendered."""
        return self._renderer is not None

    def render(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """One HxWx3 uint8 frame per camera name; empty when unavailable."""
        if self._renderer is None:
            return {}
        return {name: self._renderer.render(data, camera_id)
                for name, camera_id in self._camera_ids.items()}

    def close(self) -> None:
        """Release the OpenGL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __del__(self) -> None:
        try:  # noqa: SIM105 - not contextlib: at interpreter shutdown it may be gone already
            self.close()
        except Exception:  # nothing is left to free then
            pass
