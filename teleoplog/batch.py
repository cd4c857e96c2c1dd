"""Run one job per log over a folder: a local process pool, or a Dask cluster.

A job turns an input log into an output file. Jobs whose output is already complete
(the file exists: outputs are renamed into place only when whole) are skipped unless
``force``; one failing job is reported and does not stop the others. Jobs of one
``group`` (say, the replays of one log under several networks or predictors) run one
after the other in the same worker, so they share its per-process caches (a log's
non-delayed pass, the IK's settle, the model file).

Interrupting a batch (Ctrl-C, or SIGTERM as a cluster scheduler's cancel sends) stops it
at once: jobs not started are cancelled, the worker processes are terminated (a job in
flight unwinds, so its ``.partial`` file is removed), and :class:`KeyboardInterrupt` is
raised (:class:`~teleoplog.files.signals.Terminated` for SIGTERM). Every output left behind is
whole; a re-run skips them and does the rest. A worker whose parent dies (killed, even
by SIGKILL) ends too: see :func:`_init_worker`.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from teleoplog.errors import ConfigError, TeleoplogError
from teleoplog.files.lock import OutputLock
from teleoplog.files.signals import sigterm_raises_terminated
from teleoplog.log.writer import partial_paths

WORKER_STOP_TIMEOUT_S = 5.0
"""How long a terminated worker may take to unwind its job before it is killed."""


@dataclass(frozen=True)
class Job:
    """One unit of batch work: ``function(source, target, options)``."""

    source: Path
    target: Path
    options: dict[str, Any]
    group: str | None = None
    """Jobs of one group run in one worker, in their order (None: a group of its own)."""


@dataclass(frozen=True)
class JobResult:
    """What became of one job."""

    job: Job
    status: str  # "done" | "skipped" | "failed"
    message: str = ""
    value: Any = None


def _run_one(function: Callable[[Path, Path, dict[str, Any]], Any], job: Job) -> JobResult:
    """Run a job, turning any error into a failed result (never raising)."""
    try:
        return JobResult(job, "done", value=function(job.source, job.target, job.options))
    except TeleoplogError as error:
        return JobResult(job, "failed", str(error))
    except Exception as error:  # a bug: keep the last frame so it can be found
        where = traceback.extract_tb(error.__traceback__)[-1]
        return JobResult(job, "failed", f"{type(error).__name__}: {error} "
                                        f"({Path(where.filename).name}:{where.lineno})")


def _run_group_single_threaded(function: Callable[[Path, Path, dict[str, Any]], Any],
                               jobs: Sequence[Job]) -> list[JobResult]:
    """:func:`_run_one` of each job in turn, with BLAS on one thread: workers already use
    every core.

    OpenBLAS threads spin while they wait; two workers with two threads each on two cores
    ran no faster than one worker (benchmarks/bench_replay.py: 1.2x, 1.9x once limited).
    """
    with threadpool_limits(limits=1):
        return [_run_one(function, job) for job in jobs]


_in_job = False
"""In a pool worker: whether a group of jobs is running (a SIGTERM then unwinds it)."""


class _WorkerTerminated(BaseException):
    """Raised in a pool worker's job by SIGTERM: its ``with`` blocks clean up on the way out."""


def _on_sigterm_in_worker(signum: int, frame: object) -> None:
    if _in_job:
        raise _WorkerTerminated
    os._exit(128 + signum)


PARENT_WATCH_INTERVAL_S = 0.5
"""How often a worker checks that its parent still lives (where no parent-death signal)."""
_PR_SET_PDEATHSIG = 1
"""Linux prctl(2): the signal a process gets when its parent dies."""


def _ask_for_a_signal_when_the_parent_dies() -> bool:
    """Linux: SIGTERM to this process when its parent dies (prctl PR_SET_PDEATHSIG)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _process_gone(pid: int) -> bool:
    """Whether process ``pid`` has ended (a zombie waiting to be reaped has)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state in ("Z", "X")


def _watch_parent(batch: int, first_parent: int) -> None:
    """Until the batch's process is gone, or this worker re-parented (its parent PID
    changed), then SIGTERM to self."""
    while os.getppid() == first_parent and not _process_gone(batch):
        time.sleep(PARENT_WATCH_INTERVAL_S)
    os.kill(os.getpid(), signal.SIGTERM)


def _init_worker(parent: int, start_method: str) -> None:
    """A pool worker ignores Ctrl-C (sent to the whole process group): the parent decides,
    and terminates the workers; SIGTERM unwinds the job in flight, then ends the worker.

    A worker never outlives the batch's process (``parent``, its PID): it gets SIGTERM when
    that process dies however it dies (SIGKILL included), from the kernel on Linux when it
    is the worker's parent (PR_SET_PDEATHSIG, forked workers), and from a watching thread
    everywhere (every :data:`PARENT_WATCH_INTERVAL_S`: the worker re-parented, or the
    batch's process gone; a fork server, Python 3.14's default, outlives it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm_in_worker)
    _ask_for_a_signal_when_the_parent_dies()
    first_parent = os.getppid()
    if (start_method == "fork" and first_parent != parent) or _process_gone(parent):
        os._exit(128 + signal.SIGTERM)  # died before the request was made: no signal comes
    threading.Thread(target=_watch_parent, args=(parent, first_parent), name="parent-watch",
                     daemon=True).start()


def _run_group_in_worker(function: Callable[[Path, Path, dict[str, Any]], Any],
                         jobs: Sequence[Job]) -> list[JobResult]:
    """:func:`_run_group_single_threaded` in a pool worker; on SIGTERM the job in flight
    unwinds (a :class:`~teleoplog.log.writer.LogWriter` removes its ``.partial``) and the
    worker ends without taking another job."""
    global _in_job
    try:
        _in_job = True
        return _run_group_single_threaded(function, jobs)
    except _WorkerTerminated:
        os._exit(128 + signal.SIGTERM)
    finally:
        _in_job = False


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel the jobs not started and end the workers (SIGTERM, then SIGKILL if a job
    does not unwind within :data:`WORKER_STOP_TIMEOUT_S`)."""
    # No public way to reach the workers before Python 3.14 (terminate_workers()).
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(WORKER_STOP_TIMEOUT_S)
            if process.is_alive():
                process.kill()
                process.join(WORKER_STOP_TIMEOUT_S)
    with contextlib.suppress(Exception):
        pool.shutdown(wait=True)


def _remove_partials(jobs: Sequence[Job]) -> None:
    """Remove what interrupted jobs may have left: never taken for a whole output (only the
    final name is), but not worth keeping either; a re-run redoes those jobs."""
    for job in jobs:
        try:
            lock = OutputLock(job.target)  # no one is writing it: what is left is waste
        except TeleoplogError:
            continue  # another process writes it now: its temporary file is its own
        try:
            for partial in partial_paths(job.target):
                with contextlib.suppress(OSError):
                    partial.unlink()
        finally:
            lock.release()


def grouped_by_source(jobs: Sequence[Job], workers: int) -> list[Job]:
    """The jobs with one group per source log (its replays then share a worker and its
    caches), unless there are fewer sources than workers: then grouping would leave
    workers idle, and the jobs stay as they are."""
    if len({job.source for job in jobs}) < workers:
        return list(jobs)
    return [replace(job, group=str(job.source)) for job in jobs]


def _groups(jobs: Sequence[Job], todo: Sequence[int]) -> list[list[int]]:
    """The indices in ``todo`` by group, groups in the order of their first job."""
    groups: dict[object, list[int]] = {}
    for index in todo:
        group = jobs[index].group
        groups.setdefault(("job", index) if group is None else ("group", group),
                          []).append(index)
    return list(groups.values())


MAX_WORKERS = 256
"""The most local worker processes a batch takes (each one loads the toolkit: ~100 MB)."""


def check_workers(workers: int) -> int:
    """A number of local worker processes: 1 to :data:`MAX_WORKERS` (a batch starts no
    more than it has jobs for, whatever the number)."""
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise ConfigError(f"--workers must be at least 1 (got {workers})")
    if workers > MAX_WORKERS:
        raise ConfigError(f"--workers must be at most {MAX_WORKERS} (got {workers})")
    return workers


def is_complete_log(target: Path) -> bool:
    """Whether a job's output log is there and whole: an MCAP file that reads without
    recovery (a truncated or foreign file is redone, not skipped)."""
    if not target.is_file():
        return False
    from teleoplog.log import LogReader

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a recovery warning: the answer is False anyway
        try:
            return not LogReader(target).recovered
        except TeleoplogError:
            return False


def plan_jobs(sources: Sequence[Path], roots: Sequence[Path], out_dir: Path,
              options: dict[str, Any], suffix: str = ".mcap") -> list[Job]:
    """One job per source; the target keeps the source's path below its root folder.

    When ``out_dir`` lies inside an input folder, the logs found in it are outputs, not
    inputs (a re-run would otherwise process its own outputs); ``out_dir`` may not be an
    input folder itself."""
    jobs = []
    outputs = Path(out_dir).resolve()
    folders = [Path(r).resolve() for r in roots if Path(r).is_dir()]
    if outputs in folders:
        raise ConfigError(f"the output folder {out_dir} is an input folder: its outputs "
                          "would replace its logs; give another --out")
    # An output folder inside an input folder: the logs found there are outputs.
    nested = any(outputs.is_relative_to(folder) for folder in folders)
    for source in sources:
        if nested and source.resolve().is_relative_to(outputs):
            continue
        root = next((r for r in roots if r.is_dir() and source.is_relative_to(r)), None)
        relative = source.relative_to(root) if root is not None else Path(source.name)
        target = (out_dir / relative).with_suffix(suffix)
        if not target.resolve().is_relative_to(out_dir.resolve()):
            raise ConfigError(f"output for {source} would leave the output folder")
        if target.resolve() == source.resolve():
            raise ConfigError(f"the output for {source} would replace it; give another --out")
        jobs.append(Job(source, target, options))
    first: dict[Path, Path] = {}
    for job in jobs:
        other = first.setdefault(job.target, job.source)
        if other != job.source:
            raise ConfigError(f"{other} and {job.source} would both be written to "
                              f"{job.target}; give their common parent folder instead")
    return jobs


def run_jobs(
    function: Callable[[Path, Path, dict[str, Any]], Any],
    jobs: Iterable[Job],
    workers: int = 1,
    scheduler: str | None = None,
    force: bool = False,
    on_result: Callable[[JobResult], None] | None = None,
    handle_signals: bool = True,
    complete: Callable[[Path], bool] = Path.exists,
) -> list[JobResult]:
    """Run ``function`` over ``jobs``; results in job order.

    ``workers`` > 1 uses a local process pool; ``scheduler`` (an address such as
    ``tcp://host:8786``, or a ``distributed.Client``) runs on a Dask cluster.
    On Ctrl-C the batch stops (see the module's docstring) and KeyboardInterrupt is
    raised; with ``handle_signals`` (called from the main thread), SIGTERM does the same
    and raises :class:`~teleoplog.files.signals.Terminated`. A job whose output is ``complete``
    (by default: it exists; :func:`is_complete_log` for logs) is skipped unless ``force``.
    No more worker processes start than there are groups of jobs to run.
    """
    check_workers(workers)
    jobs = list(jobs)
    results: dict[int, JobResult] = {}
    todo = []
    for index, job in enumerate(jobs):
        if not force and complete(job.target):
            results[index] = JobResult(job, "skipped", "output already complete")
            if on_result:
                on_result(results[index])
        else:
            todo.append(index)

    def record(index: int, result: JobResult) -> None:
        results[index] = result
        if on_result:
            on_result(result)

    groups = _groups(jobs, todo)
    with sigterm_raises_terminated(handle_signals):
        if scheduler is not None:
            _run_on_dask(function, jobs, groups, scheduler, record)
            return [results[i] for i in range(len(jobs))]
        try:
            if workers == 1 or len(groups) <= 1:
                for group in groups:
                    for index in group:
                        record(index, _run_one(function, jobs[index]))
            else:
                _run_in_pool(function, jobs, groups, workers, record)
        except BaseException:  # interrupted: every job has ended, none is writing
            _remove_partials([jobs[i] for i in todo if i not in results])
            raise
    return [results[i] for i in range(len(jobs))]


def _run_in_pool(function, jobs: list[Job], groups: list[list[int]], workers: int,
                 record: Callable[[int, JobResult], None]) -> None:
    """The groups on a local process pool; interrupted, it stops at once (:func:`_stop_pool`)."""
    context = multiprocessing.get_context()
    pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(groups)), mp_context=context,
                                  initializer=_init_worker,
                                  initargs=(os.getpid(), context.get_start_method()))
    try:
        futures = {pool.submit(_run_group_in_worker, function,
                               [jobs[i] for i in group]): group for group in groups}
        for future in cf.as_completed(futures):
            for index, result in zip(futures[future], future.result(), strict=True):
                record(index, result)
    except BaseException:
        _stop_pool(pool)
        raise
    pool.shutdown(wait=True)


def _run_on_dask(function, jobs: list[Job], groups: list[list[int]], scheduler: Any,
                 record: Callable[[int, JobResult], None]) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ConfigError("--scheduler needs the 'cluster' extra: "
                          "pip install 'teleoplog[cluster]'") from None
    own_client = isinstance(scheduler, str)
    try:
        client = Client(scheduler, timeout=5) if own_client else scheduler
    except (OSError, TimeoutError) as error:
        raise ConfigError(f"cannot reach the Dask scheduler {scheduler}: {error}") from None
    futures: dict[Any, tuple[int, ...]] = {}
    try:
        futures = {client.submit(_run_group_single_threaded, function,
                                 [jobs[i] for i in group], pure=False): tuple(group)
                   for group in groups}
        for future in as_completed(futures):
            for index, result in zip(futures[future], future.result(), strict=True):
                record(index, result)
    except BaseException:
        # Interrupted: nothing more starts; a job already running on a worker (a thread
        # there, which cannot be stopped) ends on its own, its output whole or not at all.
        with contextlib.suppress(Exception):
            client.cancel(list(futures), force=True)
        raise
    finally:
        if own_client:
            client.close()
