"""Decoded messages as plain data (JSON lines) and as readable text, for `teleoplog cat`.

A message (a rosbags dataclass, or a dict for JSON messages) becomes a dict of its
fields, in definition order. Number arrays become lists, byte arrays (``uint8[]``,
``byte[]``, ``char[]``) and ``bytes`` a base64 string, non-finite floats ``null``
(strict JSON). The text form is indented ``field: value`` lines, long arrays shortened.
"""

from __future__ import annotations

import base64
import dataclasses
import math
from typing import Any

import numpy as np

from teleoplog import strict_json

SHOWN_VALUES = 32
"""Values of an array shown in the text form before ``... (N values)``."""


def plain(value: Any) -> Any:
    """``value`` as JSON-ready data (dicts, lists, str, int, float, bool, None)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)
                if not f.name.startswith("__")}  # rosbags' __msgtype__
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        if value.dtype in (np.uint8, np.int8):
            return base64.b64encode(value.tobytes()).decode("ascii")
        return [plain(v) for v in value.tolist()]
    if isinstance(value, bytes | bytearray | memoryview):
        return base64.b64encode(bytes(value)).decode("ascii")
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def json_line(topic: str, log_time_ns: int, typename: str, msg: Any) -> str:
    """One message as one line of strict JSON: topic, log_time (ns), type, fields."""
    return strict_json.dumps({"topic": topic, "log_time": int(log_time_ns), "type": typename,
                              "fields": plain(msg)}, separators=(",", ":"))


def _scalar(value: Any) -> str:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, str):
        return repr(value)
    return str(value)


def _array(value: Any) -> str:
    if isinstance(value, np.ndarray) and value.dtype in (np.uint8, np.int8):
        return f"<{value.size} bytes>"
    if isinstance(value, bytes | bytearray | memoryview):
        return f"<{len(value)} bytes>"
    items = value.tolist() if isinstance(value, np.ndarray) else list(value)
    shown = ", ".join(_scalar(v) for v in items[:SHOWN_VALUES])
    more = f", ... ({len(items)} values)" if len(items) > SHOWN_VALUES else ""
    return f"[{shown}{more}]"


def _is_message(value: Any) -> bool:
    return isinstance(value, dict) or (dataclasses.is_dataclass(value)
                                       and not isinstance(value, type))


def _fields(value: Any) -> list[tuple[str, Any]]:
    if isinstance(value, dict):
        return [(str(k), v) for k, v in value.items()]
    return [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)
            if not f.name.startswith("__")]


def text_lines(msg: Any, indent: str = "  ") -> list[str]:
    """The fields of ``msg`` as indented ``name: value`` lines."""
    lines: list[str] = []
    for name, value in _fields(msg) if _is_message(msg) else [("value", msg)]:
        if _is_message(value):
            lines.append(f"{indent}{name}:")
            lines.extend(text_lines(value, indent + "  "))
        elif isinstance(value, list | tuple) and value and _is_message(value[0]):
            lines.append(f"{indent}{name}: ({len(value)})")
            for i, item in enumerate(value):
                lines.append(f"{indent}  - [{i}]")
                lines.extend(text_lines(item, indent + "    "))
        elif isinstance(value, np.ndarray | list | tuple | bytes | bytearray | memoryview):
            lines.append(f"{indent}{name}: {_array(value)}")
        else:
            lines.append(f"{indent}{name}: {_scalar(value)}")
    return lines


def text_block(topic: str, log_time_ns: int, start_ns: int, typename: str, msg: Any) -> str:
    """One message as readable text: a heading line (time from the log's start, topic,
    type, log time in ns), then its fields."""
    seconds = (log_time_ns - start_ns) / 1e9
    heading = f"{seconds:.6f} s  {topic}  {typename}  (log time {log_time_ns})"
    return "\n".join([heading, *text_lines(msg)])
