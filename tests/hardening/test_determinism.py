"""Same inputs and seed, same bytes: batch replay (any worker count), imports, training.

`replay` (tests/replay/test_replay.py::test_same_seed_is_byte_identical_and_another_seed_
differs) and `record synth` (tests/log/test_log_cli.py::test_record_synth_multiple_tasks)
are checked where they live; this adds what was not.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from click.testing import CliRunner

from teleoplog.log import LogReader
from teleoplog_cli.main import cli
from tests.hardening.inputs import SAMPLES, write_segment_csv

LOGS = [SAMPLES / "test" / "pick_low" / "0.mcap", SAMPLES / "test" / "place_table" / "1.mcap",
        SAMPLES / "test" / "reach_bottle_table" / "2.mcap"]
OPTIONS = ["--no-ik", "--seed", "7", "--loss", "bernoulli:p=0.05", "--jitter-buffer", "0.05"]


def _run(*args) -> None:
    result = CliRunner().invoke(cli, [str(a) for a in args])
    assert result.exit_code == 0, (args, result.output, result.exception)


def _tree(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_batch_replay_is_byte_identical_for_any_worker_count_and_to_replay(tmp_path, models):
    source = tmp_path / "in"
    for log in LOGS:
        target = source / log.parent.name / log.name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(log, target)
    model = models["good"]
    _run("batch", "replay", source, "--out", tmp_path / "one", "--model", model,
         "--workers", "1", *OPTIONS)
    _run("batch", "replay", source, "--out", tmp_path / "two", "--model", model,
         "--workers", "2", *OPTIONS)
    one, two = _tree(tmp_path / "one"), _tree(tmp_path / "two")
    assert len(one) == len(LOGS) and one == two
    single = tmp_path / "single.mcap"
    _run("replay", source / "pick_low" / "0.mcap", "--model", model, "--out", single, *OPTIONS)
    assert single.read_bytes() == one["pick_low/0.mcap"]
    other = tmp_path / "other_seed.mcap"  # and the seed does change the output
    _run("replay", source / "pick_low" / "0.mcap", "--model", model, "--out", other,
         *OPTIONS[:1], *OPTIONS[3:], "--seed", "8")
    assert other.read_bytes() != one["pick_low/0.mcap"]


def test_a_replay_is_byte_identical_wherever_its_inputs_are(tmp_path, models, monkeypatch):
    """The provenance names the inputs by file name and hash (and by the path typed, when
    relative), not by this machine's folders: the same files replayed in two folders, by
    absolute paths or from inside each folder, give the same bytes."""
    outputs = []
    for place in ("here", "there/deeper"):
        folder = tmp_path / place
        folder.mkdir(parents=True)
        shutil.copy(LOGS[0], folder / "motion.mcap")
        shutil.copy(models["good"], folder / "model.npz")
        _run("replay", folder / "motion.mcap", "--model", folder / "model.npz", "--out",
             folder / "absolute.mcap", *OPTIONS)
        monkeypatch.chdir(folder)
        _run("replay", "motion.mcap", "--model", "model.npz", "--out", "relative.mcap",
             *OPTIONS)
        outputs.append([(folder / f"{name}.mcap").read_bytes()
                        for name in ("absolute", "relative")])
    assert outputs[0] == outputs[1]
    named = LogReader(tmp_path / "here" / "absolute.mcap").metadata_value("provenance",
                                                                          "inputs")
    assert [(i["name"], "path" in i) for i in named] == [("motion.mcap", False),
                                                         ("model.npz", False)]
    typed = LogReader(tmp_path / "here" / "relative.mcap").metadata_value("provenance",
                                                                          "inputs")
    assert [i["path"] for i in typed] == ["motion.mcap", "model.npz"]
    assert [i["sha256"] for i in typed] == [i["sha256"] for i in named]


def test_imports_and_training_are_byte_identical(tmp_path):
    csv = write_segment_csv(tmp_path / "csv" / "p1.csv", n=30)
    dataset = tmp_path / "andy"
    _run("import", "xsens", csv, "--out", tmp_path / "xa", "--task", "t")
    _run("import", "xsens", csv, "--out", tmp_path / "xb", "--task", "t")
    assert _tree(tmp_path / "xa") == _tree(tmp_path / "xb") != {}
    from teleoplog.data.importers.andydata import export_andydata

    export_andydata(SAMPLES / "train" / "pick_low", dataset, dataset="multiple-tasks")
    _run("import", "andydata", dataset, "--out", tmp_path / "aa")
    _run("import", "andydata", dataset, "--out", tmp_path / "ab")
    assert _tree(tmp_path / "aa") == _tree(tmp_path / "ab") != {}
    train = [SAMPLES / "train" / "pick_low", SAMPLES / "train" / "place_table"]
    _run("train", *train, "--out", tmp_path / "m1.npz")
    _run("train", *train, "--out", tmp_path / "m2.npz")
    assert (tmp_path / "m1.npz").read_bytes() == (tmp_path / "m2.npz").read_bytes()
