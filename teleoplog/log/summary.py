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
    metadata = summary["metadata"]
    demo = metadata.get("demonstration")
    if demo:
        keys = ("dataset", "task", "split", "repetition")
        lines.append("  " + "  ".join(f"{k}={demo[k]}" for k in keys if k in demo))
    made_by = metadata.get("provenance")
    if isinstance(made_by, dict):
        lines.extend(_provenance_lines(made_by))
    replay = metadata.get("replay")
    if isinstance(replay, dict) and "ticks" in replay:
        modes = ", ".join(f"{m} {n}" for m, n in (replay.get("modes") or {}).items())
        lines.append(f"  replay: {replay['ticks']} ticks, task {replay.get('task')}"
                     + (f", modes: {modes}" if modes else ""))
    others = [name for name in metadata if name not in ("demonstration", "provenance")
              and not (name == "replay" and isinstance(replay, dict) and "ticks" in replay)]
    if others:
        lines.append(f"  other metadata: {', '.join(others)} (--json shows them)")
    return "\n".join(lines)


def _provenance_lines(record: dict[str, Any]) -> list[str]:
    """How the log was made: command, seed, inputs (name and hash prefix) and the
    configuration as ``key=value`` (nested keys dotted), wrapped at 100 columns."""
    seed = "" if record.get("seed") is None else f", seed {record['seed']}"
    lines = [f"  made by: {record.get('tool', '?')} {record.get('version', '?')} "
             f"{record.get('command', '?')}{seed}"]
    inputs = [f"{i.get('path') or i.get('name')} ({str(i.get('sha256', ''))[:12]})"
              for i in record.get("inputs") or [] if isinstance(i, dict)]
    if inputs:
        lines.append(f"  inputs: {', '.join(inputs)}")
    settings = [f"{key}={value}" for key, value in _flatten(record.get("config") or {})
                if value is not None]
    line = "  config:"
    for setting in settings:
        if len(line) + 1 + len(setting) > 100 and line.strip() != "config:":
            lines.append(line)
            line = "         "
        line += f" {setting}"
    if settings:
        lines.append(line)
    return lines


def _flatten(config: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``{"a": {"b": 1}}`` as ``[("a.b", 1)]``, keys in their order."""
    items: list[tuple[str, Any]] = []
    for key, value in config.items():
        if isinstance(value, dict):
            items.extend(_flatten(value, f"{prefix}{key}."))
        else:
            items.append((f"{prefix}{key}", value))
    return items
