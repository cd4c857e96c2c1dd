from pathlib import Path

from click.testing import CliRunner

from teleoplog.promp import ProMPModel
from teleoplog_cli.main import cli


def test_train_is_a_command_with_help():
    result = CliRunner().invoke(cli, ["train", "--help"])
    assert result.exit_code == 0
    assert "--out" in result.output and "--joint-covariance" in result.output


def test_train_without_logs_is_a_usage_error(tmp_path):
    result = CliRunner().invoke(cli, ["train", "--out", str(tmp_path / "m.npz")])
    assert result.exit_code == 2


SAMPLE_TRAIN = Path(__file__).resolve().parents[2] / "sample_logs" / "obstacles" / "train"



def test_train_writes_a_model_from_a_folder_of_logs(tmp_path):
    out = tmp_path / "model.npz"
    result = CliRunner().invoke(cli, ["train", str(SAMPLE_TRAIN), "--out", str(out),
                                      "--basis", "15"])
    assert result.exit_code == 0, result.output
    model = ProMPModel.load(out)
    assert model.basis.n_basis == 15
    assert len(model.training_files) == len(list(SAMPLE_TRAIN.rglob("*.mcap")))
    assert "wrote" in result.output


def test_train_on_an_empty_folder_is_a_one_line_error(tmp_path):
    result = CliRunner().invoke(cli, ["train", str(tmp_path), "--out", str(tmp_path / "m")])
    assert result.exit_code == 2
    assert "no .mcap log" in result.output
