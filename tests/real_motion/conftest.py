"""The shared Xsens recordings (real human motion), retargeted and split leave-one-out.

They are not in the repository: they are found at ``../shared/`` from the repository's
root, or under ``$TELEOPLOG_SHARED``; every test here skips when they are absent.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import pytest

RECORDINGS = "data/xsens_putasidebox"
REPO_ROOT = Path(__file__).resolve().parents[2]


def shared_folder() -> Path | None:
    """The shared data folder, or None when neither place holds the Xsens recordings."""
    candidates = [Path(os.environ["TELEOPLOG_SHARED"])] if os.environ.get("TELEOPLOG_SHARED") \
        else []
    candidates.append(REPO_ROOT.parent / "shared")
    for folder in candidates:
        if (folder / RECORDINGS).is_dir() and any((folder / RECORDINGS).glob("p*.csv")):
            return folder
    return None


HOLD_S = 2.5
"""The final pose held this much longer: an operator who stops (issue 20)."""


@dataclass(frozen=True)
class LeaveOneOut:
    """The retargeted recordings and, for each, a model trained on the others."""

    references: tuple[Path, ...]
    models: tuple[Path, ...]
    held: tuple[Path, ...]
    """The same recordings with their last sample repeated for HOLD_S more."""


@pytest.fixture(scope="session")
def xsens_recordings() -> Path:
    folder = shared_folder()
    if folder is None:
        pytest.skip(f"the shared Xsens recordings are absent ({RECORDINGS} under ../shared/ "
                    "or $TELEOPLOG_SHARED)")
    return folder / RECORDINGS


@pytest.fixture(scope="session")
def leave_one_out(xsens_recordings, tmp_path_factory) -> LeaveOneOut:
    """Import (Xsens, 100 Hz), retarget (S2) and train one model per held-out recording."""
    from teleoplog.data.demo_logs import load_demonstrations
    from teleoplog.data.importers.xsens import import_xsens
    from teleoplog.promp.training import train_model
    from teleoplog.retarget.logs import retarget_log

    root = tmp_path_factory.mktemp("xsens")
    human = import_xsens([xsens_recordings], root / "human", task="putaside")
    references = []
    for log in sorted(human, key=lambda p: int(p.stem)):
        references.append(retarget_log(log, root / "ref" / log.name)[0])
    demonstrations = load_demonstrations(references)
    models = []
    for held_out in range(len(references)):
        path = root / f"model_without_{held_out}.npz"
        train_model([d for i, d in enumerate(demonstrations) if i != held_out]).save(path)
        models.append(path)
    held = tuple(_held_final_pose(path, root / "held" / path.name) for path in references)
    return LeaveOneOut(tuple(references), tuple(models), held)


def _held_final_pose(source: Path, target: Path) -> Path:
    """``source`` with its last sample repeated for HOLD_S more, at its sample period."""
    import numpy as np

    from teleoplog.data.demo_logs import load_demonstration
    from teleoplog.log import LogReader, LogWriter
    from teleoplog.log.topics import OPERATOR_REFERENCE

    demo = load_demonstration(source)
    period = int(np.median(np.diff(demo.stamps_ns)))
    extra = int(round(HOLD_S * 1e9 / period))
    stamps = np.concatenate([demo.stamps_ns, demo.stamps_ns[-1] + period * np.arange(1, extra + 1)])
    values = np.concatenate([demo.values, np.repeat(demo.values[-1:], extra, axis=0)])
    target.parent.mkdir(parents=True, exist_ok=True)
    metadata = {"demonstration": dict(LogReader(source).metadata()["demonstration"])}
    with LogWriter(target, metadata=metadata) as writer:
        for stamp, row in zip(stamps.tolist(), values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, demo.channels, row)
    return target
