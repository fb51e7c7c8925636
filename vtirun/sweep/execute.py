"""Run the cases of a sweep in parallel (joblib, or dask through joblib's backend)
and commit each finished case to the study file as it arrives."""

from __future__ import annotations

import os
import time
import traceback
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pydantic
import yaml

from vtirun.config.errors import from_validation_error
from vtirun.config.schema import Scenario
from vtirun.config.yamlsource import YamlSource, load_yaml
from vtirun.errors import ScenarioError
from vtirun.io import progress_files, study
from vtirun.sweep import orphans
from vtirun.sweep.expand import Case, _get, expand, parse_path
from vtirun.sweep.spec import Sweep


@dataclass(frozen=True)
class LoadedSweep:
    sweep: Sweep
    source: YamlSource
    text: str
    base_data: dict
    base_dir: Path

    @property
    def labels(self) -> list[str]:
        return [a.label for a in self.sweep.axes] + [d.path for d in self.sweep.derived]


def load_sweep(path: str | os.PathLike) -> LoadedSweep:
    """Read and validate a sweep file and its base scenario; ScenarioError on bad input."""
    path = Path(path)
    source = load_yaml(path)
    try:
        sweep = Sweep.model_validate(source.data)
    except pydantic.ValidationError as exc:
        raise from_validation_error(exc, source, model=Sweep) from None
    base_data, base_dir = base_scenario(path, sweep.base, sweep.scenario)
    return LoadedSweep(sweep, source, path.read_text(), base_data, base_dir)


def base_scenario(path: Path, base: str | None, inline: dict | None) -> tuple[dict, Path]:
    """The base scenario's data and folder of a sweep or study file at ``path``: the file
    ``base`` (relative to ``path``'s folder), else the ``inline`` scenario."""
    if base is not None:
        base_path = (path.parent / base) if not Path(base).is_absolute() else Path(base)
        return load_yaml(base_path).data, base_path.parent
    assert inline is not None  # the schemas give base or scenario
    return inline, path.parent


def cases_of(ls: LoadedSweep) -> list[Case]:
    return expand(ls.sweep, ls.base_data, ls.source)


def _si_value(sc_si: dict, path: str) -> float:
    try:
        v = _get(sc_si, parse_path(path))
    except (KeyError, IndexError, TypeError):
        return np.nan
    if isinstance(v, dict) and v.get("value") is not None:  # a constant along the track
        v = v["value"]
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else np.nan


def run_case(case_id: str, data: dict, base_dir: str, histories: bool,
             parent_pid: int | None = None, steps_dir: str | None = None) -> study.CaseRecord:
    """Run one case in a worker; never raises for a failing case (the error is returned).
    With ``parent_pid`` (a worker on this machine) the worker exits when that process dies;
    with ``steps_dir`` it reports its steps there (vtirun.io.progress_files)."""
    from threadpoolctl import threadpool_limits

    if parent_pid is not None:
        orphans.exit_with(parent_pid)

    from vtirun.build import prepare
    from vtirun.runner import run

    t0 = time.perf_counter()
    text = yaml.safe_dump(data, sort_keys=False)
    try:
        with threadpool_limits(1):  # one BLAS thread per worker: the workers are the parallelism
            sc = Scenario.model_validate(data)
            prep = prepare(sc, None, Path(base_dir))
            result = run(sc, prep, text or None, None if steps_dir is None else progress_files.writer(steps_dir,
                                                                                                      case_id))
            traffic = _traffic_runs(sc, Path(base_dir))
    except Exception as exc:  # noqa: BLE001 - any failure of one case is recorded, the others go on
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return study.CaseRecord(case_id, "failed", time.perf_counter() - t0, {}, {},
                                error=f"{type(exc).__name__}: {msg}", traceback=traceback.format_exc())
    hist = None
    if histories:
        dec = max(1, sc.output.decimation)
        hist = {"time": (result.time[::dec], "s"), "contact_force": (result.contact_force[::dec], "N"),
                "sleeper_time": (result.time_hist, "s"),
                "end_displacement": (result.end_z, "m"), "ballast_force": (result.ballast_force, "N")}
    return study.CaseRecord(case_id, "ok", time.perf_counter() - t0, {}, {}, scenario_yaml=text,
                            summary=result.summary(), histories=hist, traffic=traffic)


def _traffic_runs(sc: Scenario, base_dir: Path):
    """A case's traffic mix: the runs of its other vehicle types, one after the other in
    this worker (the cases are the parallelism); None when no traffic item names a vehicle."""
    if sc.settlement is None or all(it.vehicle is None for it in sc.settlement.traffic):
        return None
    from vtirun.config.load import traffic_vehicles
    from vtirun.mix import prepared_types, vehicle_types
    from vtirun.result import TrafficRuns
    from vtirun.runner import run

    types = vehicle_types(sc, traffic_vehicles(sc, base_dir))
    runs = tuple(run(s, p).summary() for s, p in prepared_types(sc, types, base_dir))
    return TrafficRuns(types.names, types.of_item, runs)


@contextmanager
def _backend(backend: str, scheduler: str | None, jobs: int):
    from joblib import parallel_config

    if backend == "loky":
        with parallel_config(backend="loky", n_jobs=jobs, inner_max_num_threads=1):
            yield
        return
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        with parallel_config(backend="dask", n_jobs=-1):
            yield
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


@dataclass(frozen=True)
class SweepReport:
    total: int
    skipped: int
    ran: int
    failed: list[tuple[str, str]]


def run_sweep(ls: LoadedSweep, cases: list[Case], out: str | os.PathLike, jobs: int = 1, backend: str = "loky",
              scheduler: str | None = None,
              progress: Callable[[int, int], None] | None = None, steps_dir: str | None = None) -> SweepReport:
    """Run the cases not yet done in ``out`` and commit each as it finishes.

    Cases of ``out`` that are no longer in the sweep are dropped; failed ones are
    run again. Returns what happened; raises KeyboardInterrupt after committing
    what finished when interrupted. ``steps_dir``: a folder where the cases report
    their steps as they run (loky workers, on this machine), for a progress display.
    """
    from joblib import Parallel, delayed

    out = Path(out)
    ids = {c.id for c in cases}
    done = set()
    if out.exists():
        done = study.read_cases(out).done() & ids
    store = study.Appender(out, ls.sweep.name, ls.text, ls.labels)  # a rewrite only for another sweep
    todo = [c for c in cases if c.id not in done]
    meta = {c.id: c for c in cases}
    failed: list[tuple[str, str]] = []
    n = 0
    if progress:
        progress(len(done), len(cases))
    if todo:
        with _backend(backend, scheduler, jobs):
            runner = Parallel(return_as="generator_unordered")
            parent = os.getpid() if backend == "loky" else None  # dask workers may be on other machines
            for rec in runner(delayed(run_case)(c.id, c.data, str(ls.base_dir), ls.sweep.histories, parent,
                                                steps_dir if backend == "loky" else None) for c in todo):
                c = meta[rec.id]
                si = c.scenario.model_dump(mode="python")
                rec = study.CaseRecord(**{**rec.__dict__,
                                          "params": {k: str(v) for k, v in c.params.items()},
                                          "values": {k: _si_value(si, p) for k, p in _label_paths(ls).items()}})
                store.add(rec)  # in place: the cost of a commit does not grow with the study
                n += 1
                if rec.status != "ok":
                    failed.append((rec.id, rec.error))
                if progress:
                    progress(len(done) + n, len(cases))
    # only a complete run drops the cases no longer in the sweep (an interrupted one keeps
    # them) and sorts the rows: one rewrite of the file per sweep
    study.commit(out, ls.sweep.name, ls.text, ls.labels, keep=ids)
    return SweepReport(len(cases), len(done), n, failed)


def _label_paths(ls: LoadedSweep) -> dict[str, str]:
    return {**{a.label: a.path for a in ls.sweep.axes}, **{d.path: d.path for d in ls.sweep.derived}}


__all__ = ["LoadedSweep", "SweepReport", "ScenarioError", "cases_of", "load_sweep", "run_case", "run_sweep"]
