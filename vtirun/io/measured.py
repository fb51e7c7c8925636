"""Measured data in CSV files with a header row: the one CSV reader of vtirun
(:func:`read_rows`, :func:`numeric_columns`), used for irregularity profiles,
calibration displacements and rates, and track recordings."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtirun.errors import Problem, ScenarioError
from vtirun.io.text import InputFileError, read_input
from vtirun.units import excerpt

SIDES = ("cess", "6ft")


@dataclass(frozen=True)
class PerEnd:
    """Values per sleeper end: sleeper (n,), side (n,) 0 cess / 1 6ft, value (n,) in SI."""

    sleeper: np.ndarray
    side: np.ndarray
    value: np.ndarray


@dataclass(frozen=True)
class Rows:
    """A CSV file's header (column names), the header's line and its (line, row) pairs."""

    header: list[str]
    header_line: int
    rows: list[tuple[int, dict]]


def read_rows(path: str | Path, what: str, limit_mb: float | None = None) -> Rows:
    """The header and the (line, row) pairs of a CSV file with a header row; blank
    lines and lines starting with ``#`` (comments, e.g. that a file is synthetic) are
    skipped. ``what`` names the file in messages (e.g. "measured CSV file"); the file
    is read through :func:`vtirun.io.text.read_input` (size limit ``file_mb`` or
    ``limit_mb`` [MB]). ScenarioError naming the file (and line) otherwise."""
    path = str(path)
    try:
        with io.StringIO(read_input(path, what, limit_mb=limit_mb), newline="") as fh:
            numbered = [(n, line) for n, line in enumerate(fh, start=1) if line.strip() and not line.startswith("#")]
    except InputFileError as exc:
        reason = f"{exc.reason} ({exc.detail})" if exc.detail else exc.reason
        raise ScenarioError([Problem(path, (), exc.line, f"cannot read {what}: {reason}")]) from None
    try:
        reader = csv.DictReader(line for _, line in numbered)
        rows = [(numbered[i + 1][0], row) for i, row in enumerate(reader)]
        header = list(reader.fieldnames or [])
    except csv.Error as exc:
        raise ScenarioError([Problem(path, (), None, f"not a CSV file ({str(exc)[:80]})")]) from None
    return Rows(header, numbered[0][0] if numbered else 1, rows)


def numeric_columns(path: str | Path, table: Rows, names: list[str]) -> dict[str, np.ndarray]:
    """The named columns as float arrays (n_rows,), every value a finite number;
    ScenarioError with the file and the first bad line (or the header) otherwise."""
    path = str(path)
    missing = [c for c in names if c not in table.header]
    if missing:
        raise ScenarioError([Problem(path, (), table.header_line, f"the header needs the columns {', '.join(names)} "
                                                  f"(no column {', '.join(excerpt(m) for m in missing)})")])
    out = {c: np.empty(len(table.rows)) for c in names}
    for i, (line, row) in enumerate(table.rows):
        for c in names:
            try:
                out[c][i] = value = float(row[c])
            except (TypeError, ValueError):
                raise ScenarioError([Problem(path, (), line, f"{c} {excerpt(row[c])} is not a number")]) from None
            if not math.isfinite(value):  # a NaN would reach the step loop and read as a diverged run
                raise ScenarioError([Problem(path, (), line, f"the {c} value is not a finite number")])
    return out


def read_recording(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A top-level recording: columns x [m], cess and 6ft (n,) in the file's unit;
    x increasing strictly over at least two rows. ScenarioError otherwise."""
    table = read_rows(path, "recording CSV file")
    c = numeric_columns(path, table, ["x", "cess", "6ft"])
    if len(table.rows) < 2 or np.any(np.diff(c["x"]) <= 0):
        raise ScenarioError([Problem(str(path), (), None, "x must increase strictly over at least two rows")])
    return c["x"], c["cess"], c["6ft"]


def read_per_end(path: str | Path, column: str, scale: float, n_sleepers: int,
                 allow_zero: bool = True, allow_negative: bool = False) -> PerEnd:
    """Rows ``sleeper,side,<column>``; ``scale`` converts the column to SI.

    Every problem (unknown sleeper, missing or unknown side, a value that is not a
    number or is negative, a duplicate sleeper end) is reported with the file and
    line as a ScenarioError.
    """
    path = str(path)
    problems: list[Problem] = []

    def bad(line, message):
        problems.append(Problem(path, ("measured",), line, message))

    table = read_rows(path, "measured CSV file")
    header, rows = table.header, table.rows
    header_line = table.header_line
    missing = [c for c in ("sleeper", "side", column) if c not in header]
    if missing:
        raise ScenarioError([Problem(path, (), header_line, f"the header needs the columns sleeper, side, {column} "
                                                  f"(missing: {', '.join(missing)})")])
    seen: dict[tuple[int, int], int] = {}
    out = []
    for line, row in rows:
        try:
            sleeper = int(row["sleeper"])
        except (TypeError, ValueError):
            bad(line, f"sleeper {excerpt(row['sleeper'])} is not a whole number")
            continue
        if not 0 <= sleeper < n_sleepers:
            bad(line, f"sleeper {sleeper} is not one of the scenario's sleepers 0 to {n_sleepers - 1}")
            continue
        side_text = (row["side"] or "").strip().lower()
        if side_text not in SIDES:
            bad(line, f"side {excerpt(row['side'])} is missing or unknown (cess or 6ft)")
            continue
        side = SIDES.index(side_text)
        try:
            value = float(row[column])
        except (TypeError, ValueError):
            bad(line, f"{column} {excerpt(row[column])} is not a number")
            continue
        if not math.isfinite(value) or (value < 0 and not allow_negative) or (value == 0 and not allow_zero):
            bad(line, f"{column} {value!r} must be a positive number" if not allow_negative
                else f"{column} {value!r} must be a finite number")
            continue
        if (sleeper, side) in seen:
            bad(line, f"sleeper {sleeper} {side_text} is already given on line {seen[(sleeper, side)]}")
            continue
        seen[(sleeper, side)] = line
        out.append((sleeper, side, value * scale))
    if not out and not problems:
        bad(None, "no data rows")
    if problems:
        raise ScenarioError(problems)
    a = np.array(out, float)
    return PerEnd(a[:, 0].astype(np.int64), a[:, 1].astype(np.int64), a[:, 2])
