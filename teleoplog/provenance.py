"""How an output was made: tool version, inputs with their hashes, configuration, seed.

Stored in every output's ``provenance`` metadata record. Deliberately free of wall-clock
times and host names, so that the same inputs and seed give byte-identical files.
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


def provenance(
    command: str,
    config: Mapping[str, Any] | None = None,
    inputs: Iterable[Path] = (),
    seed: int | None = None,
) -> dict[str, Any]:
    """The provenance record of an output."""
    return {
        "tool": "teleoplog",
        "version": __version__,
        "command": command,
        "config": dict(config or {}),
        "inputs": [{"path": str(p), "sha256": file_sha256(Path(p))} for p in inputs],
        "seed": seed,
    }
