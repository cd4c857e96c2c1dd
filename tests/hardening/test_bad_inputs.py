"""Bad input, every command: one clear line on stderr, exit code 2, no traceback, no output.

The matrix runs each case through the click group in-process (CliRunner: fast, real
commands and library); `test_real_entry_point` runs one case per command through
`python -m teleoplog_cli` in a subprocess, so that the installed entry point, its stderr
and its exit code are what is checked. Warnings (a log read in part) add
`teleoplog: warning:` lines; click's own usage errors (a bad choice, a missing option)
print `Usage:` and `Try ...` lines before their `Error:` line (see docs/hardening.md).
"""

from __future__ import annotations

import json
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.log import DamagedLogWarning, LogReader, TruncatedLogWarning
from teleoplog.log.topics import OPERATOR_FEEDBACK, OPERATOR_REFERENCE, PREDICTOR_STATE
from teleoplog_cli.main import cli
from tests.hardening.inputs import (
    SAMPLES,
    TEST_LOG,
    assert_one_error_line,
    no_outputs,
    run_cli,
    split_stderr,
    write_segment_csv,
)

NOT_A_VECTOR = "expected sensor_msgs/msg/JointState or teleoplog_msgs"
"""What a topic that holds no named vector is told."""

PLACEHOLDER = re.compile(r"\{(log|model|human|joints|file):([a-z_]+)\}")


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Odd files and folders: text, an empty folder, a dataset with a NaN, manifests."""
    root = tmp_path_factory.mktemp("files")
    (root / "empty_dir").mkdir()
    text = root / "text.csv"
    text.write_text("hello\nthis, is, not\na table\n")
    nan_csv = root / "p_nan.csv"
    write_segment_csv(nan_csv)
    rows = nan_csv.read_text().splitlines()
    cells = rows[5].split(",")
    cells[3] = "nan"
    rows[5] = ",".join(cells)
    nan_csv.write_text("\n".join(rows) + "\n")
    dataset = root / "datasetMultipleTasks" / "PickLow"
    dataset.mkdir(parents=True)
    (dataset / "1.csv").write_text("0,0,0,0,0,0,0,0,0,0,0\n0,0,0,nan,0,0,0,0,0,0,0\n")
    (dataset / "p1.csv").write_text("0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n")
    (dataset / "c1.csv").write_text("0,0\n0,0\n")
    manifests = {
        "not_json": "{cases: [}",
        "list": "[1, 2]",
        "escaping_name": {"cases": [{"name": "../../escaped", "input": str(TEST_LOG),
                                     "config": {"predictor": "delayed", "ik": False}}]},
        "empty_name": {"cases": [{"name": "", "input": str(TEST_LOG),
                                  "config": {"predictor": "delayed", "ik": False}}]},
        "unknown_option": {"cases": [{"name": "a", "input": str(TEST_LOG),
                                      "config": {"predictor": "delayed", "ik": False,
                                                 "warp_speed": 9}}]},
        "bad_seed": {"cases": [{"name": "a", "input": str(TEST_LOG),
                                "config": {"predictor": "delayed", "ik": False, "seed": -3}}]},
        "tolerance_not_a_list": {"tolerance": "1e-6", "cases": [
            {"name": "a", "input": str(TEST_LOG), "config": {"predictor": "delayed"}}]},
        "input_not_mcap": {"cases": [{"name": "a", "input": "../text.csv",
                                      "config": {"predictor": "delayed", "ik": False}}]},
    }
    folder = root / "golden"
    folder.mkdir()
    for name, content in manifests.items():
        body = content if isinstance(content, str) else json.dumps(content)
        (folder / f"{name}.json").write_text(body)
    batch_in = root / "batch_in"
    batch_in.mkdir()
    shutil.copy(TEST_LOG, batch_in / "0.mcap")
    return {"batch_in": batch_in, "root": root, "empty_dir": root / "empty_dir", "text": text,
            "nan_csv": nan_csv, "dataset": root / "datasetMultipleTasks",
            "missing": root / "missing.mcap", "golden": folder,
            **{f"manifest_{n}": folder / f"{n}.json" for n in manifests}}


def resolve(args: list[str], sources: dict[str, dict[str, Path]]) -> list[str]:
    def one(arg: str) -> str:
        return PLACEHOLDER.sub(lambda m: str(sources[m.group(1)][m.group(2)]), arg)

    return [one(a) for a in args]


REPLAY = ["--model", "{model:good}", "--no-ik", "--out", "OUT"]
STREAM = ["--to", "127.0.0.1:9", "--speed", "1000"]
TRAIN_TASK = str(SAMPLES / "train" / "reach_bottle_table")
GOOD_TRAIN = str(SAMPLES / "train" / "pick_low")
KNOWN_TASK_LOG = str(SAMPLES / "test" / "pick_low" / "0.mcap")

# (test id, command line, a word the error line must hold); every case exits 2.
CASES: list[tuple[str, list[str], str]] = [
    # info
    ("info-not-mcap", ["info", "{log:not_mcap}"], "not an MCAP file"),
    ("info-cut-in-header", ["info", "{log:header_cut}"], "nothing to recover"),
    ("info-missing-file", ["info", "{file:missing}"], "no such file"),
    ("info-folder-without-logs", ["info", "{file:empty_dir}"], "no .mcap logs"),
    # replay: the log
    ("replay-not-mcap", ["replay", "{log:not_mcap}", *REPLAY], "not an MCAP file"),
    ("replay-cut-in-header", ["replay", "{log:header_cut}", *REPLAY], "nothing to recover"),
    ("replay-empty-log", ["replay", "{log:empty}", *REPLAY], "has no topic"),
    ("replay-missing-topic", ["replay", "{log:missing_topic}", *REPLAY], "has no topic"),
    ("replay-wrong-schema", ["replay", "{log:wrong_schema}", *REPLAY], NOT_A_VECTOR),
    ("replay-nan", ["replay", "{log:nan}", *REPLAY], "non-finite value (nan)"),
    ("replay-inf", ["replay", "{log:inf}", *REPLAY], "non-finite value (-inf)"),
    ("replay-stamps-backwards", ["replay", "{log:backwards}", *REPLAY], "backwards or repeat"),
    ("replay-stamps-repeat", ["replay", "{log:repeated}", *REPLAY], "backwards or repeat"),
    ("replay-one-sample", ["replay", "{log:one_sample}", *REPLAY], "at least 2"),
    ("replay-missing-file", ["replay", "{file:missing}", *REPLAY], "no such file"),
    # replay: the model
    ("replay-model-channels-mismatch", ["replay", "{log:other_channels}", *REPLAY],
     "model's channels are not in the log"),
    ("replay-negative-reference-lowpass", ["replay", "{log:good}", *REPLAY,
                                           "--reference-lowpass", "-0.1"], "--reference-lowpass"),
    ("replay-ik-model-without-ik-channels", ["replay", "{log:good}", "--model",
                                             "{model:hands_only}", "--out", "OUT"],
     "replay with --no-ik"),
    ("replay-model-newer-format", ["replay", "{log:good}", "--model", "{model:newer}",
                                   "--no-ik", "--out", "OUT"], "newer than this teleoplog"),
    ("replay-model-object-array", ["replay", "{log:good}", "--model", "{model:object_array}",
                                   "--no-ik", "--out", "OUT"], "not a teleoplog model"),
    ("replay-model-object-header", ["replay", "{log:good}", "--model",
                                    "{model:object_header}", "--no-ik", "--out", "OUT"],
     "not a teleoplog model"),
    ("replay-model-not-npz", ["replay", "{log:good}", "--model", "{model:not_a_model}",
                              "--no-ik", "--out", "OUT"], "not a teleoplog model"),
    ("replay-model-text-file", ["replay", "{log:good}", "--model", "{model:text}", "--no-ik",
                                "--out", "OUT"], "not a teleoplog model"),
    ("replay-model-npy-file", ["replay", "{log:good}", "--model", "{model:npy}", "--no-ik",
                               "--out", "OUT"], "not a teleoplog model"),
    ("replay-model-pickle-file", ["replay", "{log:good}", "--model", "{model:pickle}",
                                  "--no-ik", "--out", "OUT"], "not a teleoplog model"),
    ("replay-model-missing", ["replay", "{log:good}", "--model", "{file:missing}", "--no-ik",
                              "--out", "OUT"], "model file not found"),
    ("replay-promp-without-model", ["replay", "{log:good}", "--no-ik", "--out", "OUT"],
     "needs --model"),
    # replay: impossible options
    ("replay-negative-backward-delay", ["replay", "{log:good}", *REPLAY,
                                        "--backward-delay", "-0.1"], "--backward-delay"),
    ("replay-nan-backward-delay", ["replay", "{log:good}", *REPLAY, "--backward-delay", "nan"],
     "--backward-delay"),
    ("replay-negative-buffer", ["replay", "{log:good}", *REPLAY, "--jitter-buffer", "-1"],
     "--jitter-buffer"),
    ("replay-negative-seed", ["replay", "{log:good}", *REPLAY, "--seed", "-1"], "seed"),
    ("replay-negative-forward-delay", ["replay", "{log:good}", *REPLAY, "--forward-delay",
                                       "constant:-1"], "negative"),
    ("replay-unknown-delay-model", ["replay", "{log:good}", *REPLAY, "--forward-delay",
                                    "teleport:1"], "unknown"),
    ("replay-loss-above-one", ["replay", "{log:good}", *REPLAY, "--loss", "bernoulli:p=2"],
     "probability"),
    ("replay-duplicate-above-one", ["replay", "{log:good}", *REPLAY, "--duplicate", "2"],
     "probability"),
    ("replay-delays-from-not-mcap", ["replay", "{log:good}", *REPLAY, "--delays-from",
                                     "{log:not_mcap}"], "not an MCAP file"),
    ("replay-output-over-input", ["replay", "{log:good}", "--model", "{model:good}",
                                  "--no-ik", "--out", "{log:good}"], "would replace its input"),
    ("replay-output-is-a-folder", ["replay", "{log:good}", "--model", "{model:good}",
                                   "--no-ik", "--out", "{file:empty_dir}"], "is a folder"),
    ("track-output-is-a-folder", ["track", "{log:good}", "--out", "{file:empty_dir}"],
     "is a folder"),
    ("replay-unknown-predictor", ["replay", "{log:good}", *REPLAY, "--predictor", "psychic"],
     "Invalid value"),
    # batch replay
    ("batch-zero-workers", ["batch", "replay", "{file:root}", "--out", "OUT", "--workers", "0",
                            "--predictor", "delayed"], "workers"),
    ("batch-negative-workers", ["batch", "replay", "{file:root}", "--out", "OUT",
                                "--workers", "-2", "--predictor", "delayed"], "workers"),
    ("batch-model-newer-format", ["batch", "replay", "{log:good}", "--out", "OUT", "--model",
                                  "{model:newer}"], "newer than this teleoplog"),
    ("batch-model-not-npz", ["batch", "replay", "{log:good}", "--out", "OUT", "--model",
                             "{model:not_a_model}"], "not a teleoplog model"),
    ("batch-negative-seed", ["batch", "replay", "{log:good}", "--out", "OUT", "--predictor",
                             "delayed", "--seed", "-5"], "seed"),
    ("batch-folder-without-logs", ["batch", "replay", "{file:empty_dir}", "--out", "OUT",
                                   "--predictor", "delayed"], "no .mcap logs"),
    ("batch-missing-path", ["batch", "replay", "{file:missing}", "--out", "OUT",
                            "--predictor", "delayed"], "no such file"),
    ("batch-output-over-inputs", ["batch", "replay", "{file:batch_in}", "--out",
                                  "{file:batch_in}", "--predictor", "delayed", "--force"],
     "would replace its logs"),
    # diff (2 = bad input; 1 would mean "different")
    ("diff-not-mcap", ["diff", "{log:not_mcap}", "{log:good}"], "not an MCAP file"),
    ("diff-cut-in-header", ["diff", "{log:good}", "{log:header_cut}"], "nothing to recover"),
    ("diff-missing-file", ["diff", "{log:good}", "{file:missing}"], "no such file"),
    ("diff-negative-rtol", ["diff", "{log:good}", "{log:good}", "--rtol", "-1"],
     "--rtol"),
    ("diff-bad-tolerance", ["diff", "{log:good}", "{log:good}", "--tolerance", "abc"],
     "bad tolerance"),
    ("diff-negative-tolerance", ["diff", "{log:good}", "{log:good}", "--tolerance", "-1"],
     "bad tolerance"),
    ("diff-unknown-topic", ["diff", "{log:good}", "{log:good}", "--topics", "/nope"],
     "in neither log"),
    # golden
    *[(f"golden-{action}-{name.replace('_', '-')}",
       ["golden", action, f"{{file:manifest_{name}}}"], word)
      for action in ("check", "update")
      for name, word in (("not_json", "not valid JSON"), ("list", "malformed"),
                         ("escaping_name", "plain file names"),
                         ("empty_name", "plain file names"),
                         ("unknown_option", "unknown replay option"), ("bad_seed", "seed"),
                         ("tolerance_not_a_list", "list of strings"),
                         ("input_not_mcap", "not an MCAP file"))],
    ("golden-missing-manifest", ["golden", "check", "{file:missing}"], "no golden manifest"),
    # train
    *[(f"train-{kind.replace('_', '-')}", ["train", f"{{log:{kind}}}", TRAIN_TASK, "--out",
                                           "OUT"], word)
      for kind, word in (("not_mcap", "not an MCAP file"), ("header_cut", "nothing to recover"),
                         ("empty", "has no topic"), ("missing_topic", "has no topic"),
                         ("wrong_schema", NOT_A_VECTOR), ("nan", "NaN"),
                         ("inf", "NaN or infinity"), ("backwards", "strictly increasing"),
                         ("repeated", "strictly increasing"), ("one_sample", "2 samples"),
                         ("other_channels", "lacks channels"))],
    ("train-folder-without-logs", ["train", "{file:empty_dir}", "--out", "OUT"],
     "no .mcap logs"),
    ("train-no-task", ["train", "{log:no_task}", "--out", "OUT"], "give it with --task"),
    ("train-human-log", ["train", "{human:good}", "--out", "OUT"],
     "run `teleoplog retarget` first"),
    ("train-mixed-channels", ["train", "{log:good}", "{log:other_channels}", TRAIN_TASK,
                              "--out", "OUT"], "has channels"),
    ("train-negative-ridge", ["train", GOOD_TRAIN, "--out", "OUT", "--ridge", "-1"], "ridge"),
    ("train-one-basis", ["train", GOOD_TRAIN, "--out", "OUT", "--basis", "1"], "basis"),
    ("train-negative-width", ["train", GOOD_TRAIN, "--out", "OUT", "--width", "-1"], "width"),
    ("train-zero-onset-speed", ["train", GOOD_TRAIN, "--out", "OUT", "--onset-speed", "0"],
     "--onset-speed"),
    # stream
    *[(f"stream-{kind.replace('_', '-')}", ["stream", f"{{log:{kind}}}", *STREAM], word)
      for kind, word in (("not_mcap", "not an MCAP file"), ("empty", "has no topic"),
                         ("missing_topic", "has no topic"),
                         ("wrong_schema", NOT_A_VECTOR),
                         ("nan", "non-finite"), ("inf", "non-finite"),
                         ("backwards", "backwards or repeat"), ("repeated", "backwards or"),
                         ("one_sample", "at least 2"))],
    ("stream-zero-rate", ["stream", "{log:good}", *STREAM, "--rate", "0"], "rate"),
    ("stream-zero-speed", ["stream", "{log:good}", "--to", "127.0.0.1:9", "--speed", "0"],
     "speed"),
    ("stream-negative-speed", ["stream", "{log:good}", "--to", "127.0.0.1:9", "--speed", "-2"],
     "speed"),
    ("stream-zero-hello-interval", ["stream", "{log:good}", *STREAM, "--hello-interval", "0"],
     "--hello-interval"),
    ("stream-negative-seed", ["stream", "{log:good}", *STREAM, "--seed", "-1"], "seed"),
    ("stream-host-not-an-ip", ["stream", "{log:good}", "--to", "example.org:9870"],
     "not an IP address"),
    ("stream-port-zero", ["stream", "{log:good}", "--to", "127.0.0.1:0"], "port"),
    ("stream-bad-delay-model", ["stream", "{log:good}", *STREAM, "--delay-model",
                                "normal:mean=-1,std=0"], "negative"),
    ("stream-missing-file", ["stream", "{file:missing}", *STREAM], "does not exist"),
    # record udp / record synth
    ("record-udp-zero-flush", ["record", "udp", "--listen", "127.0.0.1:0", "--out", "OUT",
                               "--flush-interval", "0"], "--flush-interval"),
    ("record-udp-negative-flush", ["record", "udp", "--listen", "127.0.0.1:0", "--out", "OUT",
                                   "--flush-interval", "-1"], "--flush-interval"),
    ("record-udp-zero-duration", ["record", "udp", "--listen", "127.0.0.1:0", "--out", "OUT",
                                  "--duration", "0"], "duration"),
    ("record-udp-negative-duration", ["record", "udp", "--listen", "127.0.0.1:0", "--out",
                                      "OUT", "--duration", "-3"], "duration"),
    ("record-udp-port-not-a-number", ["record", "udp", "--listen", "127.0.0.1:x", "--out",
                                      "OUT"], "numeric port"),
    ("record-udp-port-too-large", ["record", "udp", "--listen", "127.0.0.1:70000", "--out",
                                   "OUT"], "port must be"),
    ("record-udp-address-not-here", ["record", "udp", "--listen", "192.0.2.1:0", "--out",
                                     "OUT"], "cannot listen"),
    ("record-synth-negative-seed", ["record", "synth", "--out", "OUT", "--seed", "-1"], "seed"),
    ("record-synth-unknown-dataset", ["record", "synth", "--out", "OUT", "--dataset", "nope"],
     "Invalid value"),
    # import
    ("import-andydata-file-not-folder", ["import", "andydata", "{file:text}", "--out", "OUT"],
     "give the dataset folder"),
    ("import-andydata-unknown-folder", ["import", "andydata", "{file:empty_dir}", "--out",
                                        "OUT"], "unknown dataset"),
    ("import-andydata-nan-cell", ["import", "andydata", "{file:dataset}", "--out", "OUT"],
     "not a finite number"),
    ("import-andydata-missing", ["import", "andydata", "{file:missing}", "--out", "OUT"],
     "no such folder"),
    ("import-andydata-negative-test-last", ["import", "andydata", "{file:dataset}", "--out",
                                            "OUT", "--test-last", "-1"], "Invalid value"),
    ("import-xsens-text", ["import", "xsens", "{file:text}", "--out", "OUT"], "columns"),
    ("import-xsens-nan-cell", ["import", "xsens", "{file:nan_csv}", "--out", "OUT"],
     "not a finite number"),
    ("import-xsens-missing", ["import", "xsens", "{file:missing}", "--out", "OUT"],
     "no such file"),
    ("import-xsens-folder-without-files", ["import", "xsens", "{file:empty_dir}", "--out",
                                           "OUT"], "no segment files"),
    ("import-xsens-zero-rate", ["import", "xsens", "{file:nan_csv}", "--out", "OUT", "--rate",
                                "0"], "Invalid value"),
    ("import-rosbag-text", ["import", "rosbag", "{file:text}", "--out", "OUT"],
     "not a readable ROS bag"),
    ("import-rosbag-no-joint-or-tf-topic", ["import", "rosbag", "{log:wrong_schema}", "--out",
                                            "OUT"],
     "no JointState or TFMessage topic"),
    ("import-rosbag-unknown-joint-topic", ["import", "rosbag", "{human:good}", "--out", "OUT",
                                           "--joint-topic", "/nope"], "no JointState topic"),
    ("import-rosbag-missing", ["import", "rosbag", "{file:missing}", "--out", "OUT"],
     "no such bag"),
    # retarget
    ("retarget-not-mcap", ["retarget", "{log:not_mcap}", "--out", "OUT"], "not an MCAP file"),
    ("retarget-missing-topic", ["retarget", "{log:good}", "--out", "OUT"], "no topic"),
    ("retarget-wrong-schema", ["retarget", "{human:wrong_schema}", "--out", "OUT"],
     "expected tf2_msgs"),
    ("retarget-nan", ["retarget", "{human:nan}", "--out", "OUT"], "non-finite"),
    ("retarget-stamps-backwards", ["retarget", "{human:backwards}", "--out", "OUT"],
     "strictly increasing"),
    ("retarget-zero-scale", ["retarget", "{human:good}", "--out", "OUT", "--hand-scale", "0"],
     "Invalid value"),
    # track
    *[(f"track-{kind.replace('_', '-')}", ["track", f"{{log:{kind}}}", "--out", "OUT",
                                           "--settle-ticks", "0"], word)
      for kind, word in (("not_mcap", "not an MCAP file"), ("empty", "no topic"),
                         ("missing_topic", "no topic"), ("wrong_schema", NOT_A_VECTOR),
                         ("nan", "not finite"), ("backwards", "strictly increasing"),
                         ("other_channels", "lacks channels"))],
    ("track-negative-settle", ["track", "{log:good}", "--out", "OUT", "--settle-ticks", "-1"],
     "Invalid value"),
    # simulate
    ("simulate-not-mcap", ["simulate", "{log:not_mcap}", "--out", "OUT", "--no-cameras"],
     "not an MCAP file"),
    ("simulate-empty-log", ["simulate", "{log:empty}", "--out", "OUT", "--no-cameras"],
     "has no topic"),
    ("simulate-wrong-schema", ["simulate", "{joints:wrong_schema}", "--out", "OUT",
                               "--no-cameras"], "expected sensor_msgs"),
    ("simulate-nan", ["simulate", "{joints:nan}", "--out", "OUT", "--no-cameras"], "NaN"),
    ("simulate-stamps-backwards", ["simulate", "{joints:backwards}", "--out", "OUT",
                                   "--no-cameras"], "strictly increasing"),
    ("simulate-zero-timestep", ["simulate", "{joints:good}", "--out", "OUT", "--timestep", "0"],
     "timestep"),
    ("simulate-zero-camera-rate", ["simulate", "{joints:good}", "--out", "OUT",
                                   "--camera-rate", "0"], "--camera-rate"),
    ("simulate-camera-size-zero", ["simulate", "{joints:good}", "--out", "OUT",
                                   "--camera-size", "0x0"], "camera size"),
    ("simulate-camera-size-text", ["simulate", "{joints:good}", "--out", "OUT",
                                   "--camera-size", "big"], "camera size"),
    # demo: refused before any work
    ("demo-zero-workers", ["demo", "--out", "OUT", "--workers", "0"], "workers"),
    ("demo-negative-seed", ["demo", "--out", "OUT", "--seed", "-1"], "seed"),
    # an output file named as a folder (pathlib would drop the separator)
    ("replay-out-folder", ["replay", "{log:good}", "--model", "{model:good}", "--no-ik",
                           "--out", "OUT/"], "is a folder"),
    ("train-out-folder", ["train", GOOD_TRAIN, "--out", "OUT/"], "is a folder"),
    ("simulate-out-folder", ["simulate", "{joints:good}", "--out", "OUT/"], "is a folder"),
    ("view-rrd-folder", ["view", "{log:good}", "--rrd", "OUT/"], "is a folder"),
]


@pytest.fixture(scope="module")
def sources(bad_logs, models, human_logs, joint_logs, files):
    return {"log": bad_logs, "model": models, "human": human_logs, "joints": joint_logs,
            "file": files}


@pytest.mark.parametrize(("args", "word"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_and_exit_2(tmp_path, sources, args, word):
    out = tmp_path / "out"
    argv = [str(out) if a == "OUT" else str(out) + "/" if a == "OUT/" else a
            for a in resolve(args, sources)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a log read in part warns; the warning is tested apart
        result = CliRunner().invoke(cli, argv)
    assert result.exit_code == 2, (result.output, result.exception)
    assert isinstance(result.exception, SystemExit), result.exception
    line = assert_one_error_line(result.stderr)
    assert word in line, line
    assert "allow_pickle" not in line and "unsafely" not in line, line  # our words, not numpy's
    assert no_outputs(out), sorted(p.name for p in out.rglob("*")) if out.is_dir() else out
    assert not any(tmp_path.rglob("*.partial"))


def test_no_golden_case_escapes_its_folder(sources, files):
    """`golden update` with a case named ../../escaped writes nothing anywhere."""
    before = set(files["root"].parent.rglob("*.mcap"))
    result = CliRunner().invoke(cli, ["golden", "update", str(files["manifest_escaping_name"])])
    assert result.exit_code == 2
    assert set(files["root"].parent.rglob("*.mcap")) == before


# -- what is not an error: read in part, fallback, long delays ------------------------------
@pytest.mark.parametrize(("kind", "warning", "state"), [
    ("truncated", TruncatedLogWarning, "NOT FINISHED"),
    ("damaged", DamagedLogWarning, "DAMAGED"),
])
def test_a_log_read_in_part_is_info_exit_0_with_a_warning(bad_logs, kind, warning, state):
    with pytest.warns(warning, match=r"recovered \d+ messages on 1 topics"):
        result = CliRunner().invoke(cli, ["info", str(bad_logs[kind])])
    assert result.exit_code == 0, result.output
    assert state in result.stdout.splitlines()[0]


@pytest.mark.parametrize(("kind", "warning"), [("truncated", TruncatedLogWarning),
                                               ("damaged", DamagedLogWarning)])
def test_a_log_read_in_part_replays_what_is_whole(tmp_path, bad_logs, models, kind, warning):
    out = tmp_path / "out.mcap"
    with pytest.warns(warning):
        whole = LogReader(bad_logs[kind]).topics()[OPERATOR_REFERENCE].count
    assert 0 < whole < LogReader(bad_logs["good"]).topics()[OPERATOR_REFERENCE].count
    with pytest.warns(warning):
        result = CliRunner().invoke(cli, ["replay", str(bad_logs[kind]), "--model",
                                          str(models["good"]), "--no-ik", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert LogReader(out).topics()[OPERATOR_REFERENCE].count == whole


def _modes(path: Path) -> set[str]:
    return {msg.mode for _, _, msg in LogReader(path).messages([PREDICTOR_STATE])}


@pytest.mark.parametrize(("case", "args", "modes"), [
    # A task the model never saw: recognised as the nearest one, then S29's fallback.
    ("unknown-task", ["{log:good}"], {"fallback"}),
    # Shorter than the 1 s recognition window: never recognised, the delayed signal is used.
    ("shorter-than-recognition-window", ["{log:short}"], {"idle"}),
    # tau_f + tau_b = 6 s, far beyond the 0.5 s horizon: still predicts, nothing breaks.
    ("delays-beyond-the-horizon", [KNOWN_TASK_LOG, "--forward-delay", "constant:3",
                                   "--backward-delay", "3"], {"prescient"}),
])
def test_replay_degrades_gracefully(tmp_path, sources, case, args, modes):
    out = tmp_path / "out.mcap"
    result = CliRunner().invoke(cli, ["replay", *resolve(args, sources), "--model",
                                      str(sources["model"]["good"]), "--no-ik", "--out",
                                      str(out), "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)  # valid JSON: no NaN even when nothing overlaps
    assert modes <= _modes(out), (case, _modes(out))
    values = [v for v in summary["feedback_rms"].values() if v is not None]
    assert all(np.isfinite(values))
    feedback = LogReader(out).columns(OPERATOR_FEEDBACK).values
    assert np.isfinite(feedback).all()


def test_diff_of_equal_infinities_is_same_and_of_different_values_exit_1(bad_logs):
    same = CliRunner().invoke(cli, ["diff", str(bad_logs["inf"]), str(bad_logs["inf"])])
    assert same.exit_code == 0, same.output
    different = CliRunner().invoke(cli, ["diff", str(bad_logs["good"]), str(bad_logs["inf"])])
    assert different.exit_code == 1, different.output


# -- the real entry point: one case per command ----------------------------------------------
ENTRY_POINT_CASES = [
    ("info", ["info", "{log:not_mcap}"], "not an MCAP file"),
    ("record-synth", ["record", "synth", "--out", "OUT", "--seed", "-1"], "seed"),
    ("record-udp", ["record", "udp", "--listen", "127.0.0.1:0", "--out", "OUT",
                    "--flush-interval", "0"], "--flush-interval"),
    ("stream", ["stream", "{log:nan}", "--to", "127.0.0.1:9"], "non-finite"),
    ("import-andydata", ["import", "andydata", "{file:dataset}", "--out", "OUT"],
     "not a finite number"),
    ("import-xsens", ["import", "xsens", "{file:text}", "--out", "OUT"], "columns"),
    ("import-rosbag", ["import", "rosbag", "{file:text}", "--out", "OUT"], "ROS bag"),
    ("train", ["train", "{log:wrong_schema}", TRAIN_TASK, "--out", "OUT"], "expected"),
    ("replay", ["replay", "{log:good}", "--model", "{model:newer}", "--out", "OUT"], "newer"),
    ("batch-replay", ["batch", "replay", "{log:good}", "--out", "OUT", "--workers", "0"],
     "workers"),
    ("diff", ["diff", "{log:header_cut}", "{log:good}"], "nothing to recover"),
    ("golden", ["golden", "check", "{file:manifest_escaping_name}"], "plain file names"),
    ("retarget", ["retarget", "{human:nan}", "--out", "OUT"], "non-finite"),
    ("track", ["track", "{log:wrong_schema}", "--out", "OUT"], NOT_A_VECTOR),
    ("simulate", ["simulate", "{joints:backwards}", "--out", "OUT"], "strictly increasing"),
    ("demo", ["demo", "--out", "OUT", "--workers", "0"], "workers"),
]


@pytest.mark.parametrize(("args", "word"), [c[1:] for c in ENTRY_POINT_CASES],
                         ids=[c[0] for c in ENTRY_POINT_CASES])
def test_real_entry_point(tmp_path, sources, args, word):
    out = tmp_path / "out"
    done = run_cli(*[str(out) if a == "OUT" else a for a in resolve(args, sources)])
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and not split_stderr(done.stderr).warnings
    assert word in assert_one_error_line(done.stderr)
    assert no_outputs(out)


def test_real_entry_point_warns_in_one_line_and_goes_on(bad_logs):
    done = run_cli("info", bad_logs["damaged"])
    assert done.returncode == 0, done.stderr
    parts = split_stderr(done.stderr)
    assert not parts.errors and len(parts.warnings) == 1, done.stderr
    assert "damaged chunk" in parts.warnings[0] and "recovered" in parts.warnings[0]
    assert "DAMAGED" in done.stdout
