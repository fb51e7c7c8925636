"""A study file read and checked, and the scenario of a design on an operating case.

Values are substituted into the base scenario's YAML data as a sweep does (so units and
shorthands stay as written) and each case is validated with the scenario schema; its id
is the sweep's content hash, so a design suggested twice is run once. Every problem is
reported against the study file's key before anything runs (exit 2).
"""

from __future__ import annotations

import copy
import difflib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pydantic

from vtirun.config.errors import describe, from_validation_error
from vtirun.config.schema import Scenario
from vtirun.config.yamlsource import YamlSource, load_yaml
from vtirun.errors import format_path
from vtirun.optimise.metrics import METRICS
from vtirun.optimise.spec import Constraint, Objective, OperatingCase, Study, Variable
from vtirun.sweep.execute import base_scenario
from vtirun.sweep.expand import Case, _ensure_parent, _exists, _get, _Problems, _set, case_id, parse_path, safe_eval
from vtirun.units import in_unit_of, to_si


@dataclass(frozen=True)
class LoadedStudy:
    study: Study
    source: YamlSource
    text: str
    base_data: dict
    base_dir: Path

    @property
    def labels(self) -> list[str]:
        """The columns of the study file's cases table: the variables, then the operating case."""
        return [v.label for v in self.study.variables] + ["case"]


def load_study(path: str | os.PathLike) -> LoadedStudy:
    """Read, validate and check a study file and its base scenario; ScenarioError (exit 2)
    naming the file, the key and the problem."""
    path = Path(path)
    source = load_yaml(path)
    try:
        st = Study.model_validate(source.data)
    except pydantic.ValidationError as exc:
        raise from_validation_error(exc, source, model=Study) from None
    base_data, base_dir = base_scenario(path, st.base, st.scenario)
    base_data = copy.deepcopy(base_data)
    if isinstance(base_data.get("excitation"), dict):
        base_data["excitation"] = [base_data["excitation"]]
    ls = LoadedStudy(st, source, path.read_text(), base_data, base_dir)
    check(ls)
    return ls


# -- the design space -------------------------------------------------------------------------

def bounds(v: Variable) -> tuple[float, float, str, float | None]:
    """(low, high, unit, step) of a range in the unit of its start; ValueError if unusable."""
    assert v.range is not None
    r = v.range
    low, unit = in_unit_of(r.start, r.start)
    high, _ = in_unit_of(r.stop, r.start)
    step = in_unit_of(r.step, r.start)[0] if r.step is not None else None
    if not (math.isfinite(low) and math.isfinite(high)) or low >= high:
        raise ValueError(f"start must be below stop (got {r.start!r} and {r.stop!r})")
    if r.spacing == "log" and low <= 0:
        raise ValueError("a log range needs start > 0")
    if step is not None and not (step > 0 and math.isfinite(step)):
        raise ValueError("step must be positive")
    if v.integer and (low != int(low) or high != int(high) or (step is not None and step != int(step))):
        raise ValueError("an integer range needs whole-number start, stop and step")
    return low, high, unit, step


def substituted(v: Variable, x: float | int) -> Any:
    """The value written into the scenario for the sampled ``x`` (a magnitude in the
    range's unit, or the index of a choice)."""
    if v.values is not None:
        return copy.deepcopy(v.values[int(x)])
    _, _, unit, _ = bounds(v)
    number = int(x) if v.integer else float(x)
    return number if not unit else f"{number!r} {unit}"


def shown(v: Variable, x: float | int) -> str:
    """The value as tables show it: its label for a choice, else as substituted."""
    if v.values is not None:
        return v.labels[int(x)] if v.labels is not None else str(substituted(v, x))
    _, _, unit, _ = bounds(v)
    number = f"{int(x)}" if v.integer else f"{float(x):.6g}"  # the scenario gets every digit; a table six
    return f"{number} {unit}".strip()


def corners(v: Variable) -> list[float | int]:
    """Values whose validity stands for the whole variable: the ends of a range, every choice."""
    if v.values is not None:
        return list(range(len(v.values)))
    low, high, _, _ = bounds(v)
    return [int(low), int(high)] if v.integer else [low, high]


# -- a design on a case -------------------------------------------------------------------------

def scenario_data(ls: LoadedStudy, design: dict[str, Any], case: OperatingCase | None) -> dict:
    """The base scenario's data with the design (label -> sampled value) and the case's overrides."""
    data = copy.deepcopy(ls.base_data)
    for v in ls.study.variables:
        keys = parse_path(v.path)
        _ensure_parent(data, keys)
        _set(data, keys, substituted(v, design[v.label]))
    for path, value in (case.set if case is not None else {}).items():
        keys = parse_path(path)
        _ensure_parent(data, keys)
        _set(data, keys, copy.deepcopy(value))
    return data


def design_case(ls: LoadedStudy, design: dict[str, Any], case: OperatingCase) -> Case:
    """The sweep case of ``design`` on ``case``: id, table parameters, data and scenario
    (pydantic.ValidationError when the scenario is invalid)."""
    data = scenario_data(ls, design, case)
    sc = Scenario.model_validate(data)
    params = {v.label: shown(v, design[v.label]) for v in ls.study.variables}
    params["case"] = case.name
    return Case(case_id(sc), params, data, sc)


def expression_value(ls: LoadedStudy, c: Constraint, design: dict[str, Any], sc: Scenario) -> float:
    """An expression constraint's value: the design variables by name and scenario paths, in SI."""
    si = sc.model_dump(mode="python")
    by_label = {v.label: v.path for v in ls.study.variables}

    def lookup(name: str) -> float:
        value = _get(si, parse_path(by_label.get(name, name)))
        if isinstance(value, dict) and value.get("value") is not None:  # a constant along the track
            value = value["value"]
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise ValueError(f"{name!r} is not a number in the scenario")
        return float(value)

    assert c.expr is not None
    return safe_eval(c.expr, lookup)


def limit(c: Constraint, which: str) -> float | None:
    """The constraint's max or min in SI (the unit of its metric; 1 for an expression)."""
    given = getattr(c, which)
    if given is None:
        return None
    unit = METRICS[c.metric].unit if c.metric is not None else "1"
    return to_si(given, unit)


# -- the checks before anything runs ------------------------------------------------------------

def _metric_problem(m: Objective | Constraint) -> str | None:
    assert m.metric is not None
    if m.metric not in METRICS:
        guess = difflib.get_close_matches(m.metric, list(METRICS), n=1, cutoff=0.5)
        hint = f" (did you mean {guess[0]!r}?)" if guess else ""
        return f"unknown metric {m.metric!r}{hint}; the metrics are {', '.join(METRICS)}"
    if m.metric == "settlement" and m.law is None:
        return "the metric settlement needs a law (e.g. law: guerin)"
    if m.metric != "settlement" and m.law is not None:
        return "law goes with the metric settlement"
    if m.law is not None:
        from vtirun.settlement.laws import UnknownLawError, law

        try:
            law(m.law)
        except UnknownLawError as exc:
            return str(exc)
    return None


def check(ls: LoadedStudy) -> None:
    """Every problem of the study against its key: paths, bounds, metrics, limits,
    expressions, and the scenario of every corner of the design space on every case."""
    st, problems = ls.study, _Problems(ls.source)
    try:
        base_si = Scenario.model_validate(ls.base_data).model_dump(mode="python")
    except pydantic.ValidationError as exc:
        (loc, msg), *_ = describe(exc, ls.base_data, Scenario)
        problems.add(("base",) if st.base else ("scenario",), f"the base scenario is not valid: "
                     f"{format_path(loc)}: {msg}")
        problems.raise_if_any()
    _check_names(st, problems)
    if st.sampler.kind == "cmaes" and len(st.objectives) > 1:
        problems.add(("sampler", "kind"), "cmaes optimises one objective; use nsga2 or tpe for several")
    for i, v in enumerate(st.variables):
        _check_path(problems, ("variables", i, "path"), v.path, base_si)
        if v.range is not None:
            try:
                bounds(v)
            except ValueError as exc:
                problems.add(("variables", i, "range"), str(exc))
    varied = {v.path: v.label for v in st.variables}
    for k, case in enumerate(st.cases):
        for path in case.set:
            _check_path(problems, ("cases", k, "set", path), path, base_si)
            if path in varied:
                problems.add(("cases", k, "set", path), f"is the path of the design variable {varied[path]!r}: "
                             "the case would override every design's value")
    named: list[tuple[str, int, Objective | Constraint]] = [("objectives", j, o) for j, o in enumerate(st.objectives)]
    named += [("constraints", j, c) for j, c in enumerate(st.constraints)]
    for group, j, m in named:
        if m.metric is not None and (wrong := _metric_problem(m)) is not None:
            problems.add((group, j, "metric"), wrong)
    for j, c in enumerate(st.constraints):
        for which in ("max", "min"):
            if c.metric is not None and c.metric not in METRICS:
                continue
            try:
                limit(c, which)
            except ValueError as exc:
                problems.add(("constraints", j, which), str(exc))
    problems.raise_if_any()
    _check_corners(ls, problems)


def _check_names(st: Study, problems: _Problems) -> None:
    """Each variable, case, objective and constraint has a name of its own (a column of the tables)."""
    groups: dict[str, list] = {"variables": st.variables, "cases": st.cases, "objectives": st.objectives,
                               "constraints": st.constraints}
    for kind, items in groups.items():
        labels = [getattr(i, "label", getattr(i, "name", None)) for i in items]
        for j, x in enumerate(labels):
            if x in labels[:j]:
                problems.add((kind, j), f"the name {x!r} is used twice; give each a distinct name")


def _check_path(problems: _Problems, where: tuple, path: str, base_si: dict) -> None:
    try:
        keys = parse_path(path)
    except ValueError as exc:
        problems.add(where, str(exc))
        return
    if not _exists(base_si, keys):
        problems.add(where, f"{path!r} does not exist in the scenario")


def _check_corners(ls: LoadedStudy, problems: _Problems) -> None:
    """Each variable at each of its corners (the others at their first), on every case; and
    each expression constraint at the first corner: a design the sampler may suggest must
    give a valid scenario."""
    st = ls.study
    first = {v.label: corners(v)[0] for v in st.variables}
    for i, v in enumerate(st.variables):
        for x in corners(v):
            design = {**first, v.label: x}
            for case in st.cases:
                try:
                    design_case(ls, design, case)
                except pydantic.ValidationError as exc:
                    loc, msg = describe(exc, scenario_data(ls, design, case), Scenario)[0]
                    problems.add(("variables", i), f"at {shown(v, x)!r} on case {case.name!r}: "
                                 f"{format_path(loc)}: {msg}")
                    problems.raise_if_any()
                except (KeyError, IndexError, TypeError):
                    problems.add(("variables", i, "path"), f"cannot set {v.path!r} in the base scenario as it is "
                                 "written (a shorthand value has no sub-keys: vary the whole block)")
                    problems.raise_if_any()
    sc = design_case(ls, first, st.cases[0]).scenario
    for j, c in enumerate(st.constraints):
        if c.expr is None:
            continue
        try:
            value = expression_value(ls, c, first, sc)
            if not math.isfinite(value):
                raise ValueError(f"the result {value!r} is not a finite number")
        except (ValueError, KeyError, IndexError, TypeError, ArithmeticError) as exc:
            problems.add(("constraints", j, "expr"), f"cannot evaluate: {exc}")
    problems.raise_if_any()
