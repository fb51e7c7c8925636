"""Scenario -> vertical rail irregularity: dipped joints, crossing trajectories and
measured profiles (CSV, read through :mod:`vtirun.io.measured`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vtirun.build.checker import Checker
from vtirun.build.track import RAIL
from vtirun.config import schema
from vtirun.errors import ScenarioError
from vtirun.io.measured import numeric_columns, read_rows
from vtirun.model import excitation

#: the largest vertical rail irregularity a measured file may hold [m]: a crossing's
#: dip is a few mm, a severe track defect a few tens
MAX_IRREGULARITY = 0.05


def _read_measured(m: schema.Measured, base_dir: Path, path: tuple, check: Checker, file_mb: float | None = None):
    file = Path(m.file) if Path(m.file).is_absolute() else base_dir / m.file
    names = [m.x_column, *m.columns.values()]
    try:
        table = read_rows(file, "irregularity file", limit_mb=file_mb)
        values = numeric_columns(file, table, names)
    except ScenarioError as exc:
        p = exc.problems[0]
        key = "columns" if "the header needs" in p.message else "file"
        check.add(path + (key,), f"{file}{f':{p.line}' if p.line else ''}: {p.message}")
        return []
    x = values[m.x_column]
    cols = {rail: values[c] for rail, c in m.columns.items()}
    if x.size < 2 or np.any(np.diff(x) <= 0):
        check.add(path + ("file",), f"'{file}': x must increase strictly over at least two rows")
        return []
    for rail, z in cols.items():
        if np.max(np.abs(z)) * m.scale > MAX_IRREGULARITY:
            worst = float(np.max(np.abs(z)))
            check.add(path + ("scale",), f"'{file}': a {rail} rail value of {worst:g} times scale {m.scale:g} is "
                      f"{worst * m.scale * 1e3:.4g} mm, more than any rail irregularity "
                      f"({MAX_IRREGULARITY * 1e3:g} mm): is the file in mm (scale: 0.001)?")
            return []
    sign = 1.0 if m.positive == "down" else -1.0
    return [excitation.measured(RAIL[rail], x, sign * m.scale * z) for rail, z in cols.items()]


def build_irregularity(items, base_dir: Path, check: Checker, file_mb: float | None = None) -> excitation.Irregularity:
    comps = []
    for i, e in enumerate(items):
        path = ("excitation", i)
        if isinstance(e, schema.DippedJoint):
            make = excitation.vee_dip if e.shape == "vee" else excitation.cosine_dip
            comps.append(make(e.position, e.dip_angle, e.half_length, [RAIL[r] for r in e.rails]))
        elif isinstance(e, schema.CrossingTrajectory):
            comps.append(excitation.crossing_path(RAIL[e.rail], e.transfer, e.wing_angle, e.wing_length,
                                                  e.nose_length))
        elif isinstance(e, schema.Measured):
            comps += _read_measured(e, base_dir, path, check, file_mb)
    return excitation.Irregularity(tuple(comps))
