"""The HDF5 study file of a sweep: one cases table and one group per case.

Layout (datasets carry a ``unit`` attribute as in run files)::

    /                    attrs: format=vtirun-study/1, vtirun_version, name, updated_utc
    /sweep               the sweep YAML text
    /cases/id            (n,) case ids: sorted when a sweep completes, in the order they
                         finished while it runs; every /cases column chunked, extendible
    /cases/status        (n,) "ok" or "failed"
    /cases/run_time      (n,) s
    /cases/error, /cases/traceback   (n,) text, empty for ok cases
    /cases/params/<axis> (n,) the value substituted, as text ("120 kN/mm")
    /cases/values/<axis> (n,) the same in SI units (NaN where not a number)
    /case/<id>/          attrs name, six_foot_side, filter_cutoff; scenario (YAML);
                         sleepers/, summary/ as in a run file; histories/ when asked;
                         traffic/ (a traffic mix's other vehicle types) as in a run file

Each finished case is committed in place (:class:`Appender`): its row is appended to
the /cases columns (chunked, extendible) and its group written, under a rollback journal
(:mod:`vtirun.io.journal`), so that a commit costs the same at the 10,000th case as at the
first and an edit interrupted by a kill is undone (readers see the file as last committed
meanwhile). The whole file is rewritten (:func:`commit`: a new file renamed over the old
one) when a sweep completes (it drops the cases no longer in the sweep and sorts the rows
by id, so that the same cases give the same file whatever order they finished in), and
when one starts on a file of another sweep or of the earlier layout (contiguous columns,
which reads the same).
The readers check what they use (the cases table, each finished case's summary;
:func:`check_cases`, :func:`vtirun.io.hdf5.check_summary`) and raise
:class:`vtirun.io.hdf5.RunFileError` for a file that is not a complete study.
"""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from vtirun import __version__
from vtirun.io import journal
from vtirun.io.files import write_atomically
from vtirun.io.hdf5 import (
    STUDY_FORMAT,
    Layout,
    RunFileError,
    open_file,
    read_summary,
    study_case,
    traffic_of,
    write_summary,
    write_traffic,
)
from vtirun.result import RunSummary, TrafficRuns

FORMAT = STUDY_FORMAT
_TEXT = h5py.string_dtype()
#: rows per chunk of a /cases column: what an in-place commit rewrites of each column
_CHUNK = 64
#: file format bounds: groups keep their links in a B-tree and extendible datasets index
#: their chunks in an extensible array (the earliest format rewrites a group's whole name
#: heap per new case); readable by HDF5 1.10 and later
_LIBVER = ("v110", "v110")


@dataclass(frozen=True)
class CaseRecord:
    """One finished case: status "ok" (with a summary) or "failed" (with the error)."""

    id: str
    status: str
    run_time: float
    params: dict[str, str]
    values: dict[str, float]
    scenario_yaml: str = ""
    summary: RunSummary | None = None
    histories: dict[str, tuple[np.ndarray, str]] | None = None  # name: (values, unit)
    error: str = ""
    traceback: str = ""
    traffic: TrafficRuns | None = None  # the other vehicle types of a traffic mix


def _open(path, command: str | None = None):
    """``with _open(path) as f``: the open study file (RunFileError if it is not one)."""
    return open_file(path, FORMAT, command)


def _texts(ds) -> list[str]:
    return [v.decode() if isinstance(v, bytes) else str(v) for v in ds[()]]


@dataclass(frozen=True)
class CasesTable:
    """The /cases table: ids, status, run times, and the parameter columns."""

    ids: list[str]
    status: list[str]
    run_time: np.ndarray
    error: list[str]
    params: dict[str, list[str]]
    values: dict[str, np.ndarray]

    def done(self) -> set[str]:
        return {i for i, s in zip(self.ids, self.status) if s == "ok"}


def read_cases(path, command: str | None = None) -> CasesTable:
    """The /cases table of a study file (RunFileError if it is not a complete one)."""
    with _open(path, command) as f:
        return _cases(f)


def check_cases(f: h5py.File) -> Layout:
    """Check the /cases table of an open study file: every column one row per case."""
    c = Layout(f, "study")
    for name in ("id", "status", "error", "traceback"):
        c.dataset(f"cases/{name}", ("n_c",), "text")
    c.dataset("cases/run_time", ("n_c",))
    c.members("cases/params", ("n_c",), "text")
    c.members("cases/values", ("n_c",))
    ids, status = _texts(f["cases/id"]), _texts(f["cases/status"])
    if len(set(ids)) != len(ids):
        c.fail(f"cases/id repeats case {next(i for i in ids if ids.count(i) > 1)[:40]!r}")
    if not set(status) <= {"ok", "failed"}:
        c.fail(f"cases/status holds {next(s for s in status if s not in ('ok', 'failed'))[:40]!r}, "
               "expected ok or failed")
    return c


def _cases(f: h5py.File) -> CasesTable:
    check_cases(f)
    c = f["cases"]
    return CasesTable(
        ids=_texts(c["id"]), status=_texts(c["status"]), run_time=c["run_time"][()], error=_texts(c["error"]),
        params={str(v.attrs.get("label", k)): _texts(v) for k, v in c["params"].items()},
        values={str(v.attrs.get("label", k)): v[()] for k, v in c["values"].items()})


def read_case(path, case_id: str, command: str | None = None) -> RunSummary:
    """The summary of one finished case (RunFileError naming the cases if there is none of that id)."""
    with _open(path, command) as f:
        return read_summary(study_case(f, case_id))


def read_all(path, command: str | None = None) -> tuple[CasesTable, dict[str, RunSummary]]:
    """The cases table and the summary of every ok case."""
    with _open(path, command) as f:
        table = _cases(f)
        groups = Layout(f, "study").group("case")
        for i in sorted(table.done()):
            if not isinstance(groups.get(i), h5py.Group):
                raise RunFileError(f"{path}: not a complete vtirun study file (damaged, or written by another "
                                   f"program): case {i} is ok in cases/status but has no group case/{i}")
        done = table.done()
        return table, {i: read_summary(groups[i]) for i in table.ids if i in done}  # in the table's order


def read_traffic(path, ids, command: str | None = None) -> dict[str, TrafficRuns | None]:
    """The traffic-mix runs of the cases ``ids`` (None for a case without a mix)."""
    with _open(path, command) as f:
        return {i: traffic_of(study_case(f, i)) for i in ids}


def _name(label: str) -> str:
    return label.replace("/", "|")  # HDF5 names cannot hold "/"; the label attribute keeps it


def _column(group: h5py.Group, name: str, data, **kw) -> h5py.Dataset:
    """A /cases column that an in-place commit can extend by one row."""
    return group.create_dataset(name, data=data, maxshape=(None,), chunks=(_CHUNK,), **kw)


def _write_table(f: h5py.File, rows: list[dict], labels: list[str]):
    c = f.create_group("cases")
    for name in ("id", "status", "error", "traceback"):
        _column(c, name, [r[name] for r in rows], dtype=_TEXT)
    _column(c, "run_time", np.array([r["run_time"] for r in rows], float)).attrs["unit"] = "s"
    gp, gv = c.create_group("params"), c.create_group("values")
    for label in labels:
        _column(gp, _name(label), [r["params"].get(label, "") for r in rows], dtype=_TEXT).attrs["label"] = label
        ds = _column(gv, _name(label), np.array([r["values"].get(label, np.nan) for r in rows], float))
        ds.attrs.update({"unit": "SI", "label": label})


def _write_case(cases: h5py.Group, r: CaseRecord):
    """The group case/<id> of an ok case (a failed one has none)."""
    if r.summary is None:
        return
    g = cases.create_group(r.id)
    g.create_dataset("scenario", data=r.scenario_yaml, dtype=_TEXT)
    write_summary(g, r.summary)
    if r.traffic is not None:
        write_traffic(g, r.traffic)
    if r.histories:
        h = g.create_group("histories")
        for k, (arr, unit) in r.histories.items():
            ds = h.create_dataset(k, data=arr, compression="gzip")
            ds.attrs["unit"] = unit


def _row(r: CaseRecord) -> dict:
    return {"id": r.id, "status": r.status, "run_time": r.run_time, "error": r.error,
            "traceback": r.traceback, "params": r.params, "values": r.values}


def _old_rows(f: h5py.File) -> list[dict]:
    c = f["cases"]
    t = _cases(f)
    tb = _texts(c["traceback"])
    return [{"id": i, "status": s, "run_time": float(rt), "error": e, "traceback": tr,
             "params": {k: v[n] for k, v in t.params.items()},
             "values": {k: float(v[n]) for k, v in t.values.items()}}
            for n, (i, s, rt, e, tr) in enumerate(zip(t.ids, t.status, t.run_time, t.error, tb))]


def _stamp(f: h5py.File):
    f.attrs["updated_utc"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def commit(path: str | os.PathLike, name: str, sweep_yaml: str, labels: list[str],
           add: Sequence[CaseRecord] = (), keep: set[str] | None = None,
           extra: Callable[[h5py.File], None] | None = None) -> Path:
    """Rewrite the whole study with the cases ``add`` committed (replacing same ids),
    its rows sorted by id; ``keep`` (ids) drops every other old case, e.g. those no
    longer in the sweep. A new file renamed over the old one: O(size of the study).
    ``extra(f)`` writes groups of its own into the new file before the rename (an
    optimisation's trial table), so that they are replaced in the same step."""
    path = Path(path)
    new_ids = {r.id for r in add}

    def fill(f: h5py.File):
        f.attrs.update({"format": FORMAT, "vtirun_version": __version__, "name": name})
        _stamp(f)
        f.create_dataset("sweep", data=sweep_yaml, dtype=_TEXT)
        rows = []
        cases = f.create_group("case")
        if path.exists():
            with open_file(path, FORMAT, writes_elsewhere=True) as old:  # copies cases into the new file
                for row in _old_rows(old):
                    if row["id"] in new_ids or (keep is not None and row["id"] not in keep):
                        continue
                    rows.append(row)
                    if row["id"] in old["case"]:
                        old.copy(old["case"][row["id"]], cases, name=row["id"])
        for r in add:
            rows.append(_row(r))
            _write_case(cases, r)
        rows.sort(key=lambda r: r["id"])  # the same cases give the same file, whatever order they finished in
        _write_table(f, rows, labels)
        if extra is not None:
            extra(f)

    def write(tmp: str):
        with h5py.File(tmp, "w", libver=_LIBVER) as f:
            fill(f)

    write_atomically(path, write)
    journal.discard_stale(path)  # a killed in-place commit's journal belonged to the file just replaced
    return path


class Appender:
    """Commits finished cases to the study file ``path`` one at a time, each in place
    (see the module's docstring). It keeps the row of every case id in memory, so that a
    commit reads one entry of the file's table (to check that the row is still that
    case's: another writer may have moved it) rather than the whole table. A file of the
    earlier layout, of other columns than ``labels`` or of another sweep (``name``,
    ``sweep_yaml``) is first rewritten by :func:`commit` (and a new one created)."""

    def __init__(self, path: str | os.PathLike, name: str, sweep_yaml: str, labels: list[str]):
        self.path, self.name, self.sweep_yaml, self.labels = Path(path), name, sweep_yaml, list(labels)
        if not self.path.exists() or not self._current():
            commit(self.path, name, sweep_yaml, self.labels)
        self._reload()

    def _current(self) -> bool:
        """Whether the file is of this layout, sweep and columns (RunFileError if it is no study)."""
        with _open(self.path) as f:
            check_cases(f)
            c = f["cases"]
            columns = [c[k] for k in ("id", "status", "run_time", "error", "traceback")]
            columns += [g[k] for g in (c["params"], c["values"]) for k in g]
            labels = {str(v.attrs.get("label", k)) for k, v in c["params"].items()}
            sweep = f.get("sweep")
            text = sweep[()] if isinstance(sweep, h5py.Dataset) and sweep.shape == () else None
            return labels == set(self.labels) and all(d.maxshape == (None,) for d in columns) \
                and isinstance(f.get("case"), h5py.Group) and f.attrs.get("name") == self.name \
                and (text.decode() if isinstance(text, bytes) else text) == self.sweep_yaml

    def _reload(self):
        self._rows = {i: n for n, i in enumerate(read_cases(self.path).ids)}

    def add(self, r: CaseRecord) -> None:
        """Commit case ``r`` (replacing a case of the same id, e.g. a failed one run again)."""
        try:
            with journal.editing(self.path) as obj, h5py.File(obj, "r+", libver=_LIBVER) as f:
                self._put(f, r)
        except journal.Busy:  # another program keeps the file open: commit by a rewrite instead
            commit(self.path, self.name, self.sweep_yaml, self.labels, add=[r])
            self._reload()

    def _put(self, f: h5py.File, r: CaseRecord):
        c = f["cases"]
        k = self._rows.get(r.id)
        if k is not None and (k >= c["id"].shape[0] or _texts(c["id"][k:k + 1]) != [r.id]):
            self._rows = {i: n for n, i in enumerate(_texts(c["id"]))}  # another writer moved the rows
            k = self._rows.get(r.id)
        if k is None:
            k = c["id"].shape[0]  # the file's own count, not ours: right even after another writer's case
        row = _row(r)
        columns = {**{n: (c[n], row[n]) for n in ("id", "status", "run_time", "error", "traceback")},
                   **{f"p:{lb}": (c["params"][_name(lb)], r.params.get(lb, "")) for lb in self.labels},
                   **{f"v:{lb}": (c["values"][_name(lb)], r.values.get(lb, np.nan)) for lb in self.labels}}
        for ds, value in columns.values():
            if ds.shape[0] <= k:
                ds.resize((k + 1,))
            ds[k] = value
        if r.id in f["case"]:
            del f["case"][r.id]
        _write_case(f["case"], r)
        _stamp(f)
        self._rows[r.id] = k
