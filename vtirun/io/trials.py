"""The trial table of an optimisation, kept in its study file next to the cases.

An optimisation file is a study file (:mod:`vtirun.io.study`: every evaluated design on
every operating case is a case there, so ``vtirun table``, ``plot``, ``report`` and
``compare`` read it) with one more group::

    /trials/number       (n,) trial number, in the order the trials were told
    /trials/state        (n,) "complete" or "failed"
    /trials/error        (n,) text, empty for complete trials
    /trials/cases        (n,) the trial's case ids, one per operating case, space-separated
    /trials/feasible     (n,) 1 when every constraint holds, else 0
    /trials/sample/<v>   (n,) the value the sampler gave (a magnitude in the range's unit, or
                         the index of a choice)
    /trials/params/<v>   (n,) the value as substituted, as text; /trials/values/<v> in SI
    /trials/objectives/<o>, /trials/constraints/<c>   (n,) SI (attribute unit)

A trial is committed in place under the same rollback journal as a case, after its
cases: a kill between the two loses the trial row only, and its cases are found again
by id when the trial is asked for again. The final rewrite of the study (rows sorted)
writes the trials into the new file before it is renamed (``study.commit(extra=)``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from vtirun.io import journal, study
from vtirun.io.hdf5 import RunFileError, open_file

_TEXT = h5py.string_dtype()
_CHUNK = 64
_LIBVER = ("v110", "v110")
_COLUMNS = ("number", "state", "error", "cases", "feasible")
_GROUPS = ("sample", "params", "values", "objectives", "constraints")


@dataclass(frozen=True)
class TrialRow:
    """One told trial (see the module's layout); ``units`` of objectives and constraints."""

    number: int
    state: str
    error: str
    cases: list[str]
    feasible: bool
    sample: dict[str, float]
    params: dict[str, str]
    values: dict[str, float]
    objectives: dict[str, float]
    constraints: dict[str, float]
    units: dict[str, str] = field(default_factory=dict)


def _texts(ds) -> list[str]:
    return [v.decode() if isinstance(v, bytes) else str(v) for v in ds[()]]


def _name(label: str) -> str:
    return label.replace("/", "|")


def _cells(r: TrialRow) -> dict[str, tuple[str, object]]:
    """Column path -> (the label it shows, the row's value)."""
    out: dict[str, tuple[str, object]] = {
        "number": ("number", r.number), "state": ("state", r.state), "error": ("error", r.error),
        "cases": ("cases", " ".join(r.cases)), "feasible": ("feasible", int(r.feasible))}
    for g in _GROUPS:
        for label, v in getattr(r, g).items():
            out[f"{g}/{_name(label)}"] = (label, v)
    return out


def _create(f: h5py.File, first: TrialRow) -> h5py.Group:
    """The /trials group with empty extendible columns for the fields of ``first``."""
    g = f.create_group("trials")
    for path, (label, value) in _cells(first).items():
        kind = _TEXT if isinstance(value, str) else np.int64 if path in ("number", "feasible") else float
        ds = g.create_dataset(path, shape=(0,), maxshape=(None,), chunks=(_CHUNK,), dtype=kind)
        ds.attrs["label"] = label
        group = path.split("/")[0]
        # every dataset has a unit (as in run files); a sample is in its range's own unit
        ds.attrs["unit"] = first.units.get(label, "") if group in ("objectives", "constraints") else \
            "SI" if group == "values" else ""
    return g


def _append(f: h5py.File, r: TrialRow) -> None:
    g = f["trials"] if "trials" in f else _create(f, r)
    n = g["number"].shape[0]
    for path, (_, value) in _cells(r).items():
        ds = g[path]
        ds.resize((n + 1,))
        ds[n] = value


def write_all(f: h5py.File, rows: list[TrialRow]) -> None:
    """The /trials group of ``rows`` in an open new file (for the final rewrite)."""
    for r in rows:
        _append(f, r)


def _row(g: h5py.Group, n: int, columns: dict) -> TrialRow:
    def group(name: str) -> dict:
        return {str(ds.attrs.get("label", k)): columns[f"{name}/{k}"][n] for k, ds in g[name].items()} \
            if name in g else {}

    units = {str(ds.attrs.get("label", k)): str(ds.attrs.get("unit", "")) for name in ("objectives", "constraints")
             if name in g for k, ds in g[name].items()}
    return TrialRow(int(columns["number"][n]), columns["state"][n], columns["error"][n],
                    columns["cases"][n].split(), bool(columns["feasible"][n]), group("sample"), group("params"),
                    group("values"), group("objectives"), group("constraints"), units)


def read_trials(path: str | os.PathLike, command: str | None = None) -> list[TrialRow]:
    """The trial table of an optimisation file ([] when it has none yet); RunFileError when
    the file is no study or its table is damaged."""
    with open_file(path, study.FORMAT, command) as f:
        if "trials" not in f:
            return []
        g = f["trials"]
        try:
            columns: dict[str, list] = {}
            for name in _COLUMNS:
                ds = g[name]
                columns[name] = _texts(ds) if ds.dtype.kind == "O" else list(ds[()])
            for name in _GROUPS:
                for k, ds in (g[name].items() if name in g else []):
                    columns[f"{name}/{k}"] = _texts(ds) if ds.dtype.kind == "O" else list(ds[()])
            n = len(columns["number"])
            if any(len(v) != n for v in columns.values()):
                raise KeyError("columns of unequal length")
            return [_row(g, i, columns) for i in range(n)]
        except (KeyError, TypeError, ValueError) as exc:
            raise RunFileError(f"{path}: the trial table (/trials) is damaged ({exc}); write to a new file") from None


def is_optimisation(path: str | os.PathLike, command: str | None = None) -> bool:
    with open_file(path, study.FORMAT, command) as f:
        return "trials" in f


class TrialStore:
    """Commits an optimisation's cases (a :class:`vtirun.io.study.Appender`) and its trials,
    each in place; :meth:`finish` rewrites the file once, rows sorted, trials kept."""

    def __init__(self, path: str | os.PathLike, name: str, study_yaml: str, labels: list[str]):
        self.path = Path(path)
        self.name, self.text, self.labels = name, study_yaml, list(labels)
        self.cases = study.Appender(self.path, name, study_yaml, labels)  # another study's trials are dropped
        self.rows = read_trials(self.path)

    def done(self) -> set[str]:
        return study.read_cases(self.path).done()

    def add_case(self, r: study.CaseRecord) -> None:
        self.cases.add(r)

    def add_trial(self, r: TrialRow) -> None:
        try:
            with journal.editing(self.path) as obj, h5py.File(obj, "r+", libver=_LIBVER) as f:
                _append(f, r)
            self.rows.append(r)
        except journal.Busy:  # another program keeps the file open: a rewrite instead
            self.rows.append(r)
            self.finish()

    def finish(self) -> None:
        study.commit(self.path, self.name, self.text, self.labels, extra=lambda f: write_all(f, self.rows))
        self.cases = study.Appender(self.path, self.name, self.text, self.labels)


def results_folder(folder: str | os.PathLike) -> Path:
    """The folder for an optimisation's best designs and plots, created if need be, with an
    earlier run's Pareto-front scenarios removed (a new front replaces the old, not mixed in)."""
    folder = Path(folder)
    folder.mkdir(exist_ok=True)
    for old in folder.glob("pareto_*_trial_*.yaml"):
        old.unlink()
    return folder


__all__ = ["RunFileError", "TrialRow", "TrialStore", "is_optimisation", "read_trials", "results_folder"]
