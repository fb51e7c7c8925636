"""Long-term settlement of a scenario: the loop of vtirun.settlement.loop driven by VTI runs."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from typing import Any, Callable

import numpy as np

from vtirun import runner
from vtirun.build import Prepared
from vtirun.config.schema import Scenario
from vtirun.errors import InputError, NumericalFailure
from vtirun.linalg import banded
from vtirun.model import excitation, span
from vtirun.model.track import Z
from vtirun.post.settlement_table import axle_load as axle_of
from vtirun.result import RunSummary, TrafficRuns
from vtirun.settlement import loop, mix, rates, traffic
from vtirun.settlement.laws import ValidityWarning
from vtirun.settlement.traffic import mix_of


@dataclass(frozen=True)
class SettleResult:
    """Blocks of the loop, the traffic, the rail-top profiles (n_b + 1, 2, n_nodes) [m]
    at the nodes nodes_x (n_nodes,) [m] before each block and after the last, and
    the summary of the last VTI run (and of the other vehicle types' of a mix)."""

    blocks: list[loop.Block]
    traffic: traffic.Traffic
    nodes_x: np.ndarray
    profiles: np.ndarray
    sleeper_x: np.ndarray
    last: RunSummary
    law: str
    #: a traffic mix: the last block's runs of the other vehicle types (None: one type)
    last_types: TrafficRuns | None = None


def settled_state(track, fac: banded.BandedCholesky, settlement: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unloaded track whose trackbed springs have settled by ``settlement``
    (2 n_s,) [m]: the base of spring e moves down by s_e, i.e. a load k_e s_e on the
    sleeper end, carried through the pads and the rail bending.

    Returns the rail-top level (2, n_nodes) [m, down] and the change of each
    spring's static force k_e (z_e - s_e) (2 n_s,) [N]: negative where the
    neighbours' bending holds a sleeper up (a linear spring then pulls).
    """
    idx, coef = track.sleeper_end_map()
    f = np.zeros(track.ndof)
    k = track.bed_k.ravel()
    load = k * settlement
    for j in range(idx.shape[1]):
        keep = idx[:, j] >= 0
        np.add.at(f, idx[keep, j], load[keep] * coef[keep, j])
    u = fac.solve(f)
    dof = track.rail_dof[:, :, Z]
    z_end = np.where(idx >= 0, u[np.maximum(idx, 0)], 0.0)
    return np.where(dof >= 0, u[np.maximum(dof, 0)], 0.0), k * ((z_end * coef).sum(axis=1) - settlement)


def check_span(p, key: str) -> None:
    """InputError unless the run of ``p`` passes some sleeper fully: only those settle."""
    tr = p.track
    margin = p.influence_length
    if not span.in_span(tr.sleeper_x, p.loaded_span()).any():
        need = float(np.ptp(p.vehicle.wheel_x)) + p.lead_in + 2 * margin + float(np.median(np.diff(tr.sleeper_x)))
        raise InputError(f"{key}: the run passes no sleeper fully, so there is nothing to settle: every wheelset "
                         f"must run its lead-in ({p.lead_in:g} m) and an influence length ({margin:.2f} m) before a "
                         f"sleeper and past it; run at least {need:.2f} m")


#: a force-ratio law's settlement rate is not trusted where the settled track leaves an
#: end less than this share of its fresh static ballast force (it divides by that force)
UNLOADED_SHARE = 0.25


def _warn_unloaded(driver: rates.LawUse, sleeper_x: np.ndarray, keep: np.ndarray, static: np.ndarray,
                   fresh: np.ndarray, warned: set[int], sides: tuple[str, str]) -> None:
    """Warn once per sleeper end where the settled track has taken the static ballast
    force ``static`` (n_s, 2) [N] below UNLOADED_SHARE of the fresh track's ``fresh``,
    for a law that divides by it (F_max / F_stat) with ``static_force: settled``: its
    rate there grows without bound as the end hangs, far outside its calibration."""
    if "static_ballast_force" not in driver.info.inputs:
        return
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(fresh > 0.0, static / fresh, 1.0)
    for flat in np.flatnonzero(keep.ravel() & (share.ravel() < UNLOADED_SHARE)):
        if int(flat) in warned:
            continue
        warned.add(int(flat))
        s_, side = divmod(int(flat), 2)
        warnings.warn(ValidityWarning(
            f"{driver.label}: the settled track leaves sleeper {s_} ({sides[side]} end, "
            f"x = {sleeper_x[s_]:.2f} m) {share.ravel()[flat]:.0%} of its fresh static ballast force; the law "
            f"divides by that force, so its settlement rate there is extrapolated far beyond its calibration "
            "(settlement.long_term.static_force: fresh, a tamping trigger, settlement.long_term.tamping.trigger, "
            "or a law without the force ratio avoids it)"),
            stacklevel=2)


@dataclass(frozen=True)
class MixTypes:
    """A traffic mix's vehicle types beyond the modelled one, for :func:`settle`: their
    names (type 0 first), the type of each traffic item, and each type's scenario and
    prepared run (types 1..; the same track as the modelled vehicle's)."""

    names: tuple[str, ...]
    of_item: tuple[int, ...]
    runs: tuple[tuple[Scenario, Prepared], ...]


def _type_ends(sc: Scenario, prep: Prepared, prof: np.ndarray, d_force: np.ndarray, text: str | None,
               steps) -> tuple[RunSummary, dict[str, np.ndarray]]:
    """One vehicle type's VTI run on the settled rail-top ``prof`` (2, n_nodes) [m]: its
    summary and its sleeper-end outputs with the settled track's own force change."""
    p0, track = prep.problem, prep.problem.track
    comps = prep.irregularity.components + tuple(excitation.measured(r, track.nodes_x, prof[r]) for r in (0, 1))
    irr = excitation.Irregularity(comps)
    run = replace(prep, problem=replace(p0, irregularity=irr), irregularity=irr)
    summary = runner.run(sc, run, text, steps).summary()
    # the vehicle's forces come on top of the settled track's own redistribution
    ends = {**summary.envelopes,
            "max_ballast_force": summary.envelopes["max_ballast_force"] + d_force,
            "static_ballast_force": summary.envelopes["static_ballast_force"] + d_force}
    return summary, ends


def _start_types(runs, prof: np.ndarray, d_force: np.ndarray, jobs: int):
    """The other vehicle types' runs on the settled track (see :func:`_type_ends`): started
    on ``jobs`` loky workers (they run while the caller runs the modelled vehicle), or,
    with one job, run when the returned iterable is consumed."""
    if not runs:
        return []
    if jobs <= 1:
        return (_type_ends(s_, p_, prof, d_force, None, None) for s_, p_ in runs)
    from joblib import Parallel, delayed

    par = Parallel(n_jobs=min(jobs, len(runs)), backend="loky", inner_max_num_threads=1, return_as="generator")
    return par(delayed(_type_ends)(s_, p_, prof, d_force, None, None) for s_, p_ in runs)


def _mix_increment(driver: rates.LawUse, loaded: list[dict], loads: list[float], shares: np.ndarray, keep):
    """increment(N, dN) -> (n_e,) [m] of the traffic (one vehicle type, or a mix): each
    type carries ``shares`` of the N axle passes; S(N + dN) - S(N) of the combined
    settlement (vtirun.settlement.mix) with this block's outputs, exact for laws linear in N."""
    def total(n: float) -> np.ndarray:
        return mix.combined_settlement(driver, loaded, loads, list(shares * n))

    def increment(n: float, dn: float) -> np.ndarray:
        out = np.zeros(keep.size)
        out[keep] = total(n + dn) - total(n) if n > 0 else total(n + dn)
        return out

    return increment


def settle(sc: Scenario, prep: Prepared, text: str,
           progress: Callable[[float, float], None] | None = None,
           steps: Callable[[int, int], None] | None = None, types: MixTypes | None = None,
           jobs: int = 1) -> SettleResult:
    """Run the long-term loop of the scenario's settlement block (validated by prepare).
    progress(passes, target) after each block; steps(done, total) during each block's
    VTI run, in time steps. With ``types`` (a traffic mix) every block runs each vehicle
    type on the settled track (the other types on ``jobs`` loky workers while this
    process runs the modelled one; ``jobs`` 1: one after the other) and settles the ends
    all of them passed fully by the mix's combined settlement."""
    assert sc.settlement is not None
    block, lt = sc.settlement, sc.settlement.long_term
    driver = rates.resolve(block.laws[:1])[0]
    p0 = prep.problem
    key = "solver.distance" if sc.solver.distance is not None else "solver.duration"
    check_span(p0, key)
    axle = float(np.mean(p0.vehicle.axle_loads))
    if types is None:
        tr_ = traffic.combine(block.traffic, axle)
    else:
        for _, p in types.runs:
            check_span(p.problem, key)
        tr_ = mix_of(block.traffic, types.of_item, types.names,
                          [axle] + [float(np.mean(p.problem.vehicle.axle_loads)) for _, p in types.runs])
    track = p0.track
    fac = banded.factorize(track.stiffness)
    profiles: list[np.ndarray] = []
    last: dict[str, Any] = {}  # the last block's summary, and the other vehicle types'
    fresh: list[np.ndarray] = []  # the fresh track's static ballast force per end, from the first block
    hold_fresh = lt is not None and lt.static_force == "fresh"
    warned: set[int] = set()

    def vti(settlement: np.ndarray):
        prof, d_force = settled_state(track, fac, settlement)
        profiles.append(prof)
        pending = _start_types(types.runs if types else (), prof, d_force, jobs)
        summary, ends = _type_ends(sc, prep, prof, d_force, text, steps)
        last["summary"] = summary
        load = axle_of(summary)
        others = list(pending)
        last["others"] = tuple(o[0] for o in others)
        # only the ends every wheelset (of every vehicle type) passed fully settle: the
        # others saw part of a passage
        keep = np.logical_and.reduce([summary.loaded_ends()] + [o[0].loaded_ends() for o in others])
        if not keep.any():
            raise NumericalFailure(f"the VTI run passes no sleeper end fully ({summary.span_note()}): lengthen "
                                   "solver.distance so that the vehicle runs over the part of the track to settle")
        if not fresh:  # the first block runs the fresh track
            fresh.extend(np.asarray(e["static_ballast_force"]).copy() for e in [ends] + [o[1] for o in others])
        if hold_fresh:
            ends = {**ends, "static_ballast_force": fresh[0]}
            others = [(o[0], {**o[1], "static_ballast_force": f}) for o, f in zip(others, fresh[1:])]
        else:
            _warn_unloaded(driver, track.sleeper_x, keep, np.asarray(ends["static_ballast_force"]), fresh[0],
                           warned, summary.side_names())
        loaded = {k: np.asarray(v)[keep] for k, v in ends.items()}

        shares = (np.array([p.passes_per_day for p in tr_.parts]) / tr_.passes_per_day
                  if isinstance(tr_, traffic.Mix) else np.ones(1))
        increment = _mix_increment(driver, [loaded] + [{k: np.asarray(v)[keep] for k, v in o[1].items()}
                                                       for o in others],
                                   [load] + [axle_of(o[0]) for o in others], shares, keep)

        outputs = {"max_contact_force": float(summary.max_raw.max()),
                   "max_filtered_force": float(summary.max_filtered.max()),
                   "max_ballast_force": float(loaded["max_ballast_force"].max()),
                   "max_displacement": float(loaded["max_displacement"].max())}
        return increment, outputs

    assert lt is not None  # the caller checks there is a long_term block
    settings = loop.LoopSettings(
        target_passes=tr_.passes(days=lt.target_days or 0.0, mgt=lt.target_mgt or 0.0),
        first_passes=tr_.passes(mgt=lt.first_block_mgt), max_increment=lt.max_increment, growth=lt.growth,
        tamp_trigger=lt.tamping.trigger if lt.tamping else None,
        tamp_residual=lt.tamping.residual if lt.tamping else 0.2)
    blocks = loop.run_loop(settings, 2 * track.sleeper_x.size, vti, progress)
    profiles.append(settled_state(track, fac, blocks[-1].settlement)[0])
    runs = TrafficRuns(types.names, types.of_item, last["others"]) if types is not None else None
    return SettleResult(blocks, tr_, track.nodes_x, np.array(profiles), track.sleeper_x, last["summary"],
                        driver.label, runs)
