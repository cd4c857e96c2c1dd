"""Numeric CSV files without a header, as the paper's dataset and Xsens exports use.

Reading checks what an importer needs before it writes anything: the file exists and
is not empty, every row has the expected number of columns, every cell is a finite
number. Any other file raises :class:`ImportFormatError` naming the file, the row and
the column. Writing uses ``%.17g``, which round-trips every float64 exactly.
"""

from __future__ import annotations

import io
import re
import warnings
from collections.abc import Collection
from pathlib import Path

import numpy as np

from teleoplog.errors import ImportFormatError
from teleoplog.files.atomic import write_atomically
from teleoplog.log.mcap_file import open_regular_file

FLOAT_FORMAT = "%.17g"
"""Seventeen significant digits: the text gives back the same float64."""


def _cells(line: str) -> list[str]:
    cells = line.split(",")
    if len(cells) > 1 and cells[-1].strip() == "":
        cells.pop()  # a trailing comma
    return cells


def _locate_problem(path: Path, lines: list[str], columns: Collection[int]) -> ImportFormatError:
    """The first row/cell that keeps ``lines`` from being a numeric table."""
    width = None
    for row, line in enumerate(lines, start=1):
        cells = _cells(line)
        if width is None:
            width = len(cells)
            if width not in columns:
                expected = " or ".join(str(c) for c in sorted(columns))
                return ImportFormatError(
                    f"{path}: row {row} has {width} columns, expected {expected}")
        elif len(cells) != width:
            return ImportFormatError(
                f"{path}: row {row} has {len(cells)} columns, the rows above have {width}")
        for column, cell in enumerate(cells, start=1):
            try:
                value = float(cell)
            except ValueError:
                return ImportFormatError(
                    f"{path}: row {row}, column {column}: {cell.strip()[:30]!r} is not a number")
            if not np.isfinite(value):
                return ImportFormatError(
                    f"{path}: row {row}, column {column}: {cell.strip()!r} is not a finite number")
    return ImportFormatError(f"{path}: cannot be read as a numeric CSV table")


def read_numeric_csv(path: Path, columns: int | Collection[int]) -> np.ndarray:
    """A header-less numeric CSV as a float64 array ``[rows, columns]``.

    ``columns`` is the expected number of columns (or the allowed numbers). Raises
    ImportFormatError for a missing or empty file, a wrong or ragged number of columns,
    and any cell that is not a finite number.
    """
    allowed = {columns} if isinstance(columns, int) else set(columns)
    path = Path(path)
    with open_regular_file(path, "a CSV file", ImportFormatError) as stream:  # FIFO: refused
        text = stream.read().decode("utf-8", errors="replace")
    if not text.strip():
        raise ImportFormatError(f"{path} is empty")
    table = _fast_table(text)
    if table is not None and table.shape[1] in allowed and np.isfinite(table).all():
        return table
    lines = [line for line in re.split(r"\r?\n", text) if line.strip()]
    try:  # the slow way also takes trailing commas
        table = np.array([[float(cell) for cell in _cells(line)] for line in lines],
                         dtype=np.float64)
    except ValueError:
        raise _locate_problem(path, lines, allowed) from None
    if table.ndim != 2 or table.shape[1] not in allowed or not np.isfinite(table).all():
        raise _locate_problem(path, lines, allowed)
    return table


def _fast_table(text: str) -> np.ndarray | None:
    """numpy's parser, or None when it refuses the text (then the slow way says why)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            table = np.loadtxt(io.StringIO(text), delimiter=",", ndmin=2, comments=None,
                               dtype=np.float64)
    except ValueError:
        return None
    return table if table.size else None


def write_numeric_csv(path: Path, table: np.ndarray) -> Path:
    """Write ``table[rows, columns]`` as a header-less CSV (exact float64 text)."""
    path = Path(path)
    array = np.asarray(table, dtype=np.float64)
    if array.ndim != 2:
        raise ValueError(f"a CSV table is 2-D, got shape {array.shape}")
    write_atomically(path, lambda stream: np.savetxt(stream, array, fmt=FLOAT_FORMAT,
                                                     delimiter=","))
    return path


def natural_number(path: Path, pattern: re.Pattern[str]) -> int | None:
    """The demonstration number in a file name matching ``pattern`` (group 'n'), or None."""
    match = pattern.fullmatch(path.name)
    return int(match.group("n")) if match else None
