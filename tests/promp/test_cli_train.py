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


def test_train_task_and_topic_options_label_logs_without_a_demonstration_record(tmp_path):
    """Logs with references on another topic and no metadata train with --task/--topic."""
    from teleoplog.log import LogReader, LogWriter

    sources = sorted((SAMPLE_TRAIN.parent / "train").rglob("*.mcap"))[:4]
    copies = []
    for i, source in enumerate(sources):
        columns = LogReader(source).columns("/operator/reference")
        copies.append(tmp_path / f"{i}.mcap")
        with LogWriter(copies[-1]) as writer:
            for stamp, row in zip(columns.stamps_ns.tolist(), columns.values, strict=True):
                writer.write_reference("/teleop/targets", stamp, columns.names, row)
    out = tmp_path / "model.npz"
    runner = CliRunner()
    missing = runner.invoke(cli, ["train", *map(str, copies), "--out", str(out)])
    assert missing.exit_code == 2 and "has no topic '/operator/reference'" in missing.output
    unlabelled = runner.invoke(cli, ["train", *map(str, copies), "--out", str(out),
                                     "--topic", "/teleop/targets"])
    assert unlabelled.exit_code == 2 and "give it with --task" in unlabelled.output
    result = runner.invoke(cli, ["train", *map(str, copies), "--out", str(out),
                                 "--topic", "/teleop/targets", "--task", "reach"])
    assert result.exit_code == 0, result.output
    assert [task.name for task in ProMPModel.load(out).tasks] == ["reach"]
