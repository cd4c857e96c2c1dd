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
    with pytest.raises(ConfigError, match="same output"):
        plan_jobs([first, second], [], tmp_path / "out", {})


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    sources = _inputs(tmp_path)
    jobs = [Job(s, tmp_path / "out" / s.name, {}) for s in sources]
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        results = run_jobs(copy_upper, jobs, scheduler=client)
    assert [r.status for r in results] == ["done"] * 3
    assert (tmp_path / "out" / "c.mcap").read_text() == "C"
