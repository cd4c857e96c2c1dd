"""The settings of every fuzz test: a committed example database and a fixed seed.

Hypothesis keeps the examples that made a test fail (shrunk) in
``tests/hardening/hypothesis-db`` (committed): every later run, on any machine, replays
them first. CI reads it without writing (``CI`` set: a read-only view), so a CI run
tests exactly the committed examples and then the generated ones. The generated ones are
drawn from :data:`FUZZ_SEED`, as ``pytest --hypothesis-seed`` would draw them (a seed
given on the command line wins), so two runs of the same code test the same inputs; a
``@seed`` or ``derandomize`` would switch the database off.
"""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, core, settings
from hypothesis.database import DirectoryBasedExampleDatabase, ReadOnlyDatabase

DATABASE_DIR = Path(__file__).resolve().parent / "hypothesis-db"
FUZZ_SEED = 16
"""The seed of the generated examples (issue 16)."""


def fuzz_database() -> DirectoryBasedExampleDatabase | ReadOnlyDatabase:
    """The committed database: written locally (a new failure is kept), read-only in CI."""
    database = DirectoryBasedExampleDatabase(DATABASE_DIR)
    return ReadOnlyDatabase(database) if os.environ.get("CI") else database


if core.global_force_seed is None:  # what --hypothesis-seed sets; a given seed wins
    core.global_force_seed = FUZZ_SEED

FUZZ = settings(max_examples=200, deadline=None, database=fuzz_database(),
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
"""Each fuzz target: 200 examples, no deadline (CI machines are shared), the database."""
