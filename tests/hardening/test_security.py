"""What the toolkit never lets in: network exposure by default, pickles, paths out of folders."""

from __future__ import annotations

import inspect
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.batch import plan_jobs
from teleoplog.data.demo_logs import DEMONSTRATION
from teleoplog.data.importers.andydata import write_andydata_layout
from teleoplog.errors import ConfigError, LogFormatError, ModelError
from teleoplog.log import LogReader
from teleoplog.log.topics import OPERATOR_REFERENCE
from teleoplog.net.recorder import UdpRecorder
from teleoplog.promp.model import ProMPModel
from teleoplog_cli.commands.net import udp
from teleoplog_cli.main import cli
from tests.hardening.inputs import ROOT, TEST_LOG, write_reference_log, write_segment_csv


def _inside(folder: Path, paths) -> bool:
    return all(Path(p).resolve().is_relative_to(folder.resolve()) for p in paths)


# -- network ------------------------------------------------------------------------------
def test_the_recorder_binds_loopback_unless_told_otherwise(tmp_path):
    listen = next(p for p in udp.params if p.name == "listen")
    assert listen.default.startswith("127.0.0.1:")
    assert inspect.signature(UdpRecorder).parameters["host"].default == "127.0.0.1"
    with UdpRecorder(tmp_path / "x.mcap") as recorder:
        assert recorder.address[0] == "127.0.0.1"


def test_listening_on_every_interface_is_said_on_stderr(tmp_path):
    result = CliRunner().invoke(cli, ["record", "udp", "--listen", "0.0.0.0:0", "--out",
                                      str(tmp_path / "any.mcap"), "--duration", "0.2"])
    assert result.exit_code == 0, result.output
    assert "not loopback: reachable from the network" in result.stderr


# -- files that could run code --------------------------------------------------------------
@pytest.mark.parametrize("kind", ["object_array", "object_header"])
def test_a_model_holding_a_pickled_object_is_refused(models, kind):
    with pytest.raises(ModelError, match="not a teleoplog model file"):
        ProMPModel.load(models[kind])
    assert ProMPModel.load(models["good"]).task_names  # the same file without it loads


def test_no_code_path_unpickles_or_evaluates():
    """Model, config, manifest and log files go through np.load(allow_pickle=False), json
    and the MCAP/CDR parsers: no pickle, eval, exec, marshal or yaml.load anywhere."""
    pattern = re.compile(r"\bpickle\b|allow_pickle\s*=\s*True|\beval\(|\bexec\(|\bmarshal\b"
                         r"|yaml\.load\(|\bshelve\b")
    offenders = []
    for folder in (ROOT / "teleoplog", ROOT / "cli"):
        for path in folder.rglob("*.py"):
            for number, line in enumerate(path.read_text().splitlines(), start=1):
                code = line.split("#", 1)[0]
                if pattern.search(code) and "no pickle" not in code:
                    offenders.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not offenders, offenders


# -- paths never leave the output folder -------------------------------------------------------
@pytest.mark.parametrize("task", ["../../escaped", "/etc/cron.d/x", "..", "a/../../b"])
def test_import_task_option_cannot_leave_the_output_folder(tmp_path, task):
    csv = write_segment_csv(tmp_path / "in" / "p1.csv", n=10)
    out = tmp_path / "deep" / "out"
    result = CliRunner().invoke(cli, ["import", "xsens", str(csv), "--out", str(out),
                                      "--task", task])
    written = [p for p in tmp_path.rglob("*.mcap")]
    assert _inside(out, written)
    if result.exit_code == 0:
        assert len(written) == 1
    else:  # nothing left of the name: refused in one line
        assert result.exit_code == 2 and not written


def test_import_rosbag_named_like_a_path_stays_inside(tmp_path, human_logs):
    bag = tmp_path / "..weird..name.mcap"
    shutil.copy(human_logs["good"], bag)
    out = tmp_path / "out"
    for task in (None, "../../up"):
        args = ["import", "rosbag", str(bag), "--out", str(out)]
        result = CliRunner().invoke(cli, args + (["--task", task] if task else []))
        assert result.exit_code == 0, result.output
    written = list(tmp_path.rglob("*.mcap"))
    assert _inside(out, [p for p in written if p != bag]) and len(written) == 3


@pytest.mark.parametrize(("field", "value"), [("task", "../../../escaped"),
                                              ("split", "../../escaped"),
                                              ("repetition", "x")])
def test_log_metadata_cannot_steer_an_export_out_of_its_folder(tmp_path, field, value):
    reader = LogReader(TEST_LOG)
    columns = reader.columns(OPERATOR_REFERENCE)
    info = {**reader.metadata()[DEMONSTRATION], field: value}
    log = write_reference_log(tmp_path / "evil.mcap", columns.stamps_ns, columns.values,
                              metadata={DEMONSTRATION: info})
    out = tmp_path / "a" / "b" / "export"
    with pytest.raises(LogFormatError):
        write_andydata_layout([log], out, split_folders=True)
    assert not [p for p in tmp_path.rglob("*.csv")]


def test_batch_outputs_stay_in_the_output_folder(tmp_path):
    inputs = tmp_path / "logs" / "sub"
    inputs.mkdir(parents=True)
    shutil.copy(TEST_LOG, inputs / "0.mcap")
    out = tmp_path / "out"
    dotted = tmp_path / "logs" / "sub" / ".." / "sub" / "0.mcap"  # a file given by a path
    jobs = plan_jobs([inputs / "0.mcap", dotted], [tmp_path / "logs"], out, {})
    assert _inside(out, [j.target for j in jobs])
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out.mkdir()
    (out / "sub").symlink_to(elsewhere)  # a link in the output folder pointing out of it
    with pytest.raises(ConfigError, match="leave the output folder"):
        plan_jobs([inputs / "0.mcap"], [tmp_path / "logs"], out, {})


def test_golden_inputs_may_be_anywhere_but_outputs_stay_in_its_folder(tmp_path):
    """Decision (docs/hardening.md): a manifest is reviewed code; it reads its inputs where
    it says (the shipped one reads ../multiple-tasks) and writes only <folder>/<name>.mcap."""
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    short = elsewhere / "short.mcap"
    columns = LogReader(TEST_LOG).columns(OPERATOR_REFERENCE)
    write_reference_log(short, columns.stamps_ns[:60], columns.values[:60])
    folder = tmp_path / "golden"
    folder.mkdir()
    manifest = folder / "manifest.json"
    manifest.write_text(json.dumps({"cases": [{
        "name": "outside_input", "input": "../elsewhere/short.mcap",
        "config": {"predictor": "delayed", "ik": False, "tail_s": 0.1}}]}))
    result = CliRunner().invoke(cli, ["golden", "update", str(manifest)])
    assert result.exit_code == 0, result.output
    written = {p for p in tmp_path.rglob("*.mcap")} - {short}
    assert written == {folder / "outside_input.mcap"}
    check = CliRunner().invoke(cli, ["golden", "check", str(manifest)])
    assert check.exit_code == 0, check.output
    assert np.isfinite(LogReader(folder / "outside_input.mcap")
                       .columns(OPERATOR_REFERENCE).values).all()
