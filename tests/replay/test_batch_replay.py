"""`teleoplog batch replay`: every log of a folder, failures reported, reruns skip."""

from __future__ import annotations

import shutil

import pytest
from click.testing import CliRunner

from teleoplog.log import LogReader
from teleoplog_cli.main import cli


def _folder(tmp_path, test_log):
    folder = tmp_path / "logs" / "sub"
    folder.mkdir(parents=True)
    for i in range(3):
        shutil.copy(test_log, folder / f"{i}.mcap")
    return tmp_path / "logs"


def test_batch_replays_every_log_in_parallel_and_skips_on_rerun(tmp_path, test_log):
    logs, out = _folder(tmp_path, test_log), tmp_path / "out"
    args = ["batch", "replay", str(logs), "--out", str(out), "--predictor", "delayed",
            "--no-ik", "--workers", "2"]
    first = CliRunner().invoke(cli, args)
    assert first.exit_code == 0, first.output
    assert "3 replayed, 0 already complete, 0 failed" in first.output
    outputs = sorted(out.rglob("*.mcap"))
    assert [p.relative_to(out).as_posix() for p in outputs] == [
        "sub/0.mcap", "sub/1.mcap", "sub/2.mcap"]
    assert LogReader(outputs[0]).has_topic("/operator/feedback")
    again = CliRunner().invoke(cli, args)
    assert "0 replayed, 3 already complete" in again.output
    forced = CliRunner().invoke(cli, [*args, "--force"])
    assert "3 replayed" in forced.output


def test_one_bad_log_is_reported_and_the_rest_done(tmp_path, test_log):
    logs = _folder(tmp_path, test_log)
    (logs / "sub" / "1.mcap").write_bytes(b"not an mcap file")
    result = CliRunner().invoke(cli, ["batch", "replay", str(logs), "--out",
                                      str(tmp_path / "out"), "--predictor", "delayed",
                                      "--no-ik"])
    assert result.exit_code == 1
    assert "2 replayed, 0 already complete, 1 failed" in result.output
    assert "1.mcap" in result.output and "not an MCAP file" in result.output
    assert not (tmp_path / "out" / "sub" / "1.mcap").exists()


@pytest.mark.extra
def test_batch_on_a_dask_cluster(tmp_path, test_log):
    distributed = pytest.importorskip("dask.distributed", reason="needs the 'cluster' extra (dask)")
    logs = _folder(tmp_path, test_log)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        result = CliRunner().invoke(cli, ["batch", "replay", str(logs), "--out",
                                          str(tmp_path / "out"), "--predictor", "delayed",
                                          "--no-ik", "--scheduler", cluster.scheduler_address])
    assert result.exit_code == 0, result.output
    assert "3 replayed" in result.output


def test_unreachable_scheduler_is_a_one_line_error(tmp_path, test_log):
    logs = _folder(tmp_path, test_log)
    result = CliRunner().invoke(cli, ["batch", "replay", str(logs), "--out",
                                      str(tmp_path / "out"), "--predictor", "delayed",
                                      "--no-ik", "--scheduler", "tcp://127.0.0.1:1"])
    assert result.exit_code == 2 and "scheduler" in result.output


def test_a_cut_output_is_redone_and_an_output_folder_inside_the_inputs_is_not_input(
        tmp_path, test_log):
    """Re-running redoes an output that is not a whole log (cut, or junk) instead of
    skipping it; an --out inside the input folder holds outputs, never inputs."""
    logs = _folder(tmp_path, test_log)
    out = logs / "replays"
    args = ["batch", "replay", str(logs), "--out", str(out), "--predictor", "delayed",
            "--no-ik"]
    first = CliRunner().invoke(cli, args)
    assert "3 replayed, 0 already complete, 0 failed" in first.output, first.output
    cut = out / "sub" / "1.mcap"
    cut.write_bytes(cut.read_bytes()[:1000])
    (out / "sub" / "2.mcap").write_text("junk")
    again = CliRunner().invoke(cli, args)
    assert again.exit_code == 0, again.output
    assert "2 replayed, 1 already complete, 0 failed" in again.output
    assert not LogReader(cut).recovered
    assert not (out / "replays").exists()


def test_colliding_outputs_name_both_inputs(tmp_path, test_log):
    for name in ("a", "b"):
        (tmp_path / name).mkdir()
        shutil.copy(test_log, tmp_path / name / "0.mcap")
    result = CliRunner().invoke(cli, ["batch", "replay", str(tmp_path / "a"),
                                      str(tmp_path / "b"), "--out", str(tmp_path / "out"),
                                      "--predictor", "delayed", "--no-ik"])
    assert result.exit_code == 2
    assert f"{tmp_path / 'a' / '0.mcap'} and {tmp_path / 'b' / '0.mcap'}" in result.output
