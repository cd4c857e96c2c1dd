"""Import MuJoCo with offscreen rendering through EGL unless the user chose a backend.

``MUJOCO_GL`` is read when mujoco is imported, so it is set here, before the import.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

__all__ = ["mujoco"]
