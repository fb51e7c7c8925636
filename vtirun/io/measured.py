"""Reading measured data for calibration: CSV files with a header row."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtirun.config.errors import Problem, ScenarioError, excerpt
from vtirun.io.text import InputFileError, read_input

SIDES = ("cess", "6ft")


@dataclass(frozen=True)
class PerEnd:
    """Values per sleeper end: sleeper (n,), side (n,) 0 cess / 1 6ft, value (n,) in SI."""

    sleeper: np.ndarray
    side: np.ndarray
    value: np.ndarray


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

    try:
        with io.StringIO(read_input(path, "measured CSV file"), newline="") as fh:
            numbered = [(n, line) for n, line in enumerate(fh, start=1) if line.strip() and not line.startswith("#")]
    except InputFileError as exc:
        reason = f"{exc.reason} ({exc.detail})" if exc.detail else exc.reason
        raise ScenarioError([Problem(path, (), exc.line, reason)]) from None
    # lines starting with '#' are comments (e.g. the note that a file is synthetic)
    try:
        reader = csv.DictReader(line for _, line in numbered)
        rows = [(numbered[i + 1][0], row) for i, row in enumerate(reader)]
        header = reader.fieldnames or []
    except csv.Error as exc:
        raise ScenarioError([Problem(path, (), None, f"not a CSV file ({str(exc)[:80]})")]) from None
    header_line = numbered[0][0] if numbered else 1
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
