"""Files that appear whole or not at all: written beside the target, then renamed.

The temporary file is created like ``open(path, "w")`` creates a file (mode 0o666 less the
umask), not like :func:`tempfile.mkstemp` (0o600): an output has the same permissions
whichever writer made it.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

import numpy as np

from teleoplog.errors import ConfigError

OUTPUT_MODE = 0o666
"""The mode outputs are created with; the process's umask applies, as for ``open()``."""


def check_output_file(value: str | os.PathLike[str]) -> Path:
    """An output file's path as the user typed it: refused (ConfigError) if it names a
    folder, existing or not (``out/`` or ``out\\``: :class:`~pathlib.Path` would drop the
    separator and write a file named ``out``)."""
    text = os.fspath(value)
    separators = (os.sep,) + ((os.altsep,) if os.altsep else ())
    if text.endswith(separators):
        raise ConfigError(f"the output {text} is a folder (it ends in {text[-1]!r}); "
                          f"give a file name")
    path = Path(text)
    if path.is_dir():
        raise ConfigError(f"the output {text} is a folder; give a file name")
    return path


def _create_temporary(directory: Path, name: str) -> tuple[int, Path]:
    """A new, hidden file beside the target (O_EXCL: never one that exists)."""
    for _ in range(100):
        temporary = directory / f".{name}.{secrets.token_hex(4)}.tmp"
        try:
            return os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, OUTPUT_MODE), \
                temporary
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {directory / name}")


def _fsync_directory(directory: Path) -> None:
    """Make a rename in ``directory`` durable (where the platform allows it)."""
    with contextlib.suppress(OSError):
        handle = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(handle)
        finally:
            os.close(handle)


def _write_atomically(path: Path, mode: str, write) -> None:
    """``write(stream)`` into a temporary file in the target's folder, fsynced, renamed into
    place."""
    directory = path.parent if str(path.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    handle, temporary = _create_temporary(directory, path.name)
    try:
        with os.fdopen(handle, mode) as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())  # the bytes are on disk before the name says so
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    _fsync_directory(directory)


def save_npz_atomically(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """``np.savez`` into ``path``, which appears whole or not at all."""
    _write_atomically(path, "wb", lambda stream: np.savez(stream, **arrays))


def write_bytes_atomically(path: Path, data: bytes) -> None:
    """Write ``data`` into ``path``, which appears whole or not at all."""
    _write_atomically(path, "wb", lambda stream: stream.write(data))


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` into ``path``, which appears whole or not at all."""
    _write_atomically(path, "w", lambda stream: stream.write(text))
