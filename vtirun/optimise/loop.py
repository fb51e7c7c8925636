"""The optimisation loop: optuna's ask-and-tell, in batches run through the sweep executors.

Determinism. Trials are asked in batches of ``batch``: the designs of a batch are asked
in trial-number order, each from a sampler made for that ask with a seed derived from
(study seed, trial number), so a suggestion depends only on the trials told before the
batch (and the batch's earlier asks) and never on which case finished first or on a
random state lost at a kill. The batch's designs x operating cases then run in parallel
(joblib or dask, as a sweep's cases) and the trials are told in trial-number order. So
-j 2 gives the trials of -j 1, and a resumed run those of an uninterrupted one.

Resume. Nothing but the study file is kept: a resumed run replays the asks from trial 0,
and every design whose cases are in the file is told from them without running again;
the trial table is checked against the replay (a different optuna, or numerics, would
show there) and rows missing after a kill are written.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pydantic

from vtirun.errors import InputError
from vtirun.io import hdf5, study
from vtirun.io.trials import TrialRow, TrialStore
from vtirun.optimise import design as ds
from vtirun.optimise.metrics import METRICS, aggregate
from vtirun.optimise.spec import Constraint, Study, Variable
from vtirun.result import RunSummary
from vtirun.sweep.execute import _backend, _si_value, run_case
from vtirun.sweep.expand import Case


def distribution(v: Variable):
    """The optuna distribution of a design variable (in the unit of its range's start;
    a choice by index, so that any value, a whole block too, can be chosen)."""
    from optuna.distributions import CategoricalDistribution, FloatDistribution, IntDistribution

    if v.values is not None:
        return CategoricalDistribution(list(range(len(v.values))))
    low, high, _, step = ds.bounds(v)
    log = v.range is not None and v.range.spacing == "log"
    if v.integer:
        return IntDistribution(int(low), int(high), log=log, step=int(step or 1))
    return FloatDistribution(low, high, log=log, step=step)


def trial_seed(seed: int, number: int) -> int:
    """The seed of the sampler that asks for trial ``number``: a function of the two only."""
    return int(np.random.SeedSequence([seed, number]).generate_state(1)[0])


def make_sampler(st: Study, seed: int):
    """A fresh optuna sampler of the study's kind, seeded with ``seed``."""
    import optuna

    s = st.sampler  # constraints reach TPE and NSGA-II through Trial.set_constraint (optuna >= 5)
    if s.kind == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if s.kind == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, n_startup_trials=s.startup_trials,
                                            warn_independent_sampling=False)
    if s.kind == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, population_size=s.population)
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=s.startup_trials, multivariate=True,
                                      constant_liar=st.batch > 1)


@dataclass(frozen=True)
class Report:
    trials: int
    evaluated: int
    reused: int
    failed: list[tuple[int, str]]
    rows: list[TrialRow]


@dataclass
class _Asked:
    number: int
    trial: Any
    design: dict[str, Any]
    cases: list[Case]
    error: str = ""


def _ask(ls: ds.LoadedStudy, opt_study, number: int, dists: dict) -> _Asked:
    opt_study.sampler = make_sampler(ls.study, trial_seed(ls.study.seed, number))
    trial = opt_study.ask(dists)
    design = {v.label: trial.params[v.label] for v in ls.study.variables}
    try:
        cases = [ds.design_case(ls, design, c) for c in ls.study.cases]
    except pydantic.ValidationError as exc:  # a combination the corners did not show
        first = exc.errors()[0]
        return _Asked(number, trial, design, [], f"invalid scenario: {'.'.join(map(str, first['loc']))}: "
                      f"{first['msg']}"[:300])
    return _Asked(number, trial, design, cases)


def _run(ls: ds.LoadedStudy, store: TrialStore, todo: list[tuple[str, Case]], backend: str,
         steps_dir: str | None, progressed: Callable[[], None]) -> dict[str, study.CaseRecord]:
    """Run the (progress key, case) pairs in parallel (on the backend in force), committing
    each case as it finishes."""
    from joblib import Parallel, delayed

    out: dict[str, study.CaseRecord] = {}
    if not todo:
        return out
    parent = os.getpid() if backend == "loky" else None
    steps = steps_dir if backend == "loky" else None
    calls = (delayed(run_case)(key, c.data, str(ls.base_dir), False, parent, steps) for key, c in todo)
    meta = dict(todo)
    for rec in Parallel(return_as="generator_unordered")(calls):
        c = meta[rec.id]
        si = c.scenario.model_dump(mode="python")
        values = {v.label: _si_value(si, v.path) for v in ls.study.variables}
        values["case"] = np.nan
        rec = study.CaseRecord(**{**rec.__dict__, "id": c.id,
                                  "params": {k: str(v) for k, v in c.params.items()}, "values": values})
        store.add_case(rec)  # in place: a kill loses only the cases in flight
        out[c.id] = rec
        progressed()
    return out


def _summary(path: Path, fresh: dict[str, study.CaseRecord], cid: str) -> tuple[RunSummary, str]:
    if cid in fresh:
        rec = fresh[cid]
        assert rec.summary is not None
        return rec.summary, rec.scenario_yaml
    return study.read_case(path, cid), hdf5.scenario_text(path, cid)


def _metric(m, per_case: list[tuple[RunSummary, str]], weights: list[float]) -> float:
    metric = METRICS[m.metric]
    return aggregate([metric.value(s, text, m.law) for s, text in per_case], weights, m.over_cases)


def _violation(value: float, c: Constraint) -> float:
    """optuna's constraint value: <= 0 when the constraint holds (NaN counts as broken)."""
    if not math.isfinite(value):
        return math.inf
    parts = []
    if (hi := ds.limit(c, "max")) is not None:
        parts.append(value - hi)
    if (lo := ds.limit(c, "min")) is not None:
        parts.append(lo - value)
    return max(parts)


def _row(ls: ds.LoadedStudy, a: _Asked, state: str, error: str, objectives: dict, constraints: dict,
         feasible: bool) -> TrialRow:
    st = ls.study
    si = a.cases[0].scenario.model_dump(mode="python") if a.cases else {}
    units = {o.label: METRICS[o.metric].unit for o in st.objectives}
    units.update({c.label: METRICS[c.metric].unit if c.metric else "1" for c in st.constraints})
    return TrialRow(
        a.number, state, error, [c.id for c in a.cases], feasible,
        sample={v.label: float(a.design[v.label]) for v in st.variables},
        params={v.label: ds.shown(v, a.design[v.label]) for v in st.variables},
        values={v.label: _si_value(si, v.path) if si else np.nan for v in st.variables},
        objectives=objectives, constraints=constraints, units=units)


def _evaluate(ls: ds.LoadedStudy, a: _Asked, path: Path, fresh: dict) -> tuple[TrialRow, list[float] | None,
                                                                              list[float]]:
    """The trial's row, its objective values (None: failed) and constraint values for optuna."""
    st = ls.study
    nan_obj = {o.label: np.nan for o in st.objectives}
    nan_con = {c.label: np.nan for c in st.constraints}
    if a.error:
        return _row(ls, a, "failed", a.error, nan_obj, nan_con, False), None, []
    recs = []
    for c, case in zip(a.cases, st.cases):
        rec = fresh.get(c.id)
        if rec is not None and rec.status != "ok":
            return _row(ls, a, "failed", f"case {case.name}: {rec.error}"[:300], nan_obj, nan_con, False), None, []
        recs.append(_summary(path, fresh, c.id))
    weights = [c.weight for c in st.cases]
    try:
        objectives = {o.label: _metric(o, recs, weights) for o in st.objectives}
        measured = {c.label: (_metric(c, recs, weights) if c.metric else
                              ds.expression_value(ls, c, a.design, a.cases[0].scenario)) for c in st.constraints}
    except (ValueError, InputError) as exc:
        return _row(ls, a, "failed", str(exc)[:300], nan_obj, nan_con, False), None, []
    bad = [k for k, v in objectives.items() if not math.isfinite(v)]
    if bad:
        return _row(ls, a, "failed", f"objective {bad[0]} is not a number (no event in the run?)", objectives,
                    measured, False), None, []
    violations = [_violation(measured[c.label], c) for c in st.constraints]
    feasible = all(v <= 0 for v in violations)
    row = _row(ls, a, "complete", "", objectives, measured, feasible)
    return row, [objectives[o.label] for o in st.objectives], violations


def _check_replay(stored: TrialRow, row: TrialRow, path: Path) -> None:
    if stored.sample != row.sample or stored.cases != row.cases:
        raise InputError(f"{path}: trial {row.number} in the file has other values than this study gives now "
                         f"({stored.params} vs {row.params}): the file was written by another version of vtirun or "
                         "optuna; write to a new file")


def _todo(asked: list[_Asked], done: set[str], n_cases: int, tick: Callable[[int], None]) -> list[tuple[str, Case]]:
    """The (progress key, case) pairs of a batch to run: each case not in the file yet, once;
    the others are counted as done at once."""
    todo: dict[str, tuple[str, Case]] = {}
    for a in asked:
        for k, c in enumerate(a.cases):
            if c.id in done or c.id in todo:
                tick(1)
            else:
                todo[c.id] = (f"t{a.number}c{k}", c)
        if a.error:  # an invalid design has no cases to run
            tick(n_cases)
    return list(todo.values())


def _tell(st: Study, opt_study, a: _Asked, values: list[float] | None, violations: list[float]) -> None:
    """Tell optuna the trial's objectives and constraint values (<= 0: holds), or its failure."""
    from optuna.trial import TrialState

    if values is None:
        opt_study.tell(a.trial, state=TrialState.FAIL)
        return
    for c, v in zip(st.constraints, violations):
        a.trial.set_constraint(c.label, v)
    opt_study.tell(a.trial, values)


def optimise(ls: ds.LoadedStudy, out: str | os.PathLike, jobs: int = 1, backend: str = "loky",
             scheduler: str | None = None, progress: Callable[[int, int], None] | None = None,
             steps_dir: str | None = None) -> Report:
    """Run (or resume) the study into the study file ``out``; returns what happened.
    ``progress(done, total)`` counts cases (designs x operating cases); the progress keys
    of running cases are "t<trial>c<case>" (vtirun.io.progress_files in ``steps_dir``)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    st, path = ls.study, Path(out)
    store = TrialStore(path, st.name, ls.text, ls.labels)
    stored = {r.number: r for r in store.rows}
    done = store.done()
    directions = [optuna.study.StudyDirection.MINIMIZE if o.direction == "minimise" else
                  optuna.study.StudyDirection.MAXIMIZE for o in st.objectives]
    with warnings.catch_warnings(), _backend(backend, scheduler, jobs):  # one pool (or cluster) for every batch
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        opt_study = optuna.create_study(directions=directions, sampler=make_sampler(st, st.seed))
        dists = {v.label: distribution(v) for v in st.variables}
        n_cases = len(st.cases)
        total, counted = st.trials * n_cases, [0]
        evaluated = reused = 0
        failed: list[tuple[int, str]] = []

        def tick(n: int = 1):
            counted[0] += n
            if progress:
                progress(counted[0], total)

        if progress:
            progress(0, total)
        for start in range(0, st.trials, st.batch):
            asked = [_ask(ls, opt_study, n, dists) for n in range(start, min(start + st.batch, st.trials))]
            todo = _todo(asked, done, n_cases, tick)
            fresh = _run(ls, store, todo, backend, steps_dir, tick)
            done |= {i for i, r in fresh.items() if r.status == "ok"}
            evaluated += len(fresh)
            reused += sum(len(a.cases) for a in asked) - len(fresh)
            for a in asked:  # told in trial-number order, whatever order the cases finished in
                row, values, violations = _evaluate(ls, a, path, fresh)
                if a.number in stored:
                    _check_replay(stored[a.number], row, path)
                else:
                    store.add_trial(row)
                if values is None:
                    failed.append((a.number, row.error))
                _tell(st, opt_study, a, values, violations)
    store.finish()  # one rewrite: rows sorted, so the same trials give the same file
    rows = sorted(store.rows, key=lambda r: r.number)
    return Report(st.trials, evaluated, reused, failed, rows)


__all__ = ["Report", "distribution", "make_sampler", "optimise", "trial_seed"]
