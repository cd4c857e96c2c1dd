"""The shared Xsens recordings (real human motion), retargeted and split leave-one-out.

They are not in the repository: :mod:`teleoplog.data.shared` finds them (``../shared/``
from the repository's root, or under ``$TELEOPLOG_SHARED``); every test here skips, saying
why, when they are absent. The preparation itself is
:func:`teleoplog.analysis.real_motion.prepare_leave_one_out`.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from teleoplog.analysis.real_motion import HOLD_S, LeaveOneOut, prepare_leave_one_out
from teleoplog.data.shared import (
    XSENS_RECORDINGS,
    has_xsens_recordings,
    missing_reason,
    shared_path,
)

__all__ = ["HOLD_S", "LeaveOneOut"]


@pytest.fixture(scope="session")
def xsens_recordings() -> Path:
    folder = shared_path(XSENS_RECORDINGS)
    if not has_xsens_recordings(folder):
        pytest.skip(missing_reason(folder))
    return folder


@pytest.fixture(scope="session")
def leave_one_out(xsens_recordings, tmp_path_factory) -> LeaveOneOut:
    """Import (Xsens, 100 Hz), retarget (S2) and train one model per held-out recording."""
    return prepare_leave_one_out(xsens_recordings, tmp_path_factory.mktemp("xsens"))
