"""A batch job that writes a log slowly (for the interrupt tests: killed while it writes)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from teleoplog.channels import REFERENCE_CHANNELS
from teleoplog.log import LogWriter
from teleoplog.log.topics import OPERATOR_REFERENCE

STEP_S = 0.02


def slow_log(source: Path, target: Path, options: dict) -> int:
    """``options["messages"]`` references, one every :data:`STEP_S`, into ``target``."""
    values = np.zeros(len(REFERENCE_CHANNELS))
    with LogWriter(target, chunk_size=256) as writer:
        for i in range(options["messages"]):
            writer.write_reference(OPERATOR_REFERENCE, i * 10_000_000, REFERENCE_CHANNELS,
                                   values)
            writer.flush()
            time.sleep(STEP_S)
    return options["messages"]
