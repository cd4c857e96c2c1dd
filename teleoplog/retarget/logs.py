"""Retargeting logs: a human log's ``/operator/segments`` into an ``/operator/reference`` log.

The human log is what ``teleoplog import xsens`` writes: one tf2_msgs/TFMessage per
sample, a transform world -> segment for each MVN segment. The output is a demonstration
log on REFERENCE_CHANNELS (the input's ``demonstration`` record is carried over, marked
as retargeted), ready for ``teleoplog train``, ``replay`` or ``track``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from teleoplog.control.robot import DEFAULT_MODEL, RobotModel
from teleoplog.errors import LogFormatError
from teleoplog.retarget.human import MVN_SEGMENTS, HumanMotion
from teleoplog.retarget.retarget import ReferenceTrajectory, RetargetConfig, retarget

AXES = ("x", "y", "z", "qw", "qx", "qy", "qz")


def read_human_log(path: Path | str, topic: str | None = None) -> HumanMotion:
    """The MVN segment stream of a log (every message must carry the 23 segments)."""
    from teleoplog.log import LogReader
    from teleoplog.log.topics import OPERATOR_SEGMENTS

    topic = topic or OPERATOR_SEGMENTS
    reader = LogReader(path)
    if not reader.has_topic(topic):
        raise LogFormatError(f"{path}: no topic {topic} (import a human recording first)")
    from teleoplog.log import types as t

    reader.expect_type(topic, t.TF_MESSAGE)
    columns = reader.columns(topic)
    missing = [s for s in MVN_SEGMENTS if f"{s}.x" not in columns.names]
    if missing:
        raise LogFormatError(f"{path}: topic {topic} lacks MVN segments: {', '.join(missing)}")
    table = np.stack(
        [columns.select([f"{s}.{a}" for a in AXES]) for s in MVN_SEGMENTS], axis=1
    )
    quaternions = table[:, :, 3:]
    norms = np.linalg.norm(quaternions, axis=2, keepdims=True)
    if np.any(norms < 1e-9) or not (np.all(np.isfinite(table)) and np.all(np.isfinite(norms))):
        raise LogFormatError(f"{path}: topic {topic} has a zero or non-finite segment pose")
    if len(columns.stamps_ns) > 1 and np.any(np.diff(columns.stamps_ns) <= 0):
        raise LogFormatError(f"{path}: topic {topic} stamps are not strictly increasing")
    return HumanMotion(columns.stamps_ns.astype(np.int64), MVN_SEGMENTS,
                       np.ascontiguousarray(table[:, :, :3]), quaternions / norms)


def retarget_log(
    human_log: Path | str,
    out: Path | str,
    model_name: str = DEFAULT_MODEL,
    config: RetargetConfig | None = None,
    topic: str | None = None,
) -> tuple[Path, ReferenceTrajectory]:
    """Retarget a human log (App. I-C, S2) into a reference log at ``out``."""
    from teleoplog.log import LogReader, LogWriter
    from teleoplog.log.time_base import for_output_of
    from teleoplog.log.topics import OPERATOR_REFERENCE
    from teleoplog.provenance import PROVENANCE, provenance

    config = config if config is not None else RetargetConfig()
    human_log = Path(human_log)
    human = read_human_log(human_log, topic)
    reference = retarget(human, RobotModel(model_name), config)
    source = LogReader(human_log)
    info: dict[str, Any] = dict(source.metadata().get("demonstration", {}))
    info |= {"retargeted": "true", "model": model_name}
    made_by = provenance("retarget", {"model": model_name, "retarget": config.to_dict()},
                         inputs=[human_log])
    first = int(reference.stamps_ns[0]) if len(reference.stamps_ns) else None
    with LogWriter(Path(out), metadata={"demonstration": info, PROVENANCE: made_by},
                   time_base=for_output_of(source.time_base, first)) as writer:
        for stamp, row in zip(reference.stamps_ns.tolist(), reference.values, strict=True):
            writer.write_reference(OPERATOR_REFERENCE, stamp, reference.channels, row)
    return Path(out), reference


def retarget_job(source: Path, target: Path, options: dict[str, Any]) -> dict[str, Any]:
    """A batch job: ``options`` holds ``model``, ``topic`` and ``config`` (a RetargetConfig
    as a dict); returns the reference's sample count."""
    config = RetargetConfig(**options.get("config", {}))
    _, reference = retarget_log(source, target, options.get("model", DEFAULT_MODEL), config,
                                options.get("topic"))
    return {"samples": len(reference.stamps_ns)}
