"""Run many CLI cases in one process: one forked child per case, each with a timeout.

The parent imports the CLI and the libraries the commands load (once); each child runs
``cli.main(argv)`` in-process as the entry point would, with its own stdout/stderr files
(file descriptors 1 and 2, so a C library's output is caught too), /dev/null as stdin, its
own working folder, an address-space limit and an alarm. A child that outlives its
timeout is killed with its process group and counted as a hang. Forking costs a few
milliseconds where a fresh interpreter costs a second and a half: a thousand cases fit
in CI's budget.

A case may ask for its folder to be a read-only, a full or a small (64 KiB) file system:
the child enters a mount namespace of its own (``unshare(CLONE_NEWNS)``, root only) and
mounts a small tmpfs there, which vanishes with it. Where that is not allowed the case is skipped.
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import resource
import signal
import sys
import time
import traceback
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

CASE_TIMEOUT_S = 30.0
"""The longest a bad input may take to be refused (the slowest load a command does first)."""
MEMORY_LIMIT_BYTES = 6 << 30
"""A child's address space: a case that tries to allocate more fails instead of swapping."""
SKIPPED = 77
"""The exit code of a child whose file system could not be set up (no mount namespace)."""

CLONE_NEWNS = 0x00020000
MS_RDONLY = 0x1
MS_REC = 0x4000
MS_PRIVATE = 0x40000


@dataclass
class Case:
    """One command line; ``fs`` is None, ``"readonly"``, ``"full"`` or ``"small"`` (the
    file system of the case's folder)."""

    name: str
    argv: list[str]
    command: str
    cause: str
    fs: str | None = None
    folder: Path | None = None
    expect: int = 2
    """The exit code: 2 (bad input), 1 for a batch whose jobs fail one by one."""


@dataclass
class Outcome:
    """What a case did."""

    case: Case
    exit_code: int | None = None
    stdout: str = ""
    stderr: str = ""
    seconds: float = 0.0
    hung: bool = False
    killed_by: int | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def skipped(self) -> bool:
        return self.exit_code == SKIPPED


def preload() -> None:
    """Import what the commands import lazily, once, before the first fork."""
    import importlib

    for name in ("teleoplog_cli.main", "teleoplog.promp", "teleoplog.promp.training",
                 "teleoplog.control", "teleoplog.control.track", "teleoplog.retarget",
                 "teleoplog.retarget.logs", "teleoplog.sim", "teleoplog.sim.robot_log",
                 "teleoplog.analysis.evaluation", "teleoplog.analysis.ahead",
                 "teleoplog.analysis.feedback", "teleoplog.analysis.results",
                 "teleoplog.analysis.golden", "teleoplog.demo", "teleoplog.viz.recording"):
        importlib.import_module(name)


def _mount_tmpfs(folder: Path, kind: str, size: str = "64k") -> bool:
    libc = ctypes.CDLL(None, use_errno=True)
    libc.mount.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_ulong,
                           ctypes.c_char_p]
    if libc.unshare(CLONE_NEWNS) != 0:
        return False
    if libc.mount(b"none", b"/", None, MS_REC | MS_PRIVATE, None) != 0:
        return False
    flags = MS_RDONLY if kind == "readonly" else 0  # "small": 64 KiB, which fills up
    if libc.mount(b"tmpfs", os.fsencode(folder), b"tmpfs", flags,
                  f"size={size}".encode()) != 0:
        return False
    if kind == "full":  # every block taken: the first write of an output fails
        with contextlib.suppress(OSError), open(folder / ".filler", "wb") as filler:
            while True:
                filler.write(b"\0" * 4096)
                filler.flush()
    return True


def _child(case: Case, stdout_path: Path, stderr_path: Path, timeout_s: float) -> None:
    """Run the case in this (forked) process and ``os._exit`` with its exit code."""
    code = 1
    try:
        os.setpgid(0, 0)
        for fd, path in ((1, stdout_path), (2, stderr_path)):
            handle = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(handle, fd)
            os.close(handle)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        sys.stdin = io.TextIOWrapper(io.FileIO(0, "r", closefd=False))
        sys.stdout = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), line_buffering=True)
        sys.stderr = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), line_buffering=True)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.alarm(int(timeout_s) + 1)
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT_BYTES, MEMORY_LIMIT_BYTES))
        if case.folder is not None:
            case.folder.mkdir(parents=True, exist_ok=True)
            if case.fs is not None and not _mount_tmpfs(case.folder, case.fs):
                os._exit(SKIPPED)
            os.chdir(case.folder)
        from teleoplog_cli import main as entry

        warnings.resetwarnings()
        warnings.simplefilter("default")
        warnings.showwarning = entry._one_line_warning
        try:
            entry.cli.main(args=case.argv, prog_name="teleoplog", standalone_mode=True)
            code = 0
        except SystemExit as done:
            code = done.code if isinstance(done.code, int) else (0 if done.code is None else 1)
    except BaseException:  # what a user would see: the traceback, exit 1
        traceback.print_exc()
        code = 1
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(BaseException):  # the exit code is what matters now
                stream.flush()
        os._exit(code)


def run_cases(cases: Sequence[Case], workdir: Path, *, jobs: int = 2,
              timeout_s: float = CASE_TIMEOUT_S) -> list[Outcome]:
    """Every case in a forked child, ``jobs`` at a time; their outcomes, in case order."""
    preload()
    outcomes = [Outcome(case) for case in cases]
    running: dict[int, tuple[int, float, Path]] = {}
    pending = list(range(len(cases)))[::-1]
    workdir.mkdir(parents=True, exist_ok=True)
    sys.stdout.flush()
    sys.stderr.flush()
    while pending or running:
        while pending and len(running) < jobs:
            index = pending.pop()
            base = workdir / f"case{index}"
            pid = os.fork()
            if pid == 0:
                _child(cases[index], base.with_suffix(".out"), base.with_suffix(".err"),
                       timeout_s)
            running[pid] = (index, time.monotonic(), base)
        pid, status = os.waitpid(-1, os.WNOHANG)
        now = time.monotonic()
        if pid == 0:
            for child, (index, began, _) in list(running.items()):
                if now - began > timeout_s:
                    outcomes[index].hung = True
                    with contextlib.suppress(ProcessLookupError, PermissionError):
                        os.killpg(child, signal.SIGKILL)
            time.sleep(0.002)
            continue
        if pid not in running:
            continue
        index, began, base = running.pop(pid)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(pid, signal.SIGKILL)  # whatever the case left running (workers)
        outcome = outcomes[index]
        outcome.seconds = now - began
        if os.WIFEXITED(status):
            outcome.exit_code = os.WEXITSTATUS(status)
        else:
            outcome.killed_by = os.WTERMSIG(status)
        outcome.stdout = _read(base.with_suffix(".out"))
        outcome.stderr = _read(base.with_suffix(".err"))
    return outcomes


def _read(path: Path) -> str:
    try:
        return path.read_text(errors="replace")
    except OSError:
        return ""


def judge(outcome: Outcome) -> str | None:
    """Why ``outcome`` is not a proper refusal (None when it is): exit 2, exactly one
    ``teleoplog: error:`` line on stderr besides warning lines, no traceback, no hang (a
    batch's failed jobs: exit 1 and one ``failed:`` line each)."""
    if outcome.hung:
        return "hang"
    if outcome.killed_by is not None:
        return f"killed by signal {outcome.killed_by}"
    if "Traceback (most recent call last)" in outcome.stderr:
        last = [line for line in outcome.stderr.splitlines() if line.strip()][-1]
        return f"traceback: {last[:160]}"
    if outcome.exit_code != outcome.case.expect:
        return f"exit {outcome.exit_code}"
    lines = [line for line in outcome.stderr.splitlines() if line.strip()]
    errors = [line for line in lines if not line.startswith("teleoplog: warning: ")]
    if outcome.case.expect == 1:
        failed = all(line.startswith("failed: ") and len(line) > 20 for line in errors)
        return None if errors and failed else f"not one failed: line per job: {errors[:3]}"
    if len(errors) != 1:
        return f"{len(errors)} error lines: {errors[:3]}"
    if not errors[0].startswith("teleoplog: error: ") or len(errors[0]) < 25:
        return f"not a teleoplog error line: {errors[0][:160]}"
    return None
