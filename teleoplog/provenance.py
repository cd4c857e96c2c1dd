"""How an output was made: tool version, inputs with their hashes, configuration, seed.

Stored in every output's ``provenance`` metadata record. Deliberately free of wall-clock
times, host names and the machine's folders, so that the same inputs and seed give
byte-identical files wherever they are run: an input is named by its file name and
SHA-256, and by its path only when given relative (as the command was typed).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from teleoplog import __version__

PROVENANCE = "provenance"


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


class Provenance(dict):
    """A provenance record, a dict as stored, that also remembers where its inputs are on
    this machine (``input_paths``, never stored) for the writer's check that an output
    does not replace one of them."""

    def __init__(self, record: Mapping[str, Any], input_paths: Iterable[Path] = ()) -> None:
        super().__init__(record)
        self.input_paths = tuple(Path(p) for p in input_paths)


def input_record(path: Path | str) -> dict[str, str]:
    """How an input is named in a provenance record: file name, path if relative, hash."""
    path = Path(path)
    named = {"name": path.name}
    if not path.is_absolute():
        named["path"] = path.as_posix()
    return named | {"sha256": file_sha256(path)}


def provenance(
    command: str,
    config: Mapping[str, Any] | None = None,
    inputs: Iterable[Path] = (),
    seed: int | None = None,
) -> Provenance:
    """The provenance record of an output."""
    inputs = [Path(p) for p in inputs]
    return Provenance({
        "tool": "teleoplog",
        "version": __version__,
        "command": command,
        "config": dict(config or {}),
        "inputs": [input_record(p) for p in inputs],
        "seed": seed,
    }, inputs)
