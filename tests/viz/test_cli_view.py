"""`teleoplog view`: default paths, --spawn without a display, cameras, bad inputs (exit 2)."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from teleoplog.log import LogReader, LogWriter
from teleoplog.log import messages as m
from teleoplog.log import topics as tp
from teleoplog.log import types as t
from teleoplog_cli.main import cli


def _run(*args: str, env: dict | None = None):
    return CliRunner().invoke(cli, ["view", *args], env=env, catch_exceptions=False)


def _png(width: int, height: int, shade: int) -> bytes:
    """A small valid grey PNG (no image library needed)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    rows = b"".join(b"\x00" + bytes([shade]) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0,
                                                             0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.suffix in (".rrd", ".partial"))


def test_default_output_is_beside_the_input_and_spawn_without_display_says_so(
        tmp_path, replay_noik, read_rrd):
    source = tmp_path / "run.mcap"
    source.write_bytes(replay_noik.read_bytes())
    result = _run(str(source), "--spawn", env={"DISPLAY": "", "WAYLAND_DISPLAY": ""})
    assert result.exit_code == 0, result.output
    assert (tmp_path / "run.rrd").is_file()
    assert not (tmp_path / "run.rrd.partial").exists()
    lines = result.output.strip().splitlines()
    assert lines[0].startswith(f"wrote {tmp_path / 'run.rrd'}")
    assert sum("no display" in line for line in lines) == 1
    recording = read_rrd(tmp_path / "run.rrd")
    assert not recording.entities("/world/iCub"), "no joint states: no robot"
    assert recording.entities("/plots/r_hand_x/")
    assert len(recording.reader.blueprints()) == 1


def test_rrd_option_and_same_input_same_recording_id(tmp_path, replay_noik, read_rrd):
    a, b = tmp_path / "a" / "one.rrd", tmp_path / "two.rrd"
    a.parent.mkdir()  # an output file's folder must exist (tests/hardening/test_outputs.py)
    assert _run(str(replay_noik), "--rrd", str(a)).exit_code == 0
    assert _run(str(replay_noik), "--rrd", str(b)).exit_code == 0
    ids = {read_rrd(p).reader.recordings()[0].recording_id for p in (a, b)}
    assert len(ids) == 1


def test_camera_frames_become_encoded_images(tmp_path, replay_noik, read_rrd):
    """A replay output with /robot/camera/<name>/compressed frames shows them in order."""
    source = tmp_path / "with_camera.mcap"
    reader = LogReader(replay_noik)
    frames = [_png(8, 6, shade) for shade in (10, 120, 250)]
    records = [(log_time, topic, reader.topic_type(topic), message)
               for topic, log_time, message in reader.messages()]
    for k, frame in enumerate(frames):
        stamp = 1_000_000_000 + k * 500_000_000
        records.append((stamp, "/robot/camera/front/compressed", t.COMPRESSED_IMAGE,
                        m.compressed_image(stamp, frame, "png")))
        if k:  # the operator sees the later frames, 0.75 s later (S7)
            shown = stamp + 750_000_000
            records.append((shown, "/operator/camera/front/compressed", t.COMPRESSED_IMAGE,
                            m.compressed_image(shown, frame, "png")))
    with LogWriter(source) as writer:  # a log is written in time order
        for log_time, topic, typename, message in sorted(records, key=lambda r: r[0]):
            writer.write(topic, typename, message, log_time)
    result = _run(str(source))
    assert result.exit_code == 0, result.output
    assert "cameras: robot/front, operator/front" in result.output
    recording = read_rrd(tmp_path / "with_camera.rrd")
    times, blobs = recording.temporal("/cameras/robot/front", "EncodedImage:blob")
    assert [bytes(b[0]) for b in blobs] == frames
    origin = reader.columns("/predictor/state").stamps_ns[0]
    np.testing.assert_array_equal(times, 1_000_000_000 + 500_000_000 * np.arange(3) - origin)
    _, types = recording.temporal("/cameras/robot/front", "EncodedImage:media_type")
    assert {x[0] for x in types} == {"image/png"}
    times, blobs = recording.temporal("/cameras/operator/front", "EncodedImage:blob")
    assert [bytes(b[0]) for b in blobs] == frames[1:]
    np.testing.assert_array_equal(
        times, 1_750_000_000 + 500_000_000 * np.arange(1, 3) - origin)


@pytest.mark.parametrize("make, message", [
    (lambda d, demo: d.joinpath("notes.mcap").write_text("not an mcap"), "is not an MCAP file"),
    (lambda d, demo: d.joinpath("demo.mcap").write_bytes(demo.read_bytes()),
     "is not a replay output (missing /predictor/state"),
    (lambda d, demo: d.joinpath("cut.mcap").write_bytes(demo.read_bytes()[:20]), "cut short"),
])
def test_bad_inputs_exit_2_with_one_line_and_no_rrd(tmp_path, test_motion, make, message):
    make(tmp_path, test_motion)
    source = next(tmp_path.iterdir())
    result = CliRunner().invoke(cli, ["view", str(source)])
    assert result.exit_code == 2
    assert len(result.output.strip().splitlines()) == 1
    assert message in result.output and "Traceback" not in result.output
    assert _leftovers(tmp_path) == []


def test_missing_file_and_wrong_suffix_exit_2(tmp_path, replay_noik):
    result = CliRunner().invoke(cli, ["view", str(tmp_path / "nothing.mcap")])
    assert result.exit_code == 2 and "no such file" in result.output
    result = CliRunner().invoke(cli, ["view", str(replay_noik), "--rrd",
                                      str(tmp_path / "out.mcap")])
    assert result.exit_code == 2 and ".rrd" in result.output
    assert _leftovers(tmp_path) == []


def test_an_error_while_writing_leaves_no_partial_file(tmp_path, replay_ik):
    """The robot model is loaded after the file is opened: a bad one must clean up."""
    target = tmp_path / "out.rrd"
    result = CliRunner().invoke(cli, ["view", str(replay_ik), "--rrd", str(target),
                                      "--robot-model", "no_such_robot"])
    assert result.exit_code == 2
    assert "unknown robot model 'no_such_robot'" in result.output
    assert _leftovers(tmp_path) == []


def test_a_cut_off_replay_output_shows_what_was_whole(tmp_path, replay_noik):
    """A replay output cut a third of the way: every topic is written in time order, so
    the part before the cut is shown, and the viewer says the file was not finished."""
    data = replay_noik.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 3])
    result = CliRunner().invoke(cli, ["view", str(cut)])
    assert result.exit_code == 0, result.output
    assert "was not finished" in result.output and "Traceback" not in result.output
    whole = LogReader(replay_noik).topics()[tp.PREDICTOR_STATE].count
    ticks = int(result.output.split(" ticks")[0].rsplit("(", 1)[1])
    assert 0 < ticks < whole


def test_an_old_format_replay_output_is_viewed(tmp_path):
    """A replay output written by earlier versions (ReferenceVector, stamps from 0)."""
    old = Path(__file__).resolve().parents[1] / "data" / "old_format" / "replay_noik.mcap"
    target = tmp_path / "old.rrd"
    result = CliRunner().invoke(cli, ["view", str(old), "--rrd", str(target)])
    assert result.exit_code == 0, result.output
    assert target.is_file() and "1148 ticks" in result.output
