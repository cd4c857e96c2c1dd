"""Long commands are never silent off a terminal: one line a minute while a stage lasts
(`teleoplog demo` said nothing for two minutes between two stage lines)."""

from __future__ import annotations

import io
import time

from teleoplog_cli.progress import StageProgress


def test_off_a_terminal_a_long_stage_prints_a_line_each_interval():
    stream = io.StringIO()
    with StageProgress(interval_s=0.1, stream=stream, terminal=False) as progress:
        progress.stage("replaying 41 test motions", 82)
        progress.step(3)
        time.sleep(0.45)  # no step for several intervals: the lines still come
    lines = stream.getvalue().splitlines()
    assert lines[0] == "replaying 41 test motions"
    beats = lines[1:]
    assert 2 <= len(beats) <= 6, lines
    assert all(line.startswith("replaying 41 test motions: 3/82 (3 %), 0m00s in this stage")
               for line in beats), beats


def test_a_stage_line_names_the_current_stage_and_the_time_in_all():
    stream = io.StringIO()
    with StageProgress(interval_s=0.1, stream=stream, terminal=False) as progress:
        progress.stage("training", 0)
        progress.stage("writing the Rerun recording", 0)
        time.sleep(0.25)
    beats = stream.getvalue().splitlines()[2:]
    assert beats and all(b.startswith("writing the Rerun recording, ") and b.endswith(" in all")
                         for b in beats), beats


def test_a_quiet_command_done_within_the_interval_prints_nothing():
    """`replay` and `batch` off a terminal: stderr holds only errors and warnings, unless
    a stage lasts an interval."""
    stream = io.StringIO()
    with StageProgress(announce=False, interval_s=60, stream=stream, terminal=False) as p:
        p.stage("batch replay: 3 logs", 3)
        p.step(3)
    assert stream.getvalue() == ""


def test_at_a_terminal_no_heartbeat_lines():
    stream = io.StringIO()
    with StageProgress(interval_s=0.05, stream=stream, terminal=True) as progress:
        progress.stage("Table S1 on 9 motions", 9)
        time.sleep(0.2)
        progress.step(9)
    assert "in this stage" not in stream.getvalue()
    assert stream.getvalue().splitlines()[0] == "Table S1 on 9 motions"
