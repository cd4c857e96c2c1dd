"""What a log holds: topics, types, counts, rates, duration, metadata (for `info`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from teleoplog.log.reader import LogReader
from teleoplog.timebase import NS_PER_S


def summarize(path: Path, check: bool = False) -> dict[str, Any]:
    """A JSON-ready summary of one log, from its summary and indexes (no chunk is read
    unless the file has no summary); ``check`` reads and checks every chunk."""
    reader = LogReader(path)
    checked = reader.check() if check else None
    time_range = reader.time_range_ns()
    duration = (time_range[1] - time_range[0]) / NS_PER_S if time_range else 0.0
    topics: dict[str, dict[str, Any]] = {}
    for name, info in reader.topics().items():
        first_last = reader.time_range_ns(name) if info.count > 1 else None
        span = (first_last[1] - first_last[0]) / NS_PER_S if first_last else 0.0
        rate = (info.count - 1) / span if span > 0 else None
        topics[name] = {"type": info.type, "count": info.count,
                        "rate_hz": round(rate, 3) if rate else None}
    metadata = {name: {k: reader.metadata_value(name, k) for k in values}
                for name, values in reader.metadata().items()}
    return {
        "path": str(path),
        "topics": topics,
        "duration_s": round(duration, 6),
        "start_ns": time_range[0] if time_range else None,
        "metadata": metadata,
        "attachments": [a.name for a in reader.attachments()],
        "complete": not reader.recovered,
        "damaged": reader.damaged,
        "damaged_chunks": reader.damaged_chunks,
        "recovery_note": reader.recovery_note,
        "checked": checked,
    }


def format_summary(summary: dict[str, Any]) -> str:
    """Human-readable lines for one summary."""
    state = ""
    if summary.get("damaged"):
        state = ", DAMAGED: read in part"
    elif not summary["complete"]:
        state = ", NOT FINISHED: recovered"
    elif summary.get("checked"):
        state = ", every chunk checked"
    lines = [f"{summary['path']}  ({summary['duration_s']:.2f} s{state})"]
    topics = summary["topics"]
    name_width = max([28, *(len(name) for name in topics)])  # columns fit the longest
    type_width = max([38, *(len(topic["type"]) for topic in topics.values())])
    for name, topic in topics.items():
        rate = f"{topic['rate_hz']:.1f} Hz" if topic["rate_hz"] else "-"
        lines.append(f"  {name:<{name_width}} {topic['type']:<{type_width}} "
                     f"{topic['count']:>7}  {rate}")
    demo = summary["metadata"].get("demonstration")
    if demo:
        keys = ("dataset", "task", "split", "repetition")
        lines.append("  " + "  ".join(f"{k}={demo[k]}" for k in keys if k in demo))
    return "\n".join(lines)
