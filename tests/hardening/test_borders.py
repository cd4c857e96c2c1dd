"""Issue 16, where the toolkit meets files, processes and packets it did not make.

- Links: a link planted at the old ``NAME.partial`` name (or in a batch, one pointing out
  of the output folder) is never written through, and the output is a regular file; a
  final name that is a link is refused (exit 2, one line), its target untouched.
- Two writers of one path: the second is refused at once, naming the first one's PID;
  the output is whole and the same as a single run's; a live recording survives a
  replay aimed at it.
- Processes: SIGTERM is Ctrl-C's twin (one line, exit 143, no ``.partial``); pool
  workers die with their parent, even a SIGKILLed one; ``--workers`` is bounded.
- Reach: ``stream --to`` refuses multicast and broadcast, and any non-loopback host
  without ``--allow-remote``, before a socket exists (no datagram ever leaves loopback
  here: the tests make creating a socket fail).

Real subprocesses, signals and loopback sockets; every wait is bounded.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

from teleoplog import batch as batch_module
from teleoplog.batch import Job, run_jobs
from teleoplog.data.importers.xsens import import_xsens
from teleoplog.errors import ConfigError
from teleoplog.files.atomic import leftover_partials
from teleoplog.files.lock import OutputBusy, OutputLock, lock_path
from teleoplog.log import LogReader
from teleoplog.net.address import check_destination
from teleoplog.net.logs import read_packets
from teleoplog.net.streamer import stream_log
from teleoplog.net.wire import encode_data, encode_hello
from teleoplog_cli.main import cli
from tests.hardening.inputs import ROOT, SAMPLES, cli_env, split_stderr, write_segment_csv

LOG = SAMPLES / "test" / "pick_low" / "0.mcap"
VICTIM_TEXT = "a file nobody asked the toolkit to touch\n"


def run(*args: object) -> Result:
    """The click group in-process (the same error handling as the entry point)."""
    return CliRunner().invoke(cli, [str(a) for a in args])


def _one_error(result: Result, fragment: str) -> str:
    assert result.exit_code == 2, (result.stdout, result.stderr, result.exception)
    parts = split_stderr(result.stderr)
    assert len(parts.errors) == 1, result.stderr
    assert fragment in parts.errors[0], result.stderr
    return parts.errors[0]


def _victim(folder: Path) -> Path:
    victim = folder / "victim.txt"
    victim.write_text(VICTIM_TEXT)
    return victim


def _untouched(victim: Path) -> bool:
    return victim.read_text() == VICTIM_TEXT


def _is_regular(path: Path) -> bool:
    return path.is_file() and not path.is_symlink()


# -- the commands, each with the final path of one of its outputs --------------------------
@pytest.fixture(scope="module")
def replay_output(tmp_path_factory, models) -> Path:
    out = tmp_path_factory.mktemp("replayed") / "run.mcap"
    done = run("replay", LOG, "--model", models["good"], "--no-ik", "--out", out)
    assert done.exit_code == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def xsens_csv(tmp_path_factory) -> tuple[Path, Path]:
    """An Xsens CSV and where `import xsens --task raise_hand` files its log."""
    folder = tmp_path_factory.mktemp("xsens")
    csv = write_segment_csv(folder / "csv" / "p1.csv")
    [written] = import_xsens([csv], folder / "dry", task="raise_hand")
    return csv, written.relative_to(folder / "dry")


def _command(name: str, work: Path, models, human_logs, replay_output,
             xsens_csv) -> tuple[list[object], Path]:
    """The arguments of one writer and the output it writes (under ``work``)."""
    if name == "replay":
        out = work / "out.mcap"
        return ["replay", LOG, "--model", models["good"], "--no-ik", "--out", out], out
    if name == "batch-replay":
        logs = work / "logs"
        logs.mkdir()
        shutil.copy(LOG, logs / "0.mcap")
        out = work / "out"
        return (["batch", "replay", logs, "--model", models["good"], "--no-ik", "--out", out],
                out / "0.mcap")
    if name == "import-xsens":
        csv, relative = xsens_csv
        out = work / "imported"
        return ["import", "xsens", csv, "--task", "raise_hand", "--out", out], out / relative
    if name == "record-synth":
        out = work / "synth"
        return (["record", "synth", "--dataset", "obstacles", "--out", out],
                out / "train" / "reach_bottle_table" / "0.mcap")
    if name == "track":
        out = work / "joints.mcap"
        return ["track", LOG, "--out", out], out
    if name == "retarget":
        out = work / "retargeted.mcap"
        return ["retarget", human_logs["good"], "--out", out], out
    if name == "view-rrd":
        out = work / "run.rrd"
        return ["view", replay_output, "--rrd", out], out
    if name == "record-udp":
        out = work / "live.mcap"
        return (["record", "udp", "--listen", "127.0.0.1:0", "--out", out, "--duration", "0.2"],
                out)
    raise AssertionError(name)


WRITERS = ["replay", "batch-replay", "import-xsens", "record-synth", "track", "retarget",
           "view-rrd", "record-udp"]


@pytest.mark.parametrize("writer", WRITERS)
def test_a_link_at_the_partial_name_is_never_written_through(tmp_path, writer, models,
                                                             human_logs, replay_output,
                                                             xsens_csv):
    """``OUT.partial -> victim`` (for a batch, a link out of the output folder; for `record
    udp`, a dangling one): the victim is never written, the output is a regular file."""
    work = tmp_path / "work"
    work.mkdir()
    args, out = _command(writer, work, models, human_logs, replay_output, xsens_csv)
    out.parent.mkdir(parents=True, exist_ok=True)
    link = out.with_name(out.name + ".partial")
    if writer == "record-udp":
        victim = tmp_path / "not-there.mcap"  # a dangling link: it would be created
        link.symlink_to(victim)
    else:
        victim = _victim(tmp_path)  # outside the output folder
        link.symlink_to(os.path.relpath(victim, link.parent))

    done = run(*args)

    assert done.exit_code == 0, (done.stdout, done.stderr, done.exception)
    if writer == "record-udp":
        assert not os.path.lexists(victim)
    else:
        assert _untouched(victim)
    assert _is_regular(out)
    assert link.is_symlink()  # left as it was, never followed nor replaced
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if out.suffix == ".mcap":
            LogReader(out)  # whole
    assert not leftover_partials(out)


@pytest.mark.parametrize("writer", WRITERS)
def test_a_link_at_the_final_name_is_refused_and_its_target_untouched(tmp_path, writer, models,
                                                                     human_logs, replay_output,
                                                                     xsens_csv):
    """``OUT -> victim``: refused with one line (a batch: the output would leave its
    folder), the link and its target as they were, no temporary file left."""
    work = tmp_path / "work"
    work.mkdir()
    args, out = _command(writer, work, models, human_logs, replay_output, xsens_csv)
    out.parent.mkdir(parents=True, exist_ok=True)
    victim = _victim(tmp_path)
    out.symlink_to(victim)

    done = run(*args)

    _one_error(done, "would leave the output folder" if writer == "batch-replay"
               else "is a symbolic link")
    assert _untouched(victim)
    assert out.is_symlink() and out.resolve() == victim.resolve()
    assert not leftover_partials(out)
    assert not list(tmp_path.rglob(".*.partial"))


def test_a_planted_lock_link_is_refused_and_never_followed(tmp_path):
    out = tmp_path / "out.mcap"
    victim = _victim(tmp_path)
    lock_path(out).symlink_to(victim)
    with pytest.raises(ConfigError, match="is a symbolic link"):
        OutputLock(out)
    assert _untouched(victim)


def test_a_lock_file_a_killed_writer_left_is_taken_over(tmp_path):
    out = tmp_path / "out.mcap"
    lock_path(out).write_text("999999999\n")  # its holder is gone: flock is free
    with OutputLock(out):
        assert lock_path(out).read_text() == f"{os.getpid()}\n"
    assert not lock_path(out).exists()


def test_a_second_writer_in_one_process_is_refused_unless_it_joins_a_shared_lock(tmp_path):
    out = tmp_path / "out.mcap"
    with OutputLock(out), pytest.raises(OutputBusy, match=rf"PID {os.getpid()}\b"):
        OutputLock(out)
    with OutputLock(out, shared=True), OutputLock(out):
        assert lock_path(out).exists()
    assert not lock_path(out).exists()


_CONTENDER = """
import os, sys, time
from pathlib import Path
from teleoplog.files.lock import OutputBusy, OutputLock

out, rounds = Path(sys.argv[1]), int(sys.argv[2])
held = refused = 0
deadline = time.monotonic() + 60
while held < rounds and time.monotonic() < deadline:
    try:
        lock = OutputLock(out)
    except OutputBusy:
        refused += 1
        continue
    try:  # only one holder at a time: the marker is created exclusively
        marker = os.open(out.with_name("holder"), os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        os.close(marker)
        time.sleep(0.001)
        os.unlink(out.with_name("holder"))
        held += 1
    finally:
        lock.release()
print(held, refused)
"""


def test_the_lock_admits_one_holder_at_a_time_while_its_file_comes_and_goes(tmp_path):
    """Four processes take and release one output's lock over and over (the last user
    removes the lock file each time): never two holders at once."""
    out = tmp_path / "out.mcap"
    contenders = [subprocess.Popen([sys.executable, "-c", _CONTENDER, str(out), "40"],
                                   env=cli_env(), stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True) for _ in range(4)]
    results = [c.communicate(timeout=120) for c in contenders]
    for contender, (stdout, stderr) in zip(contenders, results, strict=True):
        assert contender.returncode == 0, stderr  # FileExistsError: two holders at once
        assert stdout.split()[0] == "40", stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# -- two writers ---------------------------------------------------------------------------
CONSOLE_SCRIPT = Path(sys.executable).with_name("teleoplog")
"""The `teleoplog` command pip installed (its entry point, not ``python -m``)."""


def _start(args: list[object], cwd: Path, console_script: bool = False) -> subprocess.Popen:
    command = [str(CONSOLE_SCRIPT)] if console_script else [sys.executable, "-m",
                                                            "teleoplog_cli"]
    return subprocess.Popen([*command, *map(str, args)],
                            cwd=cwd, env=cli_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _finish(process: subprocess.Popen, timeout: float = 180) -> tuple[str, str]:
    try:
        return process.communicate(timeout=timeout)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()


def test_two_replays_of_one_output_one_is_refused_naming_the_other(tmp_path, models):
    """Started 0.3 s apart: exactly one succeeds, the other is refused with one line naming
    the first's PID, and the output is whole and the same as a single run's."""
    args = ["replay", LOG, "--model", models["good"], "--out", "out.mcap", "--seed", "3"]
    (tmp_path / "both").mkdir()
    (tmp_path / "single").mkdir()
    first = _start(args, tmp_path / "both")
    time.sleep(0.3)
    second = _start(args, tmp_path / "both")
    outcomes = [(first, *_finish(first)), (second, *_finish(second))]
    succeeded = [o for o in outcomes if o[0].returncode == 0]
    refused = [o for o in outcomes if o[0].returncode == 2]
    assert len(succeeded) == 1 and len(refused) == 1, [(o[0].returncode, o[2])
                                                        for o in outcomes]
    winner, loser = succeeded[0][0], refused[0]
    lines = loser[2].strip().splitlines()
    assert len(lines) == 1 and f"(PID {winner.pid})" in lines[0], loser[2]
    assert "being written by another writer" in lines[0]

    single = subprocess.run([sys.executable, "-m", "teleoplog_cli", *map(str, args)],
                            cwd=tmp_path / "single", env=cli_env(), capture_output=True,
                            text=True, timeout=180)
    assert single.returncode == 0, single.stderr
    out = tmp_path / "both" / "out.mcap"
    assert out.read_bytes() == (tmp_path / "single" / "out.mcap").read_bytes()
    assert sorted(p.name for p in (tmp_path / "both").iterdir()) == ["out.mcap"]


def _record_udp(out: Path) -> tuple[subprocess.Popen, tuple[str, int]]:
    process = _start(["record", "udp", "--listen", "127.0.0.1:0", "--out", out,
                      "--duration", "30", "--flush-interval", "0.2"], out.parent)
    line = process.stderr.readline()
    if not line.startswith("listening on "):
        _finish(process, 5)
        raise AssertionError(f"the recorder did not start: {line!r}")
    host, port = line.split()[2].rstrip(",").rsplit(":", 1)
    return process, (host, int(port))


def test_a_replay_aimed_at_a_live_recording_is_refused_and_the_recording_survives(tmp_path,
                                                                                 models):
    out = tmp_path / "live.mcap"
    names = ("a", "b", "c")
    recorder, address = _record_udp(out)
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            sock.sendto(encode_hello(0, 0, names), address)
            for k in range(20):
                sock.sendto(encode_data(k, k * 10_000_000, np.full(3, float(k))), address)
            replay = subprocess.run(
                [sys.executable, "-m", "teleoplog_cli", "replay", str(LOG), "--model",
                 str(models["good"]), "--no-ik", "--out", str(out)],
                env=cli_env(), capture_output=True, text=True, timeout=180)
            for k in range(20, 40):
                sock.sendto(encode_data(k, k * 10_000_000, np.full(3, float(k))), address)
        time.sleep(0.3)
        recorder.send_signal(signal.SIGINT)
        stdout, stderr = _finish(recorder, 30)
    finally:
        if recorder.poll() is None:
            os.killpg(recorder.pid, signal.SIGKILL)
    assert replay.returncode == 2, replay.stderr
    lines = replay.stderr.strip().splitlines()
    assert len(lines) == 1 and f"(PID {recorder.pid})" in lines[0], replay.stderr
    assert recorder.returncode == 0, stderr
    assert "recorded 40 packets" in stdout
    assert read_packets(out).seq.tolist() == list(range(40))
    assert not leftover_partials(out)


# -- processes -----------------------------------------------------------------------------
def _children(pid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.add(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    """Running (a zombie waiting for a reaper counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait_for(predicate, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_the_workers_of_a_sigkilled_batch_end_with_it(tmp_path, models):
    logs = tmp_path / "logs"
    logs.mkdir()
    for i, path in enumerate(sorted((SAMPLES / "test").rglob("*.mcap"))[:8]):
        shutil.copy(path, logs / f"{i}.mcap")
    out = tmp_path / "out"
    parent = _start(["batch", "replay", logs, "--model", models["good"], "--out", out,
                     "--workers", "2"], tmp_path)
    workers: set[int] = set()
    try:
        assert _wait_for(lambda: len(_children(parent.pid)) >= 2 or parent.poll() is not None,
                         120), "no workers started"
        workers = _children(parent.pid)
        assert parent.poll() is None and len(workers) == 2, workers
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=30)  # (not communicate: orphaned workers hold its pipes open)
        gone = _wait_for(lambda: not any(_alive(pid) for pid in workers), 10)
        assert gone, f"workers {sorted(p for p in workers if _alive(p))} outlived their parent"
    finally:
        for pid in workers:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        if parent.poll() is None:
            parent.kill()
        parent.communicate(timeout=30)
    # They unwound their jobs on the way out: nothing half written is left.
    assert not list(out.rglob("*.partial"))


_FORK_SERVER_BATCH = """
import multiprocessing, sys
from pathlib import Path
from teleoplog.batch import Job, run_jobs
from tests.hardening.slow_jobs import slow_log

if __name__ == "__main__":
    multiprocessing.set_start_method("forkserver")  # Python 3.14's default on Linux
    out = Path(sys.argv[1])
    run_jobs(slow_log, [Job(Path(f"{i}"), out / f"{i}.mcap", {"messages": 400})
                        for i in range(6)], workers=2)
"""


def _group(pgid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and int(entry.name) != pgid:
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == pgid:
                found.add(int(entry.name))
    return found


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_the_workers_of_a_sigkilled_batch_end_with_it_from_a_fork_server(tmp_path):
    """From a fork server the workers' parent is the server, not the batch: they watch the
    batch's process itself."""
    script = tmp_path / "batch.py"
    script.write_text(_FORK_SERVER_BATCH)
    out = tmp_path / "out"
    parent = subprocess.Popen([sys.executable, str(script), str(out)], cwd=ROOT,
                              env=cli_env(), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    helpers: set[int] = set()
    try:
        assert _wait_for(lambda: any(out.glob(".*.partial")) or parent.poll() is not None,
                         120), "no job started"
        helpers = _group(parent.pid)  # the fork server, the workers, the resource tracker
        assert parent.poll() is None and len(helpers) >= 2, helpers
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=30)
        gone = _wait_for(lambda: not any(_alive(pid) for pid in helpers), 10)
        assert gone, f"{sorted(p for p in helpers if _alive(p))} outlived the batch"
    finally:
        for pid in helpers:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        if parent.poll() is None:
            parent.kill()
    assert not list(out.rglob("*.partial"))


@pytest.mark.parametrize("console_script", [False, True], ids=["python-m", "console-script"])
def test_sigterm_ends_a_replay_with_one_line_143_and_no_partial(tmp_path, models,
                                                                 console_script):
    """Through ``python -m teleoplog_cli`` and through the installed `teleoplog` command
    (whose entry point once skipped the SIGTERM handler: exit 143 from the signal itself,
    no line, the .partial and the lock left behind)."""
    if console_script and not CONSOLE_SCRIPT.exists():
        pytest.skip(f"no installed teleoplog command beside {sys.executable}")
    out = tmp_path / "out.mcap"
    process = _start(["replay", LOG, "--model", models["good"], "--out", out], tmp_path,
                     console_script)
    # The lock file appears when the command has started (it holds its --out from then,
    # and SIGTERM is handled); the replay itself (with the IK) takes seconds more.
    _wait_for(lambda: lock_path(out).exists() or process.poll() is not None, 60)
    time.sleep(0.3)
    assert process.poll() is None, "the replay ended before the signal"
    process.send_signal(signal.SIGTERM)
    stdout, stderr = _finish(process, 60)
    assert process.returncode == 143, (process.returncode, stderr)
    assert stderr.strip().splitlines() == ["teleoplog: terminated"], stderr
    assert sorted(tmp_path.iterdir()) == []  # no output, no .partial, no lock file


def test_absurd_worker_counts_are_refused_with_one_line(tmp_path, models):
    logs = tmp_path / "logs"
    logs.mkdir()
    shutil.copy(LOG, logs / "0.mcap")
    for workers in ("2147483648", "0", "-1"):
        done = run("batch", "replay", logs, "--model", models["good"], "--out",
                   tmp_path / "out", "--workers", workers)
        _one_error(done, "--workers")
    assert not (tmp_path / "out").exists()


def _pid_job(source: Path, target: Path, options: dict) -> int:
    return os.getpid()


def test_no_more_workers_start_than_there_are_jobs(tmp_path, monkeypatch):
    """`--workers 200` on 2 jobs starts 2 processes (it started 201)."""
    started: list[int] = []
    real_pool = batch_module.cf.ProcessPoolExecutor

    def counting_pool(*args, **kwargs):
        started.append(kwargs["max_workers"])
        return real_pool(*args, **kwargs)

    monkeypatch.setattr(batch_module.cf, "ProcessPoolExecutor", counting_pool)
    jobs = [Job(Path(f"{i}"), tmp_path / f"{i}.out", {}) for i in range(2)]
    results = run_jobs(_pid_job, jobs, workers=200)
    assert started == [2]
    assert all(r.status == "done" for r in results)
    assert os.getpid() not in {r.value for r in results}


# -- reach ---------------------------------------------------------------------------------
@pytest.fixture
def no_sockets(monkeypatch):
    """Creating a socket fails the test: a refusal must come before any socket exists."""
    def refuse(*args, **kwargs):
        raise AssertionError("a socket was opened before the destination was checked")

    monkeypatch.setattr(socket, "socket", refuse)


@pytest.mark.parametrize(("to", "extra", "fragment"), [
    ("192.0.2.1:9870", (), "--allow-remote"),
    ("[2001:db8::1]:9870", (), "--allow-remote"),
    ("224.0.0.1:9870", ("--allow-remote",), "multicast"),
    ("239.255.0.1:9870", (), "multicast"),
    ("[ff02::1]:9870", ("--allow-remote",), "multicast"),
    ("[::ffff:224.0.0.1]:9870", ("--allow-remote",), "multicast"),
    ("255.255.255.255:9870", ("--allow-remote",), "broadcast"),
    ("0.0.0.0:9870", ("--allow-remote",), "not a destination"),
])
def test_stream_refuses_to_leave_loopback_before_any_socket(no_sockets, to, extra, fragment):
    done = run("stream", LOG, "--to", to, *extra)
    line = _one_error(done, fragment)
    assert "refusing to stream" in line


@pytest.mark.parametrize("host", ["192.0.2.1", "224.0.0.1", "255.255.255.255"])
def test_stream_log_refuses_before_any_socket(no_sockets, host):
    stamps = np.arange(5, dtype=np.int64) * 10_000_000
    with pytest.raises(ConfigError, match="refusing to stream"):
        stream_log(stamps, np.zeros((5, 2)), ("a", "b"), (host, 9870))


def test_the_destination_rules():
    for host in ("127.0.0.1", "127.3.4.5", "::1"):
        check_destination(host)
    check_destination("192.0.2.1", allow_remote=True)  # the switch, checked only
    for host in ("224.0.0.1", "255.255.255.255", "ff02::1"):
        with pytest.raises(ConfigError):
            check_destination(host, allow_remote=True)


def test_allow_remote_is_documented_as_the_switch_that_moves_a_robot():
    done = run("stream", "--help")
    assert done.exit_code == 0
    text = " ".join(done.stdout.split())
    assert "--allow-remote" in text and "real robot" in text
    docs = (Path(__file__).resolve().parents[2] / "docs" / "network.md").read_text()
    assert "--allow-remote" in docs
