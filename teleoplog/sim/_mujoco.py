"""Import MuJoCo with offscreen rendering through EGL unless the user chose a backend.

``MUJOCO_GL`` is read when mujoco is imported, so it is set here, before the import.
If the backend's libraries are missing, importing mujoco fails inside PyOpenGL; then
mujoco is imported again with rendering disabled (physics works, cameras are skipped)
and :data:`GL_IMPORT_ERROR` says what failed.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

GL_IMPORT_ERROR: str | None = None
"""Why mujoco could not be imported with the ``MUJOCO_GL`` backend (None: it could)."""

try:
    import mujoco
except Exception as error:  # PyOpenGL raises AttributeError/ImportError/OSError here
    GL_IMPORT_ERROR = (
        f"importing mujoco with MUJOCO_GL={os.environ['MUJOCO_GL']} failed "
        f"({type(error).__name__}: {error})"
    )
    for name in [n for n in sys.modules
                 if n == "mujoco" or n.startswith(("mujoco.", "OpenGL"))]:
        del sys.modules[name]
    os.environ["MUJOCO_GL"] = "disable"
    import mujoco

__all__ = ["GL_IMPORT_ERROR", "mujoco"]
