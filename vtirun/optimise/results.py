"""What an optimisation found, from its trial table: the best design or the Pareto front,
the trials as a table, the ready scenario of a design, and the parameters' importance."""

from __future__ import annotations

import math

import numpy as np
import yaml

from vtirun.io.trials import TrialRow
from vtirun.optimise import design as ds
from vtirun.optimise.metrics import METRICS
from vtirun.optimise.spec import Study
from vtirun.post.table import Table


def _signs(st: Study) -> np.ndarray:
    """+1 for a minimised objective, -1 for a maximised one: sign * value is minimised."""
    return np.array([1.0 if o.direction == "minimise" else -1.0 for o in st.objectives])


def _usable(rows: list[TrialRow]) -> list[TrialRow]:
    return [r for r in rows if r.state == "complete" and r.feasible]


def costs(st: Study, rows: list[TrialRow]) -> np.ndarray:
    """(n, n_obj) the objectives of ``rows`` as costs (maximised ones negated)."""
    return np.array([[r.objectives[o.label] for o in st.objectives] for r in rows], float).reshape(
        len(rows), len(st.objectives)) * _signs(st)


def non_dominated(cost: np.ndarray) -> np.ndarray:
    """(n,) bool: the rows no other row dominates (<= in every column, < in one)."""
    keep = np.ones(cost.shape[0], bool)
    for i in range(cost.shape[0]):
        dominated = np.all(cost <= cost[i], axis=1) & np.any(cost < cost[i], axis=1)
        keep[i] = not dominated.any()
    return keep


def best(st: Study, rows: list[TrialRow]) -> list[TrialRow]:
    """The best feasible trial (one objective; the lowest trial number among equals), or
    the Pareto front (several), in trial order; [] when no trial is complete and feasible.
    A design found by several trials is listed once (its first trial)."""
    ok = _usable(sorted(rows, key=lambda r: r.number))
    if not ok:
        return []
    cost = costs(st, ok)
    if len(st.objectives) == 1:
        return [ok[int(np.argmin(cost[:, 0]))]]
    front, seen = [], set()
    for r, keep in zip(ok, non_dominated(cost)):
        key = tuple(sorted(r.sample.items()))
        if keep and key not in seen:
            front.append(r)
            seen.add(key)
    return front


def trials_table(st: Study, rows: list[TrialRow], marked: set[int]) -> Table:
    """One row per trial: the design, the objectives and constraints (display units),
    state and feasibility; ``marked`` trials (the best, the front) flagged."""
    rows = sorted(rows, key=lambda r: r.number)
    cols: dict[str, np.ndarray] = {"trial": np.array([r.number for r in rows]),
                                   "best": np.array(["*" if r.number in marked else "" for r in rows], dtype=object),
                                   "state": np.array([r.state for r in rows], dtype=object),
                                   "feasible": np.array(["yes" if r.feasible else "no" for r in rows], dtype=object)}
    cols.update({v.label: np.array([r.params.get(v.label, "") for r in rows], dtype=object) for v in st.variables})
    units, scale = {}, {}
    for items in (st.objectives, st.constraints):
        for m in items:
            cols[m.label] = np.array([(r.objectives if m in st.objectives else r.constraints).get(m.label, np.nan)
                                      for r in rows], float)
            if m.metric is not None:
                units[m.label], scale[m.label] = METRICS[m.metric].shown, METRICS[m.metric].scale
    what = "the best feasible trial" if len(st.objectives) == 1 else "the Pareto front of the feasible trials"
    aims = ", ".join(f"{o.direction} {o.label} ({o.over_cases} over {len(st.cases)} case"
                     f"{'s' if len(st.cases) > 1 else ''})" for o in st.objectives)
    return Table(f"{len(rows)} trials of {st.name}: {aims}; * marks {what}", cols, units, scale, index=1,
                 legend="; ".join(r_ for r_ in (f"trial {r.number}: {r.error}" for r in rows if r.error))[:2000])


def scenario_text(ls: ds.LoadedStudy, row: TrialRow) -> str:
    """The base scenario with the trial's design, ready to run, headed by what it achieved."""
    st = ls.study
    data = ds.scenario_data(ls, {v.label: row.sample[v.label] for v in st.variables}, None)
    if data.get("name"):
        data["name"] = f"{data['name']} (trial {row.number} of {st.name})"
    head = [f"# trial {row.number} of the optimisation {st.name!r} (vtirun optimise)", "# design:"]
    head += [f"#   {v.label} ({v.path}) = {row.params[v.label]}" for v in st.variables]
    for o in st.objectives:
        m = METRICS[o.metric]
        head.append(f"# {o.direction} {o.label}: {row.objectives[o.label] * m.scale:.6g} {m.shown} ({o.over_cases} "
                    f"over the cases {', '.join(c.name for c in st.cases)})")
    for c in st.constraints:
        unit = METRICS[c.metric].shown if c.metric else ""
        k = METRICS[c.metric].scale if c.metric else 1.0
        head.append(f"# constraint {c.label}: {row.constraints[c.label] * k:.6g} {unit}".rstrip())
    if any(c.set for c in st.cases):
        head.append("# the operating cases change: " + "; ".join(f"{c.name}: {c.set}" for c in st.cases if c.set))
    return "\n".join(head) + "\n" + yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


#: fewest usable trials for PED-ANOVA's importance; below it, rank correlation
PED_ANOVA_MIN = 20


def importance(st: Study, rows: list[TrialRow]) -> tuple[dict[str, float], str]:
    """Importance of each variable for the first objective, and how it was found:
    optuna's PED-ANOVA on at least PED_ANOVA_MIN usable trials, else the absolute
    Spearman rank correlation (a small history cannot support more)."""
    ok = _usable(rows)
    labels = [v.label for v in st.variables]
    if len(ok) < 3:
        return {k: math.nan for k in labels}, "too few complete trials"
    y = costs(st, ok)[:, 0]
    if len(ok) >= PED_ANOVA_MIN:
        try:
            return _ped_anova(st, ok), f"PED-ANOVA (optuna) over {len(ok)} trials, {st.objectives[0].label}"
        except (ValueError, RuntimeError, ZeroDivisionError):
            pass  # e.g. a constant variable; the rank correlation below still says something
    from scipy.stats import spearmanr

    out = {}
    for v in st.variables:
        x = np.array([r.sample[v.label] for r in ok])
        rho = spearmanr(x, y).statistic if np.ptp(x) > 0 and np.ptp(y) > 0 else 0.0
        out[v.label] = float(abs(rho)) if math.isfinite(rho) else 0.0
    return out, f"|Spearman rank correlation| with {st.objectives[0].label} over {len(ok)} trials"


def _ped_anova(st: Study, ok: list[TrialRow]) -> dict[str, float]:
    import optuna
    from optuna.importance import PedAnovaImportanceEvaluator, get_param_importances

    from vtirun.optimise.loop import distribution

    study = optuna.create_study(direction="minimize")
    dists = {v.label: distribution(v) for v in st.variables}
    for r, c in zip(ok, costs(st, ok)[:, 0]):
        study.add_trial(optuna.trial.create_trial(params={k: _param(dists[k], r.sample[k]) for k in dists},
                                                  distributions=dists, value=float(c)))
    return dict(get_param_importances(study, evaluator=PedAnovaImportanceEvaluator(), normalize=True))


def _param(dist, x: float):
    from optuna.distributions import CategoricalDistribution, IntDistribution

    return int(x) if isinstance(dist, (CategoricalDistribution, IntDistribution)) else float(x)
