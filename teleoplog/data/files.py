"""Files named on a command line: each folder replaced by the matching files inside it."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from teleoplog.errors import TeleoplogError


def expand_files(
    sources: Iterable[Path | str],
    pattern: str,
    what: str,
    error: type[TeleoplogError] = TeleoplogError,
    recursive: bool = False,
    sort_key: Callable[[Path], object] | None = None,
) -> list[Path]:
    """Files as given, folders replaced by their ``pattern`` files (sorted, or by ``sort_key``).

    A missing path or a folder without any match raises ``error`` naming it.
    """
    files: list[Path] = []
    for raw in sources:
        source = Path(raw)
        if source.is_dir():
            matches = source.rglob(pattern) if recursive else source.glob(pattern)
            found = sorted((p for p in matches if p.is_file()), key=sort_key)
            if not found:
                raise error(f"no {what} in folder {source}")
            files.extend(found)
        elif source.exists():
            files.append(source)
        else:
            raise error(f"no such file or folder: {source}")
    return files


def find_logs(paths: Iterable[Path | str]) -> list[Path]:
    """MCAP files named directly or found (recursively, sorted) in the folders given."""
    return expand_files(paths, "*.mcap", ".mcap logs", recursive=True)
