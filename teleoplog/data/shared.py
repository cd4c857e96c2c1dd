"""Where the shared data (not part of the repository) are: ``../shared/`` from the
repository root on every machine that has them, or wherever ``$TELEOPLOG_SHARED`` points.

The real Xsens recordings that some tests and docs use live there
(``data/xsens_putasidebox/``); the tests that need them skip, saying so, when absent.
"""

from __future__ import annotations

import os
from pathlib import Path

SHARED_ENV = "TELEOPLOG_SHARED"
REPOSITORY_ROOT = Path(__file__).resolve().parents[2]
XSENS_RECORDINGS = "data/xsens_putasidebox"
"""The Xsens MVN "put aside box" recordings (p1.csv-p6.csv), below the shared folder."""


def shared_dir() -> Path:
    """The shared folder: ``$TELEOPLOG_SHARED`` if set, else ``../shared`` from the
    repository root."""
    given = os.environ.get(SHARED_ENV)
    return Path(given) if given else REPOSITORY_ROOT.parent / "shared"


def shared_path(relative: str) -> Path:
    """A path below the shared folder (it may not exist: see :func:`missing_reason`)."""
    return shared_dir() / relative


def has_xsens_recordings(folder: Path) -> bool:
    """Whether ``folder`` holds the Xsens recordings (a folder with ``p*.csv`` files)."""
    folder = Path(folder)
    return folder.is_dir() and any(folder.glob("p*.csv"))


def missing_reason(path: Path) -> str:
    """Why a test needing ``path`` is skipped when it is absent."""
    return (f"shared data absent: no {path} (they are found at ../shared/ from the "
            f"repository root, or where ${SHARED_ENV} points)")
