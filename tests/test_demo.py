"""The README's main command, end to end: `teleoplog demo`."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from rerun.chunk import RrdReader

ROOT = Path(__file__).resolve().parents[1]


def test_demo_trains_replays_and_summarises(tmp_path):
    out = tmp_path / "demo"
    done = subprocess.run([sys.executable, "-m", "teleoplog_cli", "demo", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={"PYTHONPATH": f"{ROOT}:{ROOT / 'cli'}", "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Feedback RMS against the operator's motion" in done.stdout
    assert "Traceback" not in done.stderr
    table = json.loads((out / "table_s2.json").read_text())
    for channel in ("r_hand_x", "r_hand_y", "r_hand_z"):
        assert table[channel]["ratio"] < 1.0, (channel, table[channel])
    assert len(list((out / "compensated").rglob("*.mcap"))) == 41
    assert len(list((out / "delayed").rglob("*.mcap"))) == 41
    assert RrdReader(out / "demo.rrd").recordings()
