"""Files that appear whole or not at all: written beside the target, then renamed."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np


def _write_atomically(path: Path, mode: str, write) -> None:
    """``write(stream)`` into a temporary file in the target's folder, renamed into place."""
    directory = path.parent if str(path.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=directory)
    try:
        with os.fdopen(handle, mode) as stream:
            write(stream)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def save_npz_atomically(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """``np.savez`` into ``path``, which appears whole or not at all."""
    _write_atomically(path, "wb", lambda stream: np.savez(stream, **arrays))


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` into ``path``, which appears whole or not at all."""
    _write_atomically(path, "w", lambda stream: stream.write(text))
