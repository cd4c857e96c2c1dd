"""The batch runner: process pool, skipping complete outputs, failures reported."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplog.batch import Job, plan_jobs, run_jobs
from teleoplog.errors import ConfigError, TeleoplogError


def copy_upper(source: Path, target: Path, options: dict) -> int:
    text = source.read_text()
    if "bad" in text:
        raise TeleoplogError(f"{source.name} is bad")
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text.upper() + options.get("suffix", ""))
    return len(text)


def _inputs(tmp_path: Path, names=("a", "b", "c")) -> list[Path]:
    folder = tmp_path / "in" / "sub"
    folder.mkdir(parents=True)
    paths = []
    for name in names:
        path = folder / f"{name}.mcap"
        path.write_text("bad" if name == "bad" else name)
        paths.append(path)
    return paths


@pytest.mark.parametrize("workers", [1, 2])
def test_runs_every_job_and_keeps_layout(tmp_path, workers):
    sources = _inputs(tmp_path)
    jobs = plan_jobs(sources, [tmp_path / "in"], tmp_path / "out", {"suffix": "!"})
    results = run_jobs(copy_upper, jobs, workers=workers)
    assert [r.status for r in results] == ["done"] * 3
    assert (tmp_path / "out" / "sub" / "b.mcap").read_text() == "B!"


def test_one_bad_file_does_not_stop_the_rest(tmp_path):
    sources = _inputs(tmp_path, ("a", "bad", "c"))
    jobs = plan_jobs(sources, [tmp_path / "in"], tmp_path / "out", {})
    results = run_jobs(copy_upper, jobs, workers=2)
    assert [r.status for r in results] == ["done", "failed", "done"]
    assert "bad.mcap is bad" in results[1].message


def test_rerun_skips_complete_outputs_unless_forced(tmp_path):
    sources = _inputs(tmp_path)
    jobs = plan_jobs(sources, [tmp_path / "in"], tmp_path / "out", {})
    run_jobs(copy_upper, jobs)
    assert {r.status for r in run_jobs(copy_upper, jobs)} == {"skipped"}
    assert {r.status for r in run_jobs(copy_upper, jobs, force=True)} == {"done"}


def test_bad_worker_count_and_colliding_outputs(tmp_path):
    with pytest.raises(ConfigError):
        run_jobs(copy_upper, [], workers=0)
    first, second = tmp_path / "x" / "a.mcap", tmp_path / "y" / "a.mcap"
    with pytest.raises(ConfigError, match="would both be written to"):
        plan_jobs([first, second], [], tmp_path / "out", {})


@pytest.mark.extra
def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="needs the 'cluster' extra (dask)")
    sources = _inputs(tmp_path)
    jobs = [Job(s, tmp_path / "out" / s.name, {}) for s in sources]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        results = run_jobs(copy_upper, jobs, scheduler=client)
    assert [r.status for r in results] == ["done"] * 3
    assert (tmp_path / "out" / "c.mcap").read_text() == "C"


def where_and_when(source: Path, target: Path, options: dict) -> tuple[int, int, int]:
    """(process, this process's call count, job number): who ran a job, and in what order."""
    import os

    where_and_when.calls = getattr(where_and_when, "calls", 0) + 1
    if options.get("fail"):
        raise TeleoplogError("failing on purpose")
    return os.getpid(), where_and_when.calls, options["n"]


@pytest.mark.parametrize("workers", [1, 2])
def test_the_jobs_of_a_group_run_in_one_worker_in_their_order(tmp_path, workers):
    groups = ["a", "b", "a", "c", "b", "a", None, None]
    jobs = [Job(tmp_path / f"{n}.mcap", tmp_path / "out" / f"{n}.mcap",
                {"n": n, "fail": n == 2}, group) for n, group in enumerate(groups)]
    results = run_jobs(where_and_when, jobs, workers=workers)
    assert [r.job.options["n"] for r in results] == list(range(len(jobs)))  # job order
    assert results[2].status == "failed" and "on purpose" in results[2].message
    done = {r.job.options["n"]: r.value for r in results if r.status == "done"}
    for group in ("a", "b"):
        members = [n for n, g in enumerate(groups) if g == group and n in done]
        assert len({done[n][0] for n in members}) == 1          # one process
        calls = [done[n][1] for n in members]
        assert calls == sorted(calls)                           # in their order
    if workers == 1:  # sequential: group a's jobs 0, 2 (failing) and 5 back to back
        assert done[5][1] - done[0][1] == 2 and done[1][1] == done[5][1] + 1


@pytest.mark.extra
def test_dask_runs_a_group_in_one_worker(tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="needs the 'cluster' extra (dask)")
    jobs = [Job(tmp_path / f"{n}.mcap", tmp_path / "out" / f"{n}.mcap", {"n": n},
                "one" if n % 2 else "two") for n in range(6)]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        results = run_jobs(where_and_when, jobs, scheduler=client)
    assert [r.status for r in results] == ["done"] * 6
    for parity in (0, 1):
        members = [r.value for r in results if r.job.options["n"] % 2 == parity]
        assert len({pid for pid, _, _ in members}) == 1
        assert [calls for _, calls, _ in members] == sorted(calls for _, calls, _ in members)


def test_jobs_are_grouped_by_source_only_when_every_worker_gets_a_group(tmp_path):
    from teleoplog.batch import grouped_by_source

    logs = [tmp_path / f"{name}.mcap" for name in ("a", "b", "a", "b", "c")]
    jobs = [Job(log, tmp_path / "out" / f"{n}.mcap", {}) for n, log in enumerate(logs)]
    grouped = grouped_by_source(jobs, workers=2)
    assert [job.group for job in grouped] == [str(log) for log in logs]
    assert [job.target for job in grouped] == [job.target for job in jobs]
    assert grouped_by_source(jobs, workers=3)[0].group is not None
    assert all(job.group is None for job in grouped_by_source(jobs, workers=4))


def test_an_output_folder_around_the_inputs_keeps_them_as_inputs(tmp_path):
    """--out a parent of the input folder: its logs are inputs still (only an output
    folder inside an input folder holds outputs to leave out)."""
    sources = _inputs(tmp_path)
    jobs = plan_jobs(sources, [tmp_path / "in"], tmp_path, {})
    assert sorted(j.source for j in jobs) == sorted(sources)
    inside = plan_jobs(sources + [tmp_path / "in" / "out" / "a.mcap"], [tmp_path / "in"],
                       tmp_path / "in" / "out", {})
    assert sorted(j.source for j in inside) == sorted(sources)
    with pytest.raises(ConfigError, match="is an input folder"):
        plan_jobs(sources, [tmp_path / "in"], tmp_path / "in", {})
