"""Run one job per log over a folder: a local process pool, or a Dask cluster.

A job turns an input log into an output file. Jobs whose output is already complete
(the file exists: outputs are renamed into place only when whole) are skipped unless
``force``; one failing job is reported and does not stop the others. Jobs of one
``group`` (say, the replays of one log under several networks or predictors) run one
after the other in the same worker, so they share its per-process caches (a log's
non-delayed pass, the IK's settle, the model file).
"""

from __future__ import annotations

import concurrent.futures as cf
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from teleoplog.errors import ConfigError, TeleoplogError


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


def check_workers(workers: int) -> int:
    """A number of local worker processes: at least 1."""
    if not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"--workers must be at least 1 (got {workers})")
    return workers


def plan_jobs(sources: Sequence[Path], roots: Sequence[Path], out_dir: Path,
              options: dict[str, Any], suffix: str = ".mcap") -> list[Job]:
    """One job per source; the target keeps the source's path below its root folder."""
    jobs = []
    for source in sources:
        root = next((r for r in roots if r.is_dir() and source.is_relative_to(r)), None)
        relative = source.relative_to(root) if root is not None else Path(source.name)
        target = (out_dir / relative).with_suffix(suffix)
        if not target.resolve().is_relative_to(out_dir.resolve()):
            raise ConfigError(f"output for {source} would leave the output folder")
        if target.resolve() == source.resolve():
            raise ConfigError(f"the output for {source} would replace it; give another --out")
        jobs.append(Job(source, target, options))
    targets = [j.target for j in jobs]
    if len(set(targets)) != len(targets):
        raise ConfigError("two inputs map to the same output file; give distinct folders")
    return jobs


def run_jobs(
    function: Callable[[Path, Path, dict[str, Any]], Any],
    jobs: Iterable[Job],
    workers: int = 1,
    scheduler: str | None = None,
    force: bool = False,
    on_result: Callable[[JobResult], None] | None = None,
) -> list[JobResult]:
    """Run ``function`` over ``jobs``; results in job order.

    ``workers`` > 1 uses a local process pool; ``scheduler`` (an address such as
    ``tcp://host:8786``, or a ``distributed.Client``) runs on a Dask cluster.
    """
    check_workers(workers)
    jobs = list(jobs)
    results: dict[int, JobResult] = {}
    todo = []
    for index, job in enumerate(jobs):
        if job.target.exists() and not force:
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
    if scheduler is not None:
        _run_on_dask(function, jobs, groups, scheduler, record)
    elif workers == 1 or len(groups) <= 1:
        for group in groups:
            for index in group:
                record(index, _run_one(function, jobs[index]))
    else:
        with cf.ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_run_group_single_threaded, function,
                                   [jobs[i] for i in group]): group for group in groups}
            for future in cf.as_completed(futures):
                for index, result in zip(futures[future], future.result(), strict=True):
                    record(index, result)
    return [results[i] for i in range(len(jobs))]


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
    try:
        futures = {client.submit(_run_group_single_threaded, function,
                                 [jobs[i] for i in group], pure=False): tuple(group)
                   for group in groups}
        for future in as_completed(futures):
            for index, result in zip(futures[future], future.result(), strict=True):
                record(index, result)
    finally:
        if own_client:
            client.close()
