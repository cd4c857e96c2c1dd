"""The README's main command, end to end: `teleoplog demo`."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

from rerun.chunk import RrdReader

from teleoplog.channels import HAND_CHANNELS

ROOT = Path(__file__).resolve().parents[1]


def test_demo_trains_replays_and_summarises(tmp_path):
    out = tmp_path / "demo"
    done = subprocess.run([sys.executable, "-m", "teleoplog_cli", "demo", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={"PYTHONPATH": f"{ROOT}:{ROOT / 'cli'}", "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Feedback RMS against the non-delayed motion" in done.stdout
    recognised = re.search(r"task recognised in (\d+)/41 test motions", done.stdout)
    assert recognised and int(recognised.group(1)) >= 31  # 33 on the calibrated logs
    assert "Traceback" not in done.stderr
    # Issue 7's criterion with the whole-body IK (the demo runs it), on the sample logs
    # calibrated to the paper's operators (issue 20; the criterion 0.3 held on the tidy
    # generator, tests/replay/test_compensation.py): against the robot's own motion without
    # delay (Table S2's non-delayed trajectory), every hand coordinate at most 0.7x (0.53-
    # 0.69 measured) and every channel below 1.
    table = json.loads((out / "table_s2.json").read_text())
    hands = {c: round(table[c]["ratio"], 3) for c in HAND_CHANNELS}
    assert all(ratio <= 0.7 for ratio in hands.values()), hands
    worse = {c: round(row["ratio"], 3) for c, row in table.items() if not row["ratio"] < 1.0}
    assert not worse, f"compensation is not better on {worse}"
    # Against the operator's own stream the robot's own error is counted too: the IK
    # follows the hands to a millimetre, but the reference low-pass (0.2 s by default,
    # docs/simulation.md) makes the robot lag, which compensation cannot remove: the
    # hands' ratios are higher, by less than 0.1.
    vs_operator = json.loads((out / "table_s2_vs_operator.json").read_text())
    for channel in HAND_CHANNELS:
        assert table[channel]["ratio"] <= vs_operator[channel]["ratio"] \
            < table[channel]["ratio"] + 0.1
    assert len(list((out / "compensated").rglob("*.mcap"))) == 41
    assert len(list((out / "delayed").rglob("*.mcap"))) == 41
    assert RrdReader(out / "demo.rrd").recordings()
