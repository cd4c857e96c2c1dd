"""One advisory lock per output path: a second writer is refused, naming the holder.

Every writer of an output (a log, a model, a recording, a report) holds the lock of its
final path while it writes: ``flock`` on a hidden ``.NAME.lock`` in the output's folder,
which holds the holder's PID. Another process asking for the same path is refused at
once with :class:`OutputBusy` (one line naming that PID; the CLI exits 2). The lock ends
with the process however it ends (the kernel drops a dead process's ``flock``); a lock
file a killed holder left behind is taken over, never obeyed.

The lock file is opened without following a link (``O_NOFOLLOW``) and checked to be
the one under its name once locked (a lock removed and made again meanwhile is
retried), so a planted link or a release racing an acquire never lets two writers in.
In one process, a second writer is refused as well, unless the first took the lock
``shared``: a command takes the lock of its ``--out`` so when it starts, and the writer
that takes it again when it writes joins it.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import threading
import time
from pathlib import Path

from teleoplog.errors import ConfigError

LOCK_MODE = 0o666
"""The mode lock files are created with (less the umask), as outputs are."""
_PID_READ_ATTEMPTS = 20
"""A holder writes its PID just after it locks: a refused writer re-reads this often..."""
_PID_READ_PAUSE_S = 0.005
"""...this long apart before it names no PID."""


class OutputBusy(ConfigError):
    """Another process writes the same output path."""

    def __init__(self, target: Path, holder: int | None) -> None:
        who = f"PID {holder}" if holder else "PID not known yet"
        super().__init__(f"{target} is being written by another writer ({who}); "
                         f"wait for it to finish or give another output")
        self.target = target
        self.holder = holder


def lock_path(target: Path) -> Path:
    """The hidden lock file of an output: ``.NAME.lock`` beside it."""
    return target.with_name(f".{target.name}.lock")


def _read_holder(path: Path) -> int | None:
    """The PID written in a lock file, or None (not written yet, gone, or not a PID)."""
    for _ in range(_PID_READ_ATTEMPTS):
        try:
            handle = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
        except OSError:
            return None
        try:
            text = os.read(handle, 32).decode("ascii", "replace").strip()
        except OSError:
            text = ""
        finally:
            os.close(handle)
        if text.isdigit():
            return int(text)
        time.sleep(_PID_READ_PAUSE_S)
    return None


def _open_lock_file(path: Path) -> int:
    """The lock file, created if need be, never through a link (refused: ConfigError)."""
    flags = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC
    try:
        handle = os.open(path, flags, LOCK_MODE)
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise ConfigError(f"the lock file {path} is a symbolic link; remove it") from None
        raise ConfigError(f"cannot write in {path.parent}: {error.strerror or error} "
                          f"(creating the lock file {path.name})") from None
    if not stat.S_ISREG(os.fstat(handle).st_mode):
        os.close(handle)
        raise ConfigError(f"the lock file {path} is not a regular file; remove it")
    return handle


def _same_file(handle: int, path: Path) -> bool:
    """Whether ``path`` still names the file open as ``handle``."""
    try:
        named = os.stat(path, follow_symlinks=False)
    except OSError:
        return False
    mine = os.fstat(handle)
    return (named.st_dev, named.st_ino) == (mine.st_dev, mine.st_ino)


class _Held:
    """A lock this process holds: its file, how many users share it, who took it."""

    def __init__(self, handle: int, path: Path, shared: bool) -> None:
        self.handle = handle
        self.path = path
        self.shared = shared
        self.users = 1
        self.pid = os.getpid()


_held: dict[str, _Held] = {}
_held_guard = threading.Lock()


def _key(target: Path) -> str:
    return os.path.abspath(lock_path(target))


class OutputLock:
    """The lock of ``target``'s path, held until :meth:`release` (or the ``with`` block
    ends, or the process does). ``wait`` blocks until the holder is done instead of
    refusing (for caches, where both writers write the same bytes). ``shared``: later
    takers in this process join this lock instead of being refused (the CLI takes its
    ``--out`` so, for the writer deep inside the command)."""

    def __init__(self, target: str | os.PathLike[str], *, wait: bool = False,
                 shared: bool = False) -> None:
        self.target = Path(target)
        self._key = _key(self.target)
        self._released = True
        with _held_guard:
            held = _held.get(self._key)
            if held is not None and held.pid == os.getpid():
                if not held.shared:
                    raise OutputBusy(self.target, held.pid)
                held.users += 1
            else:
                # Held by the parent a worker was forked from: not this process's lock.
                _held.pop(self._key, None)
                _held[self._key] = self._acquire(wait, shared)
            self._released = False

    def _acquire(self, wait: bool, shared: bool) -> _Held:
        import fcntl

        path = lock_path(self.target)
        while True:
            handle = _open_lock_file(path)
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except BlockingIOError:
                os.close(handle)
                raise OutputBusy(self.target, _read_holder(path)) from None
            except BaseException:
                os.close(handle)
                raise
            if _same_file(handle, path):
                break
            os.close(handle)  # released and removed while we waited for it: again
        os.ftruncate(handle, 0)
        os.write(handle, f"{os.getpid()}\n".encode())
        return _Held(handle, path, shared)

    def release(self) -> None:
        """Give the lock up (idempotent); the last user removes the lock file, then
        unlocks it (a writer that opened the removed file retries on the new one)."""
        with _held_guard:
            if self._released:
                return
            self._released = True
            held = _held.get(self._key)
            if held is None or held.pid != os.getpid():
                return
            held.users -= 1
            if held.users > 0:
                return
            del _held[self._key]
            with contextlib.suppress(OSError):
                if _same_file(held.handle, held.path):
                    os.unlink(held.path)
            os.close(held.handle)

    def __enter__(self) -> OutputLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
