"""Expand a sweep into cases: substitute axis values into the base scenario.

Values are substituted into the base scenario's YAML data (so units and
shorthand forms stay as the user wrote them); each case is then validated with
the scenario schema, and a problem is reported against the axis that caused it.
A case's id is a hash of its validated content (SI values), so the same case
gets the same id in every sweep that contains it.
"""

from __future__ import annotations

import ast
import copy
import hashlib
import itertools
import json
import math
import operator
import re
from dataclasses import dataclass
from typing import Any

import numpy as np
import pydantic
from scipy.stats import qmc

from vtirun import limits as _limits
from vtirun.config.errors import describe, line_of
from vtirun.config.schema import Scenario
from vtirun.config.yamlsource import YamlSource
from vtirun.errors import Problem, ScenarioError, format_path
from vtirun.sweep.spec import Axis, Sweep
from vtirun.units import excerpt, in_unit_of

#: most nodes and nesting levels of a derived expression (a formula, not a program)
MAX_EXPRESSION_NODES = 200
MAX_EXPRESSION_DEPTH = 30

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


@dataclass(frozen=True)
class Case:
    """One case: ``id`` (12 hex digits), ``params`` (axis label -> value as
    substituted), ``data`` (the scenario as YAML data) and its validated form."""

    id: str
    params: dict[str, Any]
    data: dict[str, Any]
    scenario: Scenario


def parse_path(path: str) -> tuple[str | int, ...]:
    """'track.sleepers.mass[3]' -> ('track', 'sleepers', 'mass', 3)."""
    keys: list[str | int] = []
    for part in path.split("."):
        pos = 0
        for m in _TOKEN.finditer(part):
            if m.start() != pos or (m.group(2) is not None and len(m.group(2)) > 12):
                raise ValueError(f"cannot read the path {excerpt(path)}")
            keys.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
            pos = m.end()
        if pos != len(part) or not part:
            raise ValueError(f"cannot read the path {excerpt(path)}")
    return tuple(keys)


def _get(data, keys):
    for k in keys:
        data = data[k]
    return data


def _set(data, keys, value):
    for k in keys[:-1]:
        data = data[k]
    data[keys[-1]] = value


def _exists(data, keys) -> bool:
    try:
        _get(data, keys)
        return True
    except (KeyError, IndexError, TypeError):
        return False


def case_id(sc: Scenario) -> str:
    """Hash of everything that can change a case's results (not its name, description or size limits)."""
    text = json.dumps(sc.model_dump(mode="python", exclude={"name", "description", "limits"}), sort_keys=True,
                      default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _scaled(value, factor):
    """Multiply a number, a list of numbers, or an along-track block by factor."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return value * factor
    if isinstance(value, list) and all(isinstance(v, (int, float)) for v in value):
        return [v * factor for v in value]
    if isinstance(value, dict) and {"value", "per_sleeper", "table"} >= set(value):
        if value.get("value") is not None:
            return value["value"] * factor
        if value.get("per_sleeper") is not None:
            return [v * factor for v in value["per_sleeper"]]
        t = value["table"]
        return {"table": {"x": t["x"], "value": [v * factor for v in t["value"]]}}
    raise ValueError("scale needs a numeric base value (a number, a list, or a value along the track)")


def _range_count(r) -> int:
    """Number of values of a range, without laying them out; ValueError if unreadable."""
    start, _ = in_unit_of(r.start, r.start)
    stop, _ = in_unit_of(r.stop, r.start)
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise ValueError("start and stop must be finite")
    if r.num is not None:
        return r.num
    step, _ = in_unit_of(r.step, r.start)
    with np.errstate(all="ignore"):
        steps = (stop - start) / step if step != 0 else math.nan
    if not (math.isfinite(steps) and steps >= 0):
        raise ValueError("step must be non-zero, finite and point from start to stop")
    return int(math.floor(steps + 1e-9)) + 1


def _range_values(r) -> list:
    start, unit = in_unit_of(r.start, r.start)
    stop, _ = in_unit_of(r.stop, r.start)
    n = _range_count(r)
    vals: np.ndarray
    if r.num is not None:
        vals = np.geomspace(start, stop, n) if r.spacing == "log" else np.linspace(start, stop, n)
    else:
        step, _ = in_unit_of(r.step, r.start)
        vals = start + step * np.arange(n)
    return [_with_unit(float(v), unit) for v in vals]


def axis_count(axis: Axis) -> int:
    """How many values an axis takes, without laying them out."""
    if axis.random_field is not None:
        return axis.random_field.samples
    if axis.values is not None:
        return len(axis.values)
    if axis.range is not None:
        return _range_count(axis.range)
    assert axis.scale is not None  # the validator gives exactly one of values, range or scale
    return len(axis.scale)


def count_cases(sweep: Sweep, source: YamlSource | None = None) -> int:
    """The number of cases the sweep expands to (at most: identical cases are
    merged), found from the axes alone, before anything is expanded; raises
    ScenarioError naming the axis for a range that cannot be counted, zip axes of
    unequal length, or more cases than the ``cases`` limit (vtirun.limits;
    ``--yes`` does not pass it)."""
    problems = _Problems(source)
    counts = []
    for i, axis in enumerate(sweep.axes):
        try:
            counts.append(axis_count(axis))
        except ValueError as exc:
            problems.add(("axes", i, "range"), str(exc))
    problems.raise_if_any()
    if sweep.combine == "grid":
        total = math.prod(counts)
    elif sweep.combine == "zip":
        if len(set(counts)) > 1:
            for i, n in enumerate(counts):
                problems.add(("axes", i), f"zip needs axes of equal length; this one has {n} values")
            problems.raise_if_any()
        total = counts[0]
    else:
        assert sweep.samples is not None  # the validator gives samples to random and lhs
        total = sweep.samples
    limit = _limits.resolve(sweep.limits)["cases"]
    if total > limit:
        key = ("samples",) if sweep.combine in ("random", "lhs") else ("axes",)
        shown = f"{total:,}" if total < 10**30 else "more than 10^30"
        problems.add(key, f"the sweep has {shown} cases ({' x '.join(map(str, counts[:8]))}"
                     f"{' x ...' if len(counts) > 8 else ''} for {sweep.combine}), more than the limit of "
                     f"{limit:,.0f}, even with --yes ({_limits.how_to_raise('cases')})")
        problems.raise_if_any()
    return total


def _with_unit(v: float, unit: str):
    return v if not unit else f"{v!r} {unit}"


def _sleeper_x(sleepers: dict) -> np.ndarray:
    """Sleeper positions [m] of a scenario's (SI) sleepers block."""
    if sleepers.get("positions") is not None:
        return np.asarray(sleepers["positions"], float)
    return sleepers["first"] + sleepers["spacing"] * np.arange(sleepers["count"])


def _along_values(spec: dict, x: np.ndarray) -> np.ndarray:
    """An along-track quantity (SI data of schema.along_track) at the positions x (n,)."""
    if spec.get("value") is not None:
        return np.full(x.size, float(spec["value"]))
    if spec.get("per_sleeper") is not None:
        if len(spec["per_sleeper"]) != x.size:
            raise ValueError(f"the base trackbed has {len(spec['per_sleeper'])} values per sleeper but there are "
                             f"{x.size} sleepers")
        return np.asarray(spec["per_sleeper"], float)
    return np.interp(x, spec["table"]["x"], spec["table"]["value"])


#: the path a random_field axis sets
FIELD_PATH = "track.trackbed"


def field_values(axis: Axis, base_si: dict) -> list[dict]:
    """The trackbed blocks (SI data) of a random_field axis, one per sample: per-sleeper
    cess and 6ft stiffness, the base's damping and other keys (vtirun.sweep.random_field)."""
    from vtirun.sweep.random_field import field_factor

    rf = axis.random_field
    assert rf is not None
    if axis.path != FIELD_PATH:
        raise ValueError(f"a random_field axis sets the trackbed: its path is {FIELD_PATH}, not {excerpt(axis.path)}")
    tb = base_si["track"]["trackbed"]
    x = _sleeper_x(base_si["track"]["sleepers"])
    sides = {side: tb[side] if tb.get(side) is not None else tb["both"] for side in ("cess", "six_foot")}
    mean = rf.si("mean")
    base = np.stack([np.full(x.size, mean) if mean is not None else _along_values(sides[side]["stiffness"], x)
                     for side in ("cess", "six_foot")], axis=1)
    length = rf.si("correlation_length")
    assert length is not None  # required
    factors = field_factor(x, rf.cov, length, rf.correlation, rf.side_correlation, rf.seed, rf.samples)
    keep = {k: v for k, v in tb.items() if v is not None and k not in ("both", "cess", "six_foot")}
    return [{**keep, **{side: {"stiffness": {"per_sleeper": (base[:, j] * f[:, j]).tolist()},
                               "damping": sides[side]["damping"]} for j, side in enumerate(("cess", "six_foot"))}}
            for f in factors]


def axis_values(axis: Axis, base_si: dict) -> list:
    """The values an axis takes, as they are substituted into the scenario data."""
    if axis.random_field is not None:
        return field_values(axis, base_si)
    if axis.values is not None:
        return list(axis.values)
    if axis.range is not None:
        return _range_values(axis.range)
    base = _get(base_si, parse_path(axis.path))
    assert axis.scale is not None  # the validator gives exactly one of values, range or scale
    return [_scaled(base, f) for f in axis.scale]


def _sampled(axis: Axis, u: np.ndarray, base_si: dict) -> list:
    """Values at unit-interval coordinates u (n,): continuous for ranges, by index otherwise."""
    if axis.range is not None:
        r = axis.range
        start, unit = in_unit_of(r.start, r.start)
        stop, _ = in_unit_of(r.stop, r.start)
        if r.spacing == "log":
            vals = np.exp(np.log(start) + u * (np.log(stop) - np.log(start)))
        else:
            vals = start + u * (stop - start)
        return [_with_unit(float(v), unit) for v in vals]
    options = axis_values(axis, base_si)
    return [options[min(int(x * len(options)), len(options) - 1)] for x in u]


_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}
_FUNCS = {"sqrt": math.sqrt, "log": math.log, "exp": math.exp, "abs": abs, "min": min, "max": max}


def safe_eval(expr: str, lookup) -> float:
    """Evaluate arithmetic over numbers and dotted names; lookup(path) -> float.

    Only numbers, + - * / **, unary minus, the functions in _FUNCS and dotted
    scenario paths are allowed; anything else raises ValueError, as does an
    expression of more than MAX_EXPRESSION_NODES nodes or MAX_EXPRESSION_DEPTH
    levels (checked before it is evaluated).
    """

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            left, right = ev(node.left), ev(node.right)
            if isinstance(node.op, ast.Pow) and abs(right) > 1e3:
                raise ValueError(f"exponent {right:g} is too large")
            return _BINOPS[type(node.op)](left, right)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            return -ev(node.operand) if isinstance(node.op, ast.USub) else ev(node.operand)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS \
                and not node.keywords:
            return float(_FUNCS[node.func.id](*(ev(a) for a in node.args)))
        if isinstance(node, (ast.Name, ast.Attribute, ast.Subscript)):
            return float(lookup(ast.unparse(node)))
        raise ValueError(f"not allowed in an expression: {ast.unparse(node)!r}")

    if len(expr) > 2000:
        raise ValueError(f"the expression has {len(expr)} characters; at most 2000")
    try:
        tree = ast.parse(expr, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError, OverflowError):
        raise ValueError(f"cannot read the expression {excerpt(expr)}") from None
    nodes = 0
    stack: list[tuple[ast.AST, int]] = [(tree, 1)]
    while stack:  # size and depth without recursion
        node, depth = stack.pop()
        nodes += 1
        if nodes > MAX_EXPRESSION_NODES or depth > MAX_EXPRESSION_DEPTH:
            raise ValueError(f"the expression is too long or too deeply nested (at most {MAX_EXPRESSION_NODES} "
                             f"terms and {MAX_EXPRESSION_DEPTH} levels)")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))
    return ev(tree)


class _Problems:
    def __init__(self, source: YamlSource | None):
        self.source = source
        self.items: list[Problem] = []

    def add(self, path: tuple, message: str):
        line = line_of(self.source, path) if self.source is not None else None
        self.items.append(Problem(self.source.file if self.source else None, path, line, message))

    def raise_if_any(self):
        if self.items:
            raise ScenarioError(self.items)


def _combinations(sweep: Sweep, values: list[list], base_si: dict, problems: _Problems) -> list[tuple]:
    axes = sweep.axes
    if sweep.combine == "grid":
        return list(itertools.product(*values))
    if sweep.combine == "zip":
        n = {len(v) for v in values}
        if len(n) > 1:
            for i, v in enumerate(values):
                problems.add(("axes", i), f"zip needs axes of equal length; this one has {len(v)} values")
            problems.raise_if_any()
        return list(zip(*values))
    rng_seed = sweep.seed
    if sweep.combine == "random":
        assert sweep.samples is not None  # the validator gives samples to random and lhs
        u = np.random.default_rng(rng_seed).random((sweep.samples, len(axes)))
    else:
        u = qmc.LatinHypercube(d=len(axes), seed=rng_seed).random(sweep.samples)
    cols = [_sampled(a, u[:, j], base_si) for j, a in enumerate(axes)]
    return list(zip(*cols))


def expand(sweep: Sweep, base_data: dict, source: YamlSource | None = None) -> list[Case]:
    """All cases of the sweep; raises ScenarioError (naming the axis) before anything runs,
    and before anything is expanded if the sweep has more cases than its ``cases`` limit."""
    count_cases(sweep, source)
    problems = _Problems(source)
    base_data = copy.deepcopy(base_data)
    if isinstance(base_data.get("excitation"), dict):
        base_data["excitation"] = [base_data["excitation"]]
    try:
        base = Scenario.model_validate(base_data)
    except pydantic.ValidationError as exc:
        problems.add(("base",), f"the base scenario is not valid: {exc.errors()[0]['msg']} "
                     f"at {'.'.join(map(str, exc.errors()[0]['loc']))[:120]}")
        problems.raise_if_any()
    base_si = base.model_dump(mode="python")
    def checked_path(where: tuple, path: str):
        try:
            keys = parse_path(path)
        except ValueError as exc:
            problems.add(where + ("path",), str(exc))
            return None
        if not _exists(base_si, keys):
            problems.add(where + ("path",), f"{path!r} does not exist in the scenario")
            return None
        return keys

    paths, values = [], []
    for i, axis in enumerate(sweep.axes):
        keys = checked_path(("axes", i), axis.path)
        if keys is None:
            continue
        try:
            values.append(axis_values(axis, base_si))
        except ValueError as exc:
            problems.add(("axes", i), str(exc))
            continue
        paths.append(keys)
    derived_keys = [checked_path(("derived", j), d.path) for j, d in enumerate(sweep.derived)]
    problems.raise_if_any()
    # a random field's values are whole blocks: tables show them as "sample k"
    shown = [{id(v): f"sample {k}" for k, v in enumerate(vals)} if a.random_field is not None else {}
             for a, vals in zip(sweep.axes, values)]

    cases, seen = [], {}
    for combo in _combinations(sweep, values, base_si, problems):
        data = copy.deepcopy(base_data)
        try:
            for keys, v in zip(paths, combo):
                _ensure_parent(data, keys)
                _set(data, keys, copy.deepcopy(v))
        except (KeyError, IndexError, TypeError):
            i = paths.index(keys)
            problems.add(("axes", i, "path"), f"cannot set {sweep.axes[i].path!r} in the base scenario as it is "
                         "written (a shorthand value has no sub-keys: sweep the whole block)")
            problems.raise_if_any()
        sc = _validate_case(data, combo, sweep, problems)
        if sc is None:
            continue
        sc = _apply_derived(sc, data, combo, sweep, derived_keys, problems)
        if sc is None:
            continue
        cid = case_id(sc)
        if cid in seen:
            continue
        seen[cid] = True
        params = {a.label: shown[i].get(id(v), _display(a, v)) for i, (a, v) in enumerate(zip(sweep.axes, combo))}
        params.update({d.path: _get(sc.model_dump(mode="python"), k) for d, k in zip(sweep.derived, derived_keys)})
        cases.append(Case(cid, params, data, sc))
    problems.raise_if_any()
    return cases


def _apply_derived(sc: Scenario, data: dict, combo: tuple, sweep: Sweep, derived_keys: list, problems: _Problems):
    """The case with each derived quantity evaluated on the case so far and set in
    ``data`` (in place); None when a derived value makes the case invalid (recorded
    in ``problems``)."""
    for j, (d, keys) in enumerate(zip(sweep.derived, derived_keys)):
        si = sc.model_dump(mode="python")
        try:
            value = safe_eval(d.expr, lambda p: _get(si, parse_path(p)))  # noqa: B023 (called at once)
            if not isinstance(value, float) or not math.isfinite(value):
                raise ValueError(f"the result {value!r} is not a finite real number")
        except (ValueError, KeyError, IndexError, TypeError, ArithmeticError) as exc:
            problems.add(("derived", j, "expr"), f"cannot evaluate: {exc}")
            problems.raise_if_any()
        try:
            _ensure_parent(data, keys)
            _set(data, keys, value)
        except (KeyError, IndexError, TypeError):
            problems.add(("derived", j, "path"), f"cannot set {d.path!r} in the scenario as it is written")
            problems.raise_if_any()
        case = _validate_case(data, combo, sweep, problems, derived=j)
        if case is None:
            return None
        sc = case
    return sc


def _display(axis: Axis, value):
    """The value as tables show it: its label when the axis has labels."""
    if axis.labels is not None:
        assert axis.values is not None  # the validator gives labels only with values
        for v, label in zip(axis.values, axis.labels):
            if v == value:
                return label
    return value


def _ensure_parent(data, keys):
    node = data
    for k in keys[:-1]:
        if isinstance(k, str) and isinstance(node, dict) and k not in node:
            node[k] = {}
        node = node[k]


def _validate_case(data, combo, sweep: Sweep, problems: _Problems, derived: int | None = None):
    try:
        return Scenario.model_validate(data)
    except pydantic.ValidationError as exc:
        for loc, message in describe(exc, data, Scenario):
            culprit = None
            for i, axis in enumerate(sweep.axes):
                keys = parse_path(axis.path)
                if loc[: len(keys)] == keys or keys[: len(loc)] == loc:
                    culprit = i
            where: tuple[str | int | None, ...] = (("derived", derived) if derived is not None and culprit is None
                                                   else ("axes", culprit))
            if culprit is None and derived is None:
                where = ("axes",)
            shown = combo[culprit] if culprit is not None else None
            what = ""
            if culprit is not None:
                what = f"axis {sweep.axes[culprit].label!r}"
                # a bound's message already quotes the value
                what += ": " if excerpt(shown) in message else f", value {excerpt(shown, 80)}: "
            problems.add(tuple(w for w in where if w is not None), f"{what}{format_path(loc)}: {message}")
        return None
