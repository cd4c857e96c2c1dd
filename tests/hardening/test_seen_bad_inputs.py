"""Issue 16, point 5: each bad input the attack saw end in a traceback (or not refused at
all) is one named case here: exit 2, one `teleoplog: error:` line, no traceback.

The cases run in forked children (tests/hardening/forked.py), all at once in a module
fixture; each test checks its own, and the word its error line must hold.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog_cli.main import cli
from tests.hardening import matrix
from tests.hardening.forked import Case, judge, run_cases
from tests.hardening.inputs import SAMPLES, write_reference_log, write_segment_csv

LONG = "A" * 300
TRAIN = str(SAMPLES / "train" / "pick_low")

# (test id, argv, fs, a word the error line holds); {x} is a path of the fixture below.
SEEN: list[tuple[str, list[str], str | None, str]] = [
    ("input-name-too-long", ["info", "{long}"], None, "File name too long"),
    ("out-name-too-long", ["replay", "{short}", "--predictor", "delayed", "--no-ik",
                           "--out", f"{LONG}.mcap"], None, "File name too long"),
    ("input-symlink-loop", ["replay", "{loop}", "--predictor", "delayed", "--no-ik",
                            "--out", "o.mcap"], None, "symbolic links"),
    ("input-inside-a-file", ["replay", "{inside}", "--predictor", "delayed", "--no-ik",
                             "--out", "o.mcap"], None, "Not a directory"),
    ("out-inside-a-file", ["replay", "{short}", "--predictor", "delayed", "--no-ik",
                           "--out", "{inside}"], None, "file.txt"),
    ("out-file-where-a-folder-is-expected", ["record", "synth", "--out", "{file}"], None,
     "is a file, not a folder"),
    ("batch-out-file-where-a-folder-is-expected", ["batch", "replay", "{short}",
                                                   "--predictor", "delayed", "--out",
                                                   "{file}"], None, "is a file"),
    ("out-on-a-read-only-file-system", ["replay", "{short}", "--predictor", "delayed",
                                        "--no-ik", "--out", "o.mcap"], "readonly",
     "Read-only file system"),
    ("out-on-a-full-disk", ["import", "xsens", "{csv}", "--out", "o"], "full",
     "No space left on device"),
    ("two-samples-1e7-s-apart", ["replay", "{far}", "--predictor", "delayed", "--no-ik",
                                 "--out", "o.mcap"], None, "over the limit of 600 s"),
    ("a-1e4-s-gap", ["replay", "{gap}", "--predictor", "delayed", "--no-ik", "--out",
                     "o.mcap"], None, "over the limit of 600 s"),
    ("forward-delay-constant-1e9", ["replay", "{short}", "--predictor", "delayed", "--no-ik",
                                    "--forward-delay", "constant:1e9", "--out", "o.mcap"],
     None, "over the limit of 3600 s"),
    ("replay-ticks-over-24-h", ["replay", "{day}", "--predictor", "delayed", "--no-ik",
                                "--out", "o.mcap"], None, "over the limit of 24 h of 100 Hz"),
    ("stream-rate-1e9", ["stream", "{short}", "--to", "127.0.0.1:9", "--rate", "1e9"], None,
     "1 <= x <= 1000 Hz"),
    ("stamps-near-2038", ["replay", "{y2038}", "--predictor", "delayed", "--no-ik", "--out",
                          "o.mcap"], None, "past 2038-01-19"),
    ("stream-rate-1e-9", ["stream", "{short}", "--to", "127.0.0.1:9", "--rate", "1e-9"], None,
     "1 <= x <= 1000 Hz"),
    ("stream-rate-1e-300", ["stream", "{short}", "--to", "127.0.0.1:9", "--rate", "1e-300"],
     None, "--rate"),
    ("hello-interval-1e-300", ["stream", "{short}", "--to", "127.0.0.1:9",
                               "--hello-interval", "1e-300"], None, "0.01 <= x <= 3600 s"),
    ("train-width-1e308", ["train", TRAIN, "--out", "m.npz", "--width", "1e308"], None,
     "--width"),
    ("eval-sweep-to-infinity", ["eval", "{short}", "--model", "{model}", "--sweep",
                                "0:inf:0.1"], None, "finite"),
    ("workers-2147483648", ["batch", "replay", "{short}", "--predictor", "delayed", "--out",
                            "b", "--workers", "2147483648"], None, "1<=x<=256"),
    ("deeply-nested-golden-json", ["golden", "check", "{deep}"], None, "nested too deeply"),
    ("rosbag-of-8-bytes", ["import", "rosbag", "{magic}", "--out", "o"], None,
     "not a readable ROS bag"),
    ("rrd-under-proc", ["view", "{replayed}", "--rrd", "/proc/v.rrd"], None,
     "No such file or directory"),
]


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory, bad_logs, models) -> dict:
    root = tmp_path_factory.mktemp("seen")
    odd = matrix.make_odd_paths(root / "odd")
    time_logs = matrix.make_time_logs(root / "time")
    n = len(REFERENCE_CHANNELS)
    day = write_reference_log(root / "day.mcap", np.arange(200) * 500 * 10**9,  # 27.8 h
                              np.linspace(0, 0.1, 200)[:, None] * np.ones((1, n)))
    replayed = root / "replayed.mcap"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        done = CliRunner().invoke(cli, ["replay", str(bad_logs["short"]), "--predictor",
                                        "delayed", "--no-ik", "--out", str(replayed)])
    assert done.exit_code == 0, done.output
    paths = {"long": root / f"{LONG}.mcap", "short": bad_logs["short"], "loop": odd["symlink_loop"],
             "inside": odd["not_a_folder"], "file": odd["not_a_folder"].parent,
             "csv": write_segment_csv(root / "p1.csv"), "far": time_logs["far_apart"],
             "gap": time_logs["gap"], "y2038": time_logs["near_2038"], "day": day,
             "model": models["good"], "deep": odd["deep_json"], "magic": odd["magic_only"],
             "replayed": replayed}
    cases = [Case(name, [arg.format(**{k: str(v) for k, v in paths.items()}) for arg in argv],
                  argv[0], name, fs, root / "cases" / name)
             for name, argv, fs, _ in SEEN]
    return {o.case.name: o for o in run_cases(cases, root / "logs")}


@pytest.mark.parametrize(("name", "word"), [(c[0], c[3]) for c in SEEN],
                         ids=[c[0] for c in SEEN])
def test_seen_bad_input_is_one_line_and_exit_2(outcomes, name, word):
    outcome = outcomes[name]
    if outcome.skipped:
        pytest.skip("no mount namespace here (needs root): the file system cannot be made")
    assert judge(outcome) is None, (judge(outcome), outcome.stderr[-2000:])
    assert word in outcome.stderr, outcome.stderr


def test_the_limits_are_refused_before_allocating():
    """The span check names the limit without making the tick array (a 1e9 s span would
    need 745 GiB)."""
    from teleoplog.errors import ConfigError
    from teleoplog.timebase import MAX_TICKS, TICK_NS, check_tick_span

    assert check_tick_span(0, (MAX_TICKS - 1) * TICK_NS, TICK_NS, "x") == MAX_TICKS
    with pytest.raises(ConfigError, match="24 h of 100 Hz ticks"):
        check_tick_span(0, MAX_TICKS * TICK_NS, TICK_NS, "x")
    with pytest.raises(ConfigError, match="past 2038"):
        check_tick_span(2**31 * 10**9 - 10**9, 2**31 * 10**9, TICK_NS, "x")


def test_a_header_stamp_past_2038_is_a_clear_error_not_struct_error(tmp_path: Path):
    from teleoplog.errors import ConfigError

    with pytest.raises(ConfigError, match="32-bit seconds"):
        write_reference_log(tmp_path / "late.mcap", np.array([2**31 * 10**9]),
                            np.zeros((1, len(REFERENCE_CHANNELS))))


def test_a_message_whose_stamp_overflows_its_cdr_field_is_a_clear_error():
    """Whatever code built the message (a time base added to its stamps, say), serializing
    a second past 2038 into builtin_interfaces/Time is one ConfigError, not struct.error."""
    from teleoplog.errors import ConfigError
    from teleoplog.log import messages as m
    from teleoplog.log import types as t

    header = m.header(0)
    header.stamp.sec = 2**31
    with pytest.raises(ConfigError, match="past 2038-01-19"):
        t.serialize(header, "std_msgs/msg/Header")


def test_view_on_a_disk_that_fills_up_while_it_writes_is_one_line(tmp_path, outcomes):
    """A 64 KiB file system (not full at first): one line and exit 2, not a RuntimeError
    traceback nor a hang. Rerun's file sink can hang in ``save`` when the disk fills before
    its first write (3 runs in 4 here), so a folder with less than 1 MiB free is refused
    before Rerun opens the file; past that, a full disk is Rerun's RuntimeError, one line.
    Run as a real subprocess: a Rerun recording in a forked child of a process that loaded
    Rerun can hang on that error."""
    size, word = "64k", "less than the 1 MiB"
    import json
    import subprocess
    import sys

    from tests.hardening.forked import _mount_tmpfs
    from tests.hardening.inputs import cli_env

    folder, report = tmp_path / "small", tmp_path / "report.json"
    folder.mkdir()
    replayed = outcomes["rrd-under-proc"].case.argv[1]
    pid = os.fork()
    if pid == 0:
        code = 0
        try:
            if not _mount_tmpfs(folder, "small", size):
                code = 77
            else:
                done = subprocess.run([sys.executable, "-m", "teleoplog_cli", "view", replayed,
                                       "--rrd", str(folder / "v.rrd")], capture_output=True,
                                      text=True, timeout=60, env=cli_env())
                report.write_text(json.dumps([done.returncode, done.stderr]))
        except BaseException:
            code = 1
        os._exit(code)
    _, status = os.waitpid(pid, 0)
    if os.WEXITSTATUS(status) == 77:
        pytest.skip("no mount namespace here (needs root)")
    assert os.WEXITSTATUS(status) == 0
    returncode, stderr = json.loads(report.read_text())
    assert returncode == 2, stderr
    assert "Traceback" not in stderr and stderr.count("\n") == 1, stderr
    assert word in stderr, stderr
    assert stderr.startswith("teleoplog: error: cannot write the recording"), stderr
