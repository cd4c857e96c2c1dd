"""Interrupting a batch: Ctrl-C (SIGINT to the process group) and SIGTERM (a cluster
scheduler's cancel, to the parent only) stop it at once, leave no worker behind, no
``.partial`` file, only whole outputs; a re-run does the rest. Ctrl-C exits 130, SIGTERM
143 (128 + the signal), each with one line.

Real subprocesses, real signals; every wait is bounded by a generous timeout.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import pytest

from teleoplog.log import LogReader
from tests.hardening.inputs import ROOT, SAMPLES, cli_env

LOGS = 10
"""Replays with the IK take most of a second each: 10 on 2 workers, several seconds."""


def _wait_for(predicate, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.01)


def _group_is_gone(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    """A command in a session of its own: its process group holds it and its workers."""
    return subprocess.Popen(args, cwd=cwd, env=cli_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _stop(process: subprocess.Popen, signum: int, whole_group: bool) -> tuple[str, str]:
    """Signal the command, wait for it and for its workers to end."""
    try:
        if whole_group:
            os.killpg(process.pid, signum)
        else:
            os.kill(process.pid, signum)
        stdout, stderr = process.communicate(timeout=60)
        # The workers must end too (before the fix, SIGTERM left them hanging forever).
        _wait_for(lambda: _group_is_gone(process.pid), 30, "the workers to end")
    finally:
        if not _group_is_gone(process.pid):
            os.killpg(process.pid, signal.SIGKILL)
        if process.poll() is None:
            process.kill()
    return stdout, stderr


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("interrupt_logs")
    for i, path in enumerate(sorted((SAMPLES / "test").rglob("*.mcap"))[:LOGS]):
        shutil.copy(path, folder / f"{i}.mcap")
    return folder


@pytest.mark.parametrize(("signum", "whole_group"), [(signal.SIGINT, True),
                                                      (signal.SIGTERM, False)],
                         ids=["ctrl-c-to-the-group", "sigterm-to-the-parent"])
def test_an_interrupted_batch_stops_cleanly_and_a_rerun_does_the_rest(tmp_path, logs, models,
                                                                      signum, whole_group):
    out = tmp_path / "out"
    args = [sys.executable, "-m", "teleoplog_cli", "batch", "replay", str(logs),
            "--model", str(models["good"]), "--out", str(out), "--workers", "2"]
    process = _start(args, tmp_path)
    _wait_for(lambda: any(out.glob("*.mcap")) or process.poll() is not None, 120,
              "the first output")
    before = len(list(out.glob("*.mcap")))
    stdout, stderr = _stop(process, signum, whole_group)

    expected = (130, "interrupted") if signum == signal.SIGINT else (143, "terminated")
    assert process.returncode == expected[0], stderr
    assert stderr.strip().splitlines() == [f"teleoplog: {expected[1]}"], stderr
    assert not list(out.rglob("*.partial"))
    done = sorted(out.glob("*.mcap"))
    # It stopped: at most the 2 jobs in flight finished (before the fix, every queued job ran).
    assert 1 <= before <= len(done) <= before + 2 < LOGS
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # each output left behind is whole
        for path in done:
            LogReader(path)

    rerun = subprocess.run(args, cwd=tmp_path, env=cli_env(), capture_output=True, text=True,
                           timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert (f"{LOGS - len(done)} replayed, {len(done)} already complete, 0 failed"
            in rerun.stdout)
    assert len(list(out.glob("*.mcap"))) == LOGS and not list(out.rglob("*.partial"))


_SLOW_BATCH = textwrap.dedent("""
    import sys
    from pathlib import Path

    from teleoplog.batch import Job, run_jobs
    from tests.hardening.slow_jobs import slow_log

    out = Path(sys.argv[1])
    jobs = [Job(Path(f"{i}"), out / f"{i}.mcap", {"messages": 50}) for i in range(12)]
    try:
        if sys.argv[2] == "dask":
            from dask.distributed import Client, LocalCluster

            with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                run_jobs(slow_log, jobs, scheduler=client)
        else:
            run_jobs(slow_log, jobs, workers=int(sys.argv[2]))
    except KeyboardInterrupt as interrupt:
        print(type(interrupt).__name__, file=sys.stderr)
        sys.exit(130)
""")


@pytest.mark.parametrize("where", ["1", "2", pytest.param("dask", marks=pytest.mark.extra)])
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_run_jobs_stops_on_a_signal_in_the_middle_of_a_write(tmp_path, where, signum):
    """A job killed while it writes leaves no ``.partial``; a Dask batch does not hang."""
    if where == "dask":
        pytest.importorskip("dask.distributed", reason="needs the 'cluster' extra (dask)")
    out = tmp_path / "out"
    process = _start([sys.executable, "-c", _SLOW_BATCH, str(out), where], ROOT)
    _wait_for(lambda: any(out.glob(".*.mcap.*.partial")) or process.poll() is not None, 120,
              "a job to start writing")
    before = len(list(out.glob("*.mcap")))
    stdout, stderr = _stop(process, signum, whole_group=signum == signal.SIGINT)
    assert process.returncode == 130, stderr
    expected = "KeyboardInterrupt" if signum == signal.SIGINT else "Terminated"
    assert stderr.strip().splitlines()[-1:] == [expected], stderr
    if where != "dask":  # a Dask worker's thread ends its job on its own
        assert not list(out.glob("*.partial"))
    assert len(list(out.glob("*.mcap"))) <= before + 2  # at most the jobs in flight
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for path in out.glob("*.mcap"):
            LogReader(path)
