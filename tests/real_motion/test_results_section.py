"""Issue 20, point 6: the real-motion section of docs/results.md (`teleoplog results`)."""

from __future__ import annotations

import re
from collections import defaultdict

import numpy as np
import pytest

from teleoplog.analysis.results import REAL_MOTION_TITLE, real_motion_section
from teleoplog.channels import HAND_CHANNELS


def _s2_rows(lines: list[str], start: int) -> list[list[str]]:
    """The rows of the Table S2 that follows line ``start``."""
    rows = []
    for line in lines[start:]:
        if line.startswith("| putaside/"):
            rows.append([c.strip() for c in line.strip("|").split("|")])
        elif rows:
            break
    return rows


@pytest.mark.slow
def test_the_section_on_the_xsens_recordings(xsens_recordings, leave_one_out, tmp_path):
    lines = real_motion_section(xsens_recordings, tmp_path, prepared=leave_one_out)
    text = "\n".join(lines)
    assert lines[0] == REAL_MOTION_TITLE
    n = len(leave_one_out.references)
    for heading in ("### Table S1, leave-one-out (cm)", "### Forecasts 1 s and 2 s ahead",
                    "### Table S2 with the oracle bound (mm)", "#### The recordings as they are",
                    "#### With the final pose held 2.5 s longer",
                    "### Falls (simulated robot side)"):
        assert heading in text
    assert all(f"| {c} |" in text for c in HAND_CHANNELS)
    assert "/work" not in text and "/tmp" not in text  # no path of this machine

    ahead = [line for line in lines if re.match(r"\| [12] s \|", line)]
    assert len(ahead) == 2
    for line in ahead:                    # the ProMP forecasts better than holding still
        promp, delayed = (float(c) for c in line.strip("|").split("|")[1:3])
        assert promp < delayed

    for heading in ("#### The recordings as they are",
                    "#### With the final pose held 2.5 s longer"):
        rows = _s2_rows(lines, lines.index(heading))
        assert len(rows) == n * len(HAND_CHANNELS)
        per_recording = defaultdict(list)
        for recording, _, _, delayed, oracle, _, attainable, share in rows:
            per_recording[recording].append((float(delayed), float(oracle)))
            # The IK couples the coordinates: on one that hardly moves a perfect reference
            # may cost a few hundredths of a mm, never more than 0.1 mm.
            assert float(oracle) <= float(delayed) + 0.1
            assert share == "-" or float(attainable) >= 0.1
        for recording, values in per_recording.items():
            delayed, oracle = np.mean(values, axis=0)
            assert oracle < delayed, recording

    default = next(line for line in lines if line.startswith("| 0.2 s (default) |"))
    assert f"| 0 of {2 * n} |" in default
    paper = next(line for line in lines if line.startswith("| 0 (the paper's) |"))
    assert int(paper.split("|")[2].split()[0]) >= 3  # the contrast is not vacuous


def test_without_the_recordings_one_line_says_why(tmp_path):
    lines = real_motion_section(tmp_path / "absent", tmp_path / "work")
    assert [line for line in lines if line] == [
        "Real motion (the shared Xsens recordings): skipped, shared data absent: no absent "
        "(they are found at ../shared/ from the repository root, or where $TELEOPLOG_SHARED "
        "points)."]
    assert not (tmp_path / "work").exists()
