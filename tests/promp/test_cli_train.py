import importlib.util

import pytest
from click.testing import CliRunner

from teleoplog_cli.main import cli


def test_train_is_a_command_with_help():
    result = CliRunner().invoke(cli, ["train", "--help"])
    assert result.exit_code == 0
    assert "--out" in result.output and "--joint-covariance" in result.output


def test_train_without_logs_is_a_usage_error(tmp_path):
    result = CliRunner().invoke(cli, ["train", "--out", str(tmp_path / "m.npz")])
    assert result.exit_code == 2


@pytest.mark.skipif(importlib.util.find_spec("teleoplog.data") is not None,
                    reason="the log layer is present")
def test_train_without_the_log_layer_fails_with_one_line(tmp_path):
    log = tmp_path / "demo.mcap"
    log.write_bytes(b"")
    result = CliRunner().invoke(cli, ["train", str(log), "--out", str(tmp_path / "m.npz")])
    assert result.exit_code == 2
    assert "log layer" in result.output
    assert not (tmp_path / "m.npz").exists()
