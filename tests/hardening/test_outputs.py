"""Outputs: what may be replaced, their permissions, an --out naming a folder.

The rule (docs/hardening.md): a derived output (replay, train, track, retarget, ...) is
replaced by a re-run, whole; a recording of live data (`record udp`) cannot be made again
and is never replaced unless ``--force``.
"""

from __future__ import annotations

import os
import stat
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner, Result

from teleoplog.files.atomic import leftover_partials, save_npz_atomically, write_text_atomically
from teleoplog.log import LogReader
from teleoplog.log.topics import RECEIVED_PACKETS
from teleoplog_cli.main import cli
from tests.hardening.inputs import SAMPLES, split_stderr

ROOT = Path(__file__).resolve().parents[2]


def run(*args: object) -> Result:
    """The click group in-process (fast; the same error handling as the entry point)."""
    return CliRunner().invoke(cli, [str(a) for a in args])


def _one_error(result: Result, fragment: str) -> None:
    assert result.exit_code == 2, (result.stdout, result.stderr, result.exception)
    parts = split_stderr(result.stderr)
    assert len(parts.errors) == 1 and not parts.warnings, result.stderr
    assert fragment in parts.errors[0], result.stderr


def _record(out: Path, *extra: str) -> Result:
    return run("record", "udp", "--listen", "127.0.0.1:0", "--out", out, "--duration", "0.3",
               *extra)


@pytest.mark.parametrize("existing", ["log", "partial"])
def test_record_udp_never_replaces_a_recording_unless_forced(tmp_path, existing):
    out = tmp_path / "received.mcap"
    kept = out if existing == "log" else out.with_name(out.name + ".partial")
    kept.write_bytes(b"an earlier recording" * 1000)

    refused = _record(out)
    _one_error(refused, "--force")
    assert "listening" not in refused.stderr  # refused before it listens
    assert kept.read_bytes() == b"an earlier recording" * 1000
    assert [p.name for p in tmp_path.iterdir()] == [kept.name]

    forced = _record(out, "--force")
    assert forced.exit_code == 0, forced.stderr
    assert LogReader(out).topics().get(RECEIVED_PACKETS) is None  # nothing was sent
    # An unfinished recording is never lost: --force records beside it, under a new name.
    assert leftover_partials(out) == ([kept] if existing == "partial" else [])
    if existing == "partial":
        assert kept.read_bytes() == b"an earlier recording" * 1000


def test_derived_outputs_are_replaced_whole_by_a_rerun(tmp_path, models, bad_logs):
    out = tmp_path / "replay.mcap"
    log = SAMPLES / "test" / "pick_low" / "0.mcap"
    for seed in ("0", "1"):
        done = run("replay", log, "--model", models["good"], "--no-ik", "--seed", seed,
                   "--out", out)
        assert done.exit_code == 0, done.stderr
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            reader = LogReader(out)
        assert reader.metadata()["provenance"]["config"].count(f'"seed": {seed}') == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["replay.mcap"]
    before = out.read_bytes()
    failed = run("replay", bad_logs["nan"], "--model", models["good"], "--no-ik", "--out", out)
    _one_error(failed, "non-finite")
    assert out.read_bytes() == before  # a failed re-run leaves the old output as it was


UMASK = 0o027
"""Neither the usual 022 nor 077: a file made 0600 whatever the umask shows."""


def test_every_output_honours_the_umask(tmp_path):
    """Models and tables (temporary file, then rename) get the mode ``open()`` gives, like
    MCAPs: they were 0600 whatever the umask (tempfile.mkstemp)."""
    previous = os.umask(UMASK)
    try:
        trained = run("train", SAMPLES / "train" / "pick_low", "--out", tmp_path / "model.npz",
                      "--onset-speed", "0.02")
        assert trained.exit_code == 0, trained.stderr
        replayed = run("replay", SAMPLES / "test" / "pick_low" / "0.mcap", "--model",
                       tmp_path / "model.npz", "--no-ik", "--out", tmp_path / "replay.mcap")
        assert replayed.exit_code == 0, replayed.stderr
        write_text_atomically(tmp_path / "table_s2.json", "{}")  # demo's tables
        save_npz_atomically(tmp_path / "arrays.npz", {"x": np.zeros(3)})
    finally:
        os.umask(previous)
    modes = {p.name: stat.S_IMODE(p.stat().st_mode) for p in tmp_path.iterdir()}
    assert set(modes) == {"model.npz", "replay.mcap", "table_s2.json", "arrays.npz"}
    assert modes == dict.fromkeys(modes, 0o666 & ~UMASK), {k: oct(v) for k, v in modes.items()}


@pytest.mark.parametrize("how", ["trailing-separator", "existing-folder"])
@pytest.mark.parametrize("command", ["retarget", "track", "record-udp"])
def test_an_output_file_named_like_a_folder_is_refused(tmp_path, human_logs, how, command):
    """`retarget H --out rtdir/` wrote a FILE named rtdir: a file --out naming a folder is
    refused, whether the folder exists or not."""
    if how == "existing-folder":
        (tmp_path / "rtdir").mkdir()
    out = f"{tmp_path / 'rtdir'}{os.sep if how == 'trailing-separator' else ''}"
    args = {"retarget": ["retarget", human_logs["good"], "--out", out],
            "track": ["track", SAMPLES / "test" / "pick_low" / "0.mcap", "--out", out],
            "record-udp": ["record", "udp", "--listen", "127.0.0.1:0", "--out", out,
                           "--duration", "0.3"]}[command]
    _one_error(run(*args), "is a folder")
    after = list(tmp_path.iterdir())
    assert after == ([] if how == "trailing-separator" else [tmp_path / "rtdir"])
    assert all(p.is_dir() and not any(p.iterdir()) for p in after)


@pytest.mark.parametrize("command", ["view", "replay", "train", "track", "simulate"])
def test_an_output_file_in_a_missing_folder_is_refused_and_no_folder_made(tmp_path, command):
    """`view --rrd /missing/dir/a.rrd` made the folders: an output file's folder must exist
    (a typo in it would otherwise make folders), as for every output file."""
    replayed = ROOT / "sample_logs" / "golden" / "bottle_promp_ik.mcap"
    motion = SAMPLES / "test" / "pick_low" / "0.mcap"
    out = tmp_path / "missing" / "dir" / "a"
    args = {"view": ["view", replayed, "--rrd", f"{out}.rrd"],
            "replay": ["replay", motion, "--predictor", "delayed", "--out", f"{out}.mcap"],
            "train": ["train", SAMPLES / "train", "--out", f"{out}.npz"],
            "track": ["track", motion, "--out", f"{out}.mcap"],
            "simulate": ["simulate", motion, "--out", f"{out}.mcap"]}[command]
    _one_error(run(*args), "does not exist; create it first")
    assert not (tmp_path / "missing").exists()
