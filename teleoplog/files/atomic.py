"""Files that appear whole or not at all: written beside the target, then renamed.

Every output of the toolkit is written here (logs through :class:`AtomicFile`, the rest
through the ``*_atomically`` functions):

- the writer holds the output's lock (:class:`~teleoplog.files.lock.OutputLock`) from
  before the temporary file exists until after the rename: a second writer of the same
  path is refused, naming the first one's PID;
- the temporary file is ``.NAME.<pid>.<random>.partial`` in the output's folder, created
  with ``O_CREAT | O_EXCL | O_NOFOLLOW``: never a file that exists, never through a link,
  never another writer's;
- its bytes are fsynced, then it is renamed to the final name, then the folder is
  fsynced; the rename never replaces a symbolic link or anything but a regular file
  (refused: ConfigError, and the temporary file is removed).

The temporary file is created like ``open(path, "w")`` creates a file (mode 0o666 less the
umask), not like :func:`tempfile.mkstemp` (0o600): an output has the same permissions
whichever writer made it.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

from teleoplog.errors import ConfigError
from teleoplog.files.lock import OutputLock

OUTPUT_MODE = 0o666
"""The mode outputs are created with; the process's umask applies, as for ``open()``."""
PARTIAL_SUFFIX = ".partial"
"""How a temporary output file's name ends (``.NAME.<pid>.<random>.partial``)."""


def check_output_file(value: str | os.PathLike[str]) -> Path:
    """An output file's path as the user typed it: refused (ConfigError) if it names a
    folder, existing or not (``out/`` or ``out\\``: :class:`~pathlib.Path` would drop the
    separator and write a file named ``out``), or a symbolic link (an output is never
    written through a link, nor replaces one)."""
    text = os.fspath(value)
    separators = (os.sep,) + ((os.altsep,) if os.altsep else ())
    if text.endswith(separators):
        raise ConfigError(f"the output {text} is a folder (it ends in {text[-1]!r}); "
                          f"give a file name")
    path = Path(text)
    check_replaceable(path)
    return path


def check_replaceable(path: Path) -> None:
    """Refuse (ConfigError) a final name that is a symbolic link, a folder or not a regular
    file: a rename would replace it (a link's target is never written, but the link is
    someone's)."""
    try:
        mode = os.lstat(path).st_mode
    except (FileNotFoundError, NotADirectoryError) as error:
        if isinstance(error, NotADirectoryError):
            raise ConfigError(f"cannot write {path}: a part of its folder is a file") from None
        return
    except OSError as error:
        raise ConfigError(f"cannot write {path}: {error.strerror or error}") from None
    if stat.S_ISDIR(mode):
        raise ConfigError(f"the output {path} is a folder; give a file name")
    if stat.S_ISLNK(mode):
        raise ConfigError(f"the output {path} is a symbolic link; an output is never "
                          f"written through a link: remove it or give another name")
    if not stat.S_ISREG(mode):
        raise ConfigError(f"the output {path} exists and is not a regular file; "
                          f"give another name")


def leftover_partials(target: Path) -> list[Path]:
    """The temporary files writers of ``target`` left (killed before they finished), the
    older naming scheme (``NAME.partial``) included: regular files only (a link planted
    under such a name is no writer's, and is never used)."""
    folder = target.parent if str(target.parent) else Path(".")
    try:
        found = list(folder.glob(f".{_glob_escape(target.name)}.*{PARTIAL_SUFFIX}"))
    except OSError:
        found = []
    found.append(target.with_name(target.name + PARTIAL_SUFFIX))
    return sorted(path for path in found if _is_regular_file(path))


def _is_regular_file(path: Path) -> bool:
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _glob_escape(name: str) -> str:
    return "".join(f"[{c}]" if c in "*?[" else c for c in name)


def prepare_output_folder(path: Path) -> Path:
    """The folder of the output ``path``, made if need be (ConfigError if it cannot be)."""
    folder = path.parent if str(path.parent) else Path(".")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise ConfigError(f"cannot write {path}: {folder} is not a folder") from None
    except OSError as error:
        raise ConfigError(f"cannot write {path}: {error.strerror or error}") from None
    return folder


def create_temporary(target: Path) -> tuple[int, Path]:
    """A new temporary file for ``target`` in its folder: ``.NAME.<pid>.<random>.partial``,
    created exclusively and never through a link; returns its descriptor and path."""
    folder = target.parent if str(target.parent) else Path(".")
    flags = (os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW
             | getattr(os, "O_CLOEXEC", 0))
    for _ in range(100):
        temporary = folder / f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}{PARTIAL_SUFFIX}"
        try:
            return os.open(temporary, flags, OUTPUT_MODE), temporary
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(target))


def fsync_directory(directory: Path) -> None:
    """Make a rename in ``directory`` durable (where the platform allows it)."""
    with contextlib.suppress(OSError):
        handle = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(handle)
        finally:
            os.close(handle)


def publish(temporary: Path, target: Path) -> None:
    """Rename the finished ``temporary`` to ``target`` (never over a link or a folder)."""
    check_replaceable(target)
    os.replace(temporary, target)
    fsync_directory(target.parent if str(target.parent) else Path("."))


class AtomicFile:
    """A binary output written to a temporary file and renamed into place by
    :meth:`commit`; :meth:`abort` removes it (or keeps it, ``keep_on_error``: a live
    recording keeps what it captured). The output's lock is held from the start to the
    end (``wait_for_lock``: wait for another writer rather than refuse, for caches), or
    is the caller's ``lock`` (taken on the same path, released by the caller).
    """

    def __init__(self, target: str | os.PathLike[str], *, keep_on_error: bool = False,
                 wait_for_lock: bool = False, lock: OutputLock | None = None) -> None:
        self.target = Path(target)
        self.keep_on_error = keep_on_error
        check_replaceable(self.target)
        prepare_output_folder(self.target)
        self._own_lock = lock is None
        self._lock = OutputLock(self.target, wait=wait_for_lock) if lock is None else lock
        try:
            handle, self.temporary = create_temporary(self.target)
        except BaseException:
            self._release_lock()
            raise
        self.stream: IO[bytes] = os.fdopen(handle, "wb")
        self._done = False

    def commit(self) -> Path:
        """Flush and fsync the bytes, close, rename into place; returns the final path."""
        if self._done:
            return self.target
        self._done = True
        try:
            try:
                self.stream.flush()
                os.fsync(self.stream.fileno())  # the bytes are on disk before the name says so
            finally:
                self.stream.close()
            publish(self.temporary, self.target)
        except BaseException:
            if not self.keep_on_error:
                self.temporary.unlink(missing_ok=True)
            raise
        finally:
            self._release_lock()
        return self.target

    def abort(self) -> None:
        """Stop: close, and remove the temporary file unless ``keep_on_error``."""
        if self._done:
            return
        self._done = True
        try:
            self.stream.close()
        finally:
            if not self.keep_on_error:
                self.temporary.unlink(missing_ok=True)
            self._release_lock()

    def _release_lock(self) -> None:
        if self._own_lock:
            self._lock.release()

    def __enter__(self) -> AtomicFile:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()


def write_atomically(path: Path, write: Callable[[IO[bytes]], Any], *,
                     wait_for_lock: bool = False) -> None:
    """``write(stream)`` into ``path`` (binary), which appears whole or not at all."""
    with AtomicFile(path, wait_for_lock=wait_for_lock) as output:
        write(output.stream)


def save_npz_atomically(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """``np.savez`` into ``path``, which appears whole or not at all."""
    write_atomically(path, lambda stream: np.savez(stream, **arrays))


def write_bytes_atomically(path: Path, data: bytes, *, wait_for_lock: bool = False) -> None:
    """Write ``data`` into ``path``, which appears whole or not at all."""
    write_atomically(path, lambda stream: stream.write(data), wait_for_lock=wait_for_lock)


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` into ``path`` (UTF-8, newlines as given), whole or not at all."""
    write_atomically(path, lambda stream: stream.write(text.encode()))
