"""Settlement-rate tables: per sleeper end for a run, statistics along the panel per case."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Union

import numpy as np

from vtirun.post.cases import case_table, ok_cases
from vtirun.post.table import Table
from vtirun.result import RunSummary, TrafficRuns
from vtirun.settlement.mix import combined_settlement
from vtirun.settlement.rates import LawUse, settlement_after
from vtirun.settlement.traffic import Mix, Traffic

#: laws shown when a scenario names none: those driven by the VTI outputs
DEFAULT_LAWS = ("guerin", "sato_force", "frohling", "energy_total", "energy_total_dynamic", "energy_dissipated")
PER_MILLION = 1e6


#: a static ballast force below this share of the largest one is no denominator: it
#: belongs to an end the static load hardly reaches, and the ratio there is noise
SMALL_STATIC = 0.05


def _ratio(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a / b, NaN where b is not a clear positive share of its largest value (a load
    without a static part, an end beyond the static load's reach)."""
    big = b > SMALL_STATIC * np.max(b, initial=0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(big & (b > 0), a / np.where(big & (b > 0), b, 1.0), np.nan)


def axle_load(s: RunSummary) -> float:
    """Mean static axle load [N] of the run's wheelsets."""
    return float(np.mean(np.bincount(s.wheel_set, weights=s.static_wheel_load)))


@dataclass(frozen=True)
class MixRuns(Mix):
    """A traffic mix with the VTI runs of its vehicle types 1.. (type 0 is the run whose
    rates are asked for)."""

    runs: tuple[RunSummary, ...] = ()


def _mix_rates(s: RunSummary, use: LawUse, mix: MixRuns) -> dict[str, np.ndarray]:
    """:func:`rates` of a traffic mix: each type's passes in the period, combined by the
    law's rule (vtirun.settlement.mix); the ends every type's run loaded fully."""
    runs = (s, *mix.runs)
    keep = np.logical_and.reduce([r.loaded_ends() for r in runs])
    ends = [{k: np.asarray(v)[keep] for k, v in r.envelopes.items()} for r in runs]
    loads = [axle_load(r) for r in runs]
    out = {}
    for kind, span in {"per_100_days": {"days": 100.0}, "per_mgt": {"mgt": 1.0}}.items():
        full = np.full(keep.size, np.nan)
        if keep.any():
            full[keep] = combined_settlement(use, ends, loads, mix.split(**span))
        out[kind] = full
    return out


def rates(s: RunSummary, use: LawUse, traffic: Traffic | None) -> dict[str, np.ndarray]:
    """Settlement of a fresh track per sleeper end (2 n_s,) [m]: over the first 100 days
    and the first MGT of ``traffic``, or over the first million passes when no traffic
    is given; for a traffic mix (MixRuns) combined over its vehicle types. Only the ends
    of the loaded span are evaluated (NaN elsewhere): the others saw part of a passage or
    none. Raises ValueError when the law cannot be evaluated (e.g. a force ratio without
    a static load)."""
    if isinstance(traffic, MixRuns):
        return _mix_rates(s, use, traffic)
    keep = s.loaded_ends()
    e = {k: np.asarray(v)[keep] for k, v in s.envelopes.items()}
    p = axle_load(s)
    passes = ({"per_1e6_passes": PER_MILLION} if traffic is None else
              {"per_100_days": traffic.passes(days=100), "per_mgt": traffic.passes(mgt=1)})
    out = {}
    for kind, n in passes.items():
        full = np.full(keep.size, np.nan)
        if keep.any():
            full[keep] = settlement_after(use, e, p, n)
        out[kind] = full
    return out


#: a study's traffic: the same for every case, or one per case id (a traffic mix: each
#: case holds its own vehicle types' runs), or None
StudyTraffic = Union[Traffic, Mapping[str, Traffic], None]


def _of_case(traffic: StudyTraffic, case: str) -> Traffic | None:
    return traffic.get(case) if isinstance(traffic, Mapping) else traffic


def _stats(v: np.ndarray) -> tuple[float, float, float]:
    """Mean, standard deviation and maximum of the finite values (NaN when none)."""
    v = v[np.isfinite(v)]
    return (float(v.mean()), float(v.std()), float(v.max())) if v.size else (np.nan, np.nan, np.nan)


def run_table(s: RunSummary, laws: list[LawUse], traffic: Traffic | None, track: str = " of a fresh track") -> Table:
    """Per sleeper end: the trackbed outputs of a run and the settlement rate of each law
    on ``track`` (how the title names it: a fresh track, or a settle file's settled one)."""
    n_s = s.sleeper_x.size
    e = s.envelopes
    cols = {"sleeper": np.repeat(np.arange(n_s), 2), "x": np.repeat(s.sleeper_x, 2),
            "side": np.tile(np.array(s.side_names(), dtype=object), n_s),
            "k_b": e["trackbed_stiffness"], "F_b_max": e["max_ballast_force"],
            "F_b_max/F_b_stat": np.where(s.loaded_ends(), _ratio(e["max_ballast_force"], e["static_ballast_force"]),
                                         np.nan),
            "E_b_max": e["max_ballast_energy"], "E_dissipated": e["dissipated_energy"],
            "P_b_max": e["max_ballast_power"]}
    units = {"x": "m", "k_b": "kN/mm", "F_b_max": "kN", "F_b_max/F_b_stat": "1", "E_b_max": "J", "E_dissipated": "J",
             "P_b_max": "W"}
    scale = {"k_b": 1e-6, "F_b_max": 1e-3}
    skipped = []
    for use in laws:
        try:
            values = rates(s, use, traffic)
        except ValueError as exc:  # e.g. a force ratio without a static load
            skipped.append(f"{use.label}: {exc}")
            continue
        for kind, val in values.items():
            name = f"{use.label} {kind.replace('_', ' ')}"
            cols[name], units[name], scale[name] = val, "mm", 1e3
    basis = (f"{traffic.passes_per_day:.0f} axle passes per day" if traffic else "no traffic given")
    if isinstance(traffic, MixRuns):
        basis += " of " + ", ".join(f"{n} {p.passes_per_day:.0f}" for n, p in zip(traffic.names, traffic.parts))
        basis += " (the vehicle types' runs combined by each law's rule; the ends every type's run loaded fully)"
    note = f"; not evaluated: {'; '.join(skipped)}" if skipped else ""
    return Table(f"Settlement rate{track} per sleeper end ({basis}; {s.span_note()}, the others not "
                 f"evaluated){note}", cols, units, scale)


#: quantities shown for one sleeper of each case: (sleeper-end key, display unit, scale)
AT_SLEEPER = {"displacement": ("max_displacement", "mm", 1e3), "velocity": ("max_velocity", "mm/s", 1e3),
              "acceleration": ("max_acceleration", "m/s^2", 1.0), "F_b": ("max_ballast_force", "kN", 1e-3),
              "E_b": ("max_ballast_energy", "J", 1.0), "P_b": ("max_ballast_power", "W", 1.0)}


def study_table(ids, status, params, summaries: dict[str, RunSummary], uses: list[LawUse],
                traffic: StudyTraffic, by: list[str] | None = None, sleeper: int | None = None) -> Table:
    """Per case: each law's rate as mean, standard deviation and maximum along the panel,
    or, with ``sleeper``, the VTI quantities and the rates at that sleeper (the larger of
    its two ends). With ``by``, one row per distinct value of those parameters holding
    the mean over its cases."""
    ok, pos = ok_cases(ids, status, params)
    kind = "per_100_days" if traffic else "per_1e6_passes"
    cols, units, scale = {}, {}, {}
    if sleeper is not None:
        ends = slice(2 * sleeper, 2 * sleeper + 2)
        for name, (key, unit, k) in AT_SLEEPER.items():
            cols[name] = np.array([summaries[i].envelopes[key][ends].max() for i in ok])
            units[name], scale[name] = unit, k
    else:
        spans = np.array([summaries[i].loaded_span for i in ok]).reshape(-1, 2)
        cols["span_from"], cols["span_to"] = spans[:, 0], spans[:, 1]
        units["span_from"] = units["span_to"] = "m"
    skipped: dict[str, str] = {}
    for use in uses:
        vals: list[Any] = []  # rate arrays, None where a use has none
        for i in ok:
            try:
                vals.append(rates(summaries[i], use, _of_case(traffic, i))[kind])
            except ValueError as exc:  # e.g. a force ratio without a static load
                skipped.setdefault(use.label, str(exc))
                vals.append(None)
        if all(v is None for v in vals):
            continue
        vals = [np.full(2 * summaries[i].sleeper_x.size, np.nan) if v is None else v for i, v in zip(ok, vals)]
        if sleeper is not None:
            stats: dict[str, Any] = {use.label: [np.nanmax(v[ends], initial=-np.inf) if np.isfinite(v[ends]).any() else np.nan
                                 for v in vals]}
        else:
            st = np.array([_stats(v) for v in vals]).reshape(-1, 3)
            stats = {f"{use.label} mean": st[:, 0], f"{use.label} std": st[:, 1], f"{use.label} max": st[:, 2]}
        for name, v in stats.items():
            cols[name], units[name], scale[name] = np.array(v), "mm", 1e3
    where = (f"at sleeper {sleeper}" if sleeper is not None else
             "over each case's loaded span (the sleeper ends every wheelset passed fully, span_from to span_to)")
    note = "".join(f"; {label} not evaluated: {why}" for label, why in skipped.items())
    title = f"Settlement {kind.replace('_', ' ')} {where}{note}"
    return case_table(title, ok, pos, params, cols, units, scale, by, reduce=np.nanmean, how="mean")


def laws_and_traffic(scenario_text: str, name: str, summary: RunSummary, laws: list[str] | None,
                     default: tuple[str, ...] | None = None, runs: TrafficRuns | None = None
                     ) -> tuple[list[LawUse] | None, Traffic | None]:
    """The settlement laws and traffic a table or plot of a stored run uses: the laws
    named (``laws``), else the stored scenario's settlement block, else ``default``; the
    traffic of the stored block (None without one), a MixRuns when its items name
    vehicles of their own, whose runs ``runs`` holds. ``name`` names the file in
    messages; InputError for an unknown law or bad coefficients, and for a traffic mix
    without its runs (a study case, a settle file)."""
    from vtirun.config import load
    from vtirun.config.schema import Law
    from vtirun.errors import InputError, ScenarioError
    from vtirun.settlement.laws import UnknownLawError
    from vtirun.settlement.rates import resolve

    try:
        block = load.loads(scenario_text, name)[0].settlement
    except ScenarioError:  # a stored scenario this version no longer accepts: no block
        block = None
    specs = ([Law(name=n) for n in laws] if laws else block.laws if block else
             [Law(name=n) for n in default] if default else None)
    try:
        uses = resolve(specs) if specs else None
        traffic = _traffic(block, summary, runs, name) if block else None
    except (UnknownLawError, ValueError) as exc:
        raise InputError(f"{name}: {exc.args[0] if exc.args else exc}") from None
    return uses, traffic


def _traffic(block, summary: RunSummary, runs: TrafficRuns | None, name: str) -> Traffic:
    """The stored block's traffic: summed, or a mix with the runs of its vehicle types."""
    from vtirun.errors import InputError
    from vtirun.settlement.traffic import combine, mix_of

    if all(it.vehicle is None for it in block.traffic):
        return combine(block.traffic, axle_load(summary))
    if runs is None:
        raise InputError(f"{name}: settlement.traffic names vehicles of its own, and this file does not hold their "
                         "runs (`vtirun simulate`, `vtirun sweep` and `vtirun settle` store them; this file was "
                         "written before they did): the settlement of the mix is not available from it")
    mix = mix_of(block.traffic, runs.of_item, runs.names, [axle_load(r) for r in (summary, *runs.summaries)])
    return MixRuns(mix.passes_per_day, mix.tonnes_per_day, mix.parts, mix.names, runs.summaries)


def case_percentiles(values: np.ndarray, q) -> np.ndarray:
    """Percentiles ``q`` (n_q,) [%] over the cases (axis 0) of ``values`` (n_cases, n),
    ignoring NaN: (n_q, n), NaN where no case has a value (linear interpolation between
    order statistics, numpy's default)."""
    values = np.asarray(values, float)
    out = np.full((len(q), values.shape[1]), np.nan)
    some = np.isfinite(values).any(axis=0)
    if some.any():
        out[:, some] = np.nanpercentile(values[:, some], q, axis=0)
    return out


def neighbour_difference(settlement: np.ndarray) -> np.ndarray:
    """|S(s + 1) - S(s)| of neighbouring sleepers on each side: (..., 2 n_s) ordered [s0 left,
    s0 right, ...] -> (..., 2 (n_s - 1)) ordered [pair 0 left, pair 0 right, ...] [m]."""
    s = np.asarray(settlement, float)
    pairs = s.reshape(s.shape[:-1] + (-1, 2))
    return np.abs(np.diff(pairs, axis=-2)).reshape(s.shape[:-1] + (-1,))


def percentile_tables(ids, status, params, summaries: dict[str, RunSummary], uses: list[LawUse],
                      traffic: StudyTraffic, q: tuple[float, ...]) -> list[Table]:
    """Across a study's finished cases (e.g. the samples of a random trackbed field): the
    percentiles ``q`` [%] of each law's settlement per sleeper end, and of the differential
    settlement |S(s + 1) - S(s)| between neighbouring sleepers on each side."""
    ok, _ = ok_cases(ids, status, params)
    kind = "per_100_days" if traffic else "per_1e6_passes"
    first = summaries[ok[0]]
    n_s = first.sleeper_x.size
    sides = np.tile(np.array(first.side_names(), dtype=object), n_s)
    ends: dict[str, np.ndarray] = {"sleeper": np.repeat(np.arange(n_s), 2), "x": np.repeat(first.sleeper_x, 2),
                                   "side": sides}
    pairs: dict[str, np.ndarray] = {"sleeper": np.repeat(np.arange(n_s - 1), 2),
                                    "next": np.repeat(np.arange(1, n_s), 2), "side": sides[:-2]}
    units, scale = {"x": "m"}, {}
    skipped = []
    for use in uses:
        try:
            vals = np.array([rates(summaries[i], use, _of_case(traffic, i))[kind] for i in ok])
        except ValueError as exc:  # e.g. a force ratio without a static load
            skipped.append(f"{use.label}: {exc}")
            continue
        for table, data in ((ends, vals), (pairs, neighbour_difference(vals))):
            for p, v in zip(q, case_percentiles(data, q)):
                name = f"{use.label} P{p:g}"
                table[name], units[name], scale[name] = v, "mm", 1e3
    note = f"; not evaluated: {'; '.join(skipped)}" if skipped else ""
    what = f"{kind.replace('_', ' ')} across {len(ok)} cases, percentiles {', '.join(f'P{p:g}' for p in q)}"
    span = "over each case's loaded span (blank: an end no case loaded fully)"
    return [Table(f"Settlement {what}, per sleeper end {span}{note}", ends, units, scale),
            Table(f"Differential settlement |S(s+1) - S(s)| between neighbouring sleepers on each side, {what} "
                  f"{span}{note}", pairs, units, scale)]
