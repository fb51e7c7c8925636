"""Cross-case tables of a study: one row per case, or pivoted by swept parameters."""

from __future__ import annotations

import numpy as np

from vtirun.post.table import Table
from vtirun.result import RunSummary


def _loaded_max(s: RunSummary, key: str) -> float:
    """Largest value of a sleeper-end envelope over the loaded span (NaN if it is empty)."""
    v = s.envelopes[key][s.loaded_ends()]
    return float(v.max()) if v.size else np.nan


#: per-case metric -> (function of a RunSummary, display unit, display scale); the
#: sleeper maxima are those of the ends every wheelset passed fully
METRICS = {
    "P1": (lambda s: np.nanmax(s.p1, initial=np.nan) if s.p1.size else np.nan, "kN", 1e-3),
    "P2": (lambda s: np.nanmax(s.p2, initial=np.nan) if s.p2.size else np.nan, "kN", 1e-3),
    "max_force": (lambda s: s.max_raw.max(), "kN", 1e-3),
    "max_ballast_force": (lambda s: _loaded_max(s, "max_ballast_force"), "kN", 1e-3),
    "max_displacement": (lambda s: _loaded_max(s, "max_displacement"), "mm", 1e3),
    "max_ballast_energy": (lambda s: _loaded_max(s, "max_ballast_energy"), "J", 1.0),
}


def ok_cases(ids: list[str], status: list[str], params: dict[str, list[str]]) -> tuple[list[str], dict]:
    """Ids of the finished cases, sorted by their parameters, and each id's row."""
    pos = {i: n for n, i in enumerate(ids)}
    ok = [i for i, s in zip(ids, status) if s == "ok"]
    ok.sort(key=lambda i: tuple(_sort_key(params[p][pos[i]]) for p in params))
    return ok, pos


def case_table(title: str, ok: list[str], pos: dict, params: dict[str, list[str]], values: dict[str, np.ndarray],
               units: dict, scale: dict, by: list[str] | None, reduce=np.nanmax, how: str = "maximum") -> Table:
    """One row per case (ok order), or with ``by`` one row per distinct combination of
    those parameters, each value ``reduce``d over the row's cases."""
    if not by:
        cols = {"case": np.array(ok, dtype=object)}
        cols.update({p: np.array([params[p][pos[i]] for i in ok], dtype=object) for p in params})
        return Table(title, {**cols, **values}, units, scale)
    groups: dict[tuple, list[int]] = {}
    for n, i in enumerate(ok):
        groups.setdefault(tuple(params[p][pos[i]] for p in by), []).append(n)
    order = sorted(groups, key=lambda k: tuple(_sort_key(v) for v in k))
    cols = {p: np.array([k[j] for k in order], dtype=object) for j, p in enumerate(by)}
    cols["cases"] = np.array([len(groups[k]) for k in order])
    for m, v in values.items():
        sel = [np.asarray(v, float)[groups[k]] for k in order]
        cols[m] = np.array([np.nan if np.all(np.isnan(x)) else float(reduce(x)) for x in sel])
    return Table(f"{title} by {', '.join(by)} ({how} over the cases of each row)", cols, units, scale)


def forces_table(ids: list[str], status: list[str], params: dict[str, list[str]],
                 summaries: dict[str, RunSummary], by: list[str] | None = None) -> Table:
    """Per-case peak forces and sleeper maxima; with ``by``, one row per distinct
    combination of those parameters holding the maximum over its cases."""
    ok, pos = ok_cases(ids, status, params)
    values = {m: np.array([f(summaries[i]) for i in ok], float) for m, (f, _, _) in METRICS.items()}
    units = {m: u for m, (_, u, _) in METRICS.items()}
    scale = {m: k for m, (_, _, k) in METRICS.items()}
    title = f"Peak forces per case ({len(ok)} cases)" if not by else "Peak forces"
    return case_table(f"{title}; sleeper maxima over each case's loaded span", ok, pos, params,
                      values, units, scale, by)


def _sort_key(text: str):
    """Sort '20 m/s' < '100 m/s' by number first."""
    head = text.split()[0] if text else ""
    try:
        return (0, float(head), text)
    except ValueError:
        return (1, 0.0, text)
