"""Solution -> Result: what a run's histories mean for the track. The contact force
filtered for P2, the P1/P2 impacts, the sleeper-end envelopes with the static ballast
force, the trackbed springs' and beam bearers' extremes, and (3-D) the contact's
damage indicators and the jumps of the contact point."""

from __future__ import annotations

import warnings

import numpy as np

from vtirun import __version__
from vtirun.build import Prepared
from vtirun.config.schema import Scenario
from vtirun.contact import damage
from vtirun.linalg import banded
from vtirun.post.impact import impact, lowpass_at
from vtirun.result import Result
from vtirun.solver import contact3d
from vtirun.solver.coupled import Solution, wheel_positions
from vtirun.solver.static import quasi_static_envelope


def static_ballast_envelope(p, sol: Solution, spacing: float = 0.01) -> np.ndarray:
    """F_b,stat per sleeper end (2 n_s,) [N]: the largest ballast force under the static
    wheel loads moved along the run's path in steps of ``spacing`` [m]."""
    tr, vm = p.track, p.vehicle
    every = max(1, int(round(spacing / (p.speed * p.newmark.dt)))) if p.speed > 0 else p.n_steps + 1
    # every-th step of the fine time step (of a multi-rate run too, whose steps vary)
    x = wheel_positions(p, np.arange(0, p.n_steps + 1, every) * p.newmark.dt)
    idx, coef = tr.sleeper_end_map()
    fac = sol.static_factor if sol.static_factor is not None else banded.factorize(tr.stiffness)
    return quasi_static_envelope(
        fac, idx, coef, tr.bed_k.ravel(),
        tr.contact_vectors, vm.wheel_rail, x,
        sol.static_force if p.applied is None else p.applied_static)


def postprocess(sc: Scenario, prep: Prepared, sol: Solution, text: str) -> Result:
    out = sc.output
    p = prep.problem
    dt = p.newmark.dt
    filtered = lowpass_at(sol.time, sol.contact_force, dt, out.filter_cutoff)
    rows = []
    contact = contact_histories(sol, sc.contact.shear_yield) if sol.contact is not None else None
    for w in range(p.vehicle.n_wheels):
        x0 = p.start_x + p.vehicle.wheel_x[w]
        events = prep.irregularity.events(int(p.vehicle.wheel_rail[w]))
        if contact is not None and events:
            # the wheel's own transfer: the jump of its contact nearest the crossing's (from the
            # table, for a centred wheelset), which moves with the wheelset's lateral position
            jumps = np.array(contact_jumps(sol.wheel_x[:, w], contact["y_rail"][:, w]))
            events = [float(jumps[np.argmin(np.abs(jumps - e))]) if jumps.size and np.min(np.abs(jumps - e)) < 0.3
                      else e for e in events]
        for xe in events:
            t_e = (xe - x0) / p.speed
            if 0.0 <= t_e <= sol.time[-1]:
                imp = impact(sol.time, sol.contact_force[:, w], filtered[:, w], t_e, out.p1_window, out.p2_window)
                rows.append((w, xe, imp.p1, imp.t_p1, imp.p2, imp.t_p2))
                if np.isnan(imp.p2):
                    short = (t_e + max(out.p1_window, out.p2_window) - sol.time[-1]) * p.speed
                    warnings.warn(f"the impact at x = {xe:.3f} m under wheel {w} is not fully evaluated (P1/P2 "
                                  f"blank): the run ends within its window; run {short:.3f} m further", RuntimeWarning,
                                  stacklevel=2)
    cols = np.array(rows, float).reshape(-1, 6)
    peak = float(np.max(sol.contact_force, initial=0.0))
    if p.applied is None and peak > SUSPECT * float(np.max(sol.static_force)):
        warnings.warn(f"the largest contact force, {peak / 1e3:.4g} kN, is {peak / np.max(sol.static_force):.0f} times "
                      "the static wheel load: check the irregularity (its units and scale) and the contact parameters",
                      RuntimeWarning, stacklevel=2)
    ends = {**sol.envelope, "static_ballast_force": static_ballast_envelope(p, sol),
            "trackbed_stiffness": p.track.bed_k.ravel().copy()}
    hist = out.histories
    empty = np.zeros((0, sol.end_z.shape[1]))
    pads = pad_forces(p.track, sol)
    return Result(
        name=sc.name, scenario_yaml=text, version=__version__, six_foot_side=sc.track.six_foot_side,
        filter_cutoff=out.filter_cutoff, time=sol.time, wheel_x=sol.wheel_x, contact_force=sol.contact_force,
        contact_force_filtered=filtered, wheel_z=sol.wheel_z, rail_z=sol.rail_z, irregularity=sol.irregularity,
        wheel_rail=p.vehicle.wheel_rail, wheel_set=p.vehicle.wheel_set, static_wheel_load=sol.static_force,
        sleeper_x=p.track.sleeper_x, impact_wheel=cols[:, 0].astype(np.int64), impact_x=cols[:, 1],
        p1=cols[:, 2], t_p1=cols[:, 3], p2=cols[:, 4], t_p2=cols[:, 5],
        envelopes=ends, pad_force_max=pads["pad_force_max"], baseplate_pad_force_max=pads["baseplate_pad_force_max"],
        time_hist=sol.time_hist if hist else np.zeros(0),
        end_z=sol.end_z if hist else empty, ballast_force=sol.ballast_force if hist else empty,
        pad_force=pads["pad_force"] if hist else empty, iterations=sol.iterations, timing=sol.timing,
        baseplate_pad_force=(pads["baseplate_pad_force"] if hist or pads["baseplate_pad_force"] is None
                             else empty),
        supports=support_summary(p.track, sol), bearers=bearer_summary(p.track, sol),
        contact=contact if hist else None,
        contact_summary=None if contact is None else contact_summary(contact),
        lead_in=p.lead_in, lead_in_time=p.lead_in_steps * dt,
        loaded_span=p.loaded_span(),
    )


def pad_forces(tr, sol: Solution) -> dict:
    """The kernel's pad forces [N] split into the rail pads' (2 n_s columns) and, with
    baseplates, the baseplate pads' per seat (2 n_s columns, NaN at a direct fixing):
    pad_force (n_h, 2 n_s), pad_force_max (2 n_s,), baseplate_pad_force (n_h, 2 n_s)
    and baseplate_pad_force_max (2 n_s,) (None without baseplates)."""
    bp = tr.baseplates
    if not bp.size:
        return {"pad_force": sol.pad_force, "pad_force_max": sol.pad_force_max, "baseplate_pad_force": None,
                "baseplate_pad_force_max": None}
    n = 2 * tr.sleeper_x.size
    hist = np.full(sol.pad_force[:, :n].shape, np.nan)
    hist[:, bp.seat] = sol.pad_force[:, n:]
    top = np.full(n, np.nan)
    top[bp.seat] = sol.pad_force_max[n:]
    return {"pad_force": sol.pad_force[:, :n], "pad_force_max": sol.pad_force_max[:n], "baseplate_pad_force": hist,
            "baseplate_pad_force_max": top}


#: a contact force this many times the static wheel load is suspect (measured P1 on
#: crossings and severe dipped joints reaches 3-6 times): it is warned about
SUSPECT = 10.0

#: a contact moving this far [m] sideways within JUMP_LENGTH of travel has moved to
#: another running surface (the table interpolates the jump over one table interval)
JUMP = 0.01
JUMP_LENGTH = 0.05


def contact_jumps(x: np.ndarray, y_rail: np.ndarray) -> list[float]:
    """Positions [m] where the contact on the rail jumps sideways by more than JUMP
    within JUMP_LENGTH of travel, one per transfer (where the fastest change starts).
    x (n_t,) increasing, y_rail (n_t,) [m]."""
    j = np.searchsorted(x, x + JUMP_LENGTH)
    ok = j < x.size
    d = np.zeros(x.size)
    d[ok] = np.abs(y_rail[j[ok]] - y_rail[ok])
    big = d > JUMP
    out: list[float] = []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], big.astype(int), [0]))))
    step = np.abs(np.diff(y_rail, append=y_rail[-1]))
    for a, b in zip(edges[::2], edges[1::2]):
        # the table spreads the jump evenly over one of its intervals: its first step is
        # where the new running surface starts to carry
        hi = min(int(j[b - 1]) if b - 1 < j.size else x.size, x.size)
        i = a + int(np.argmax(step[a:hi]))
        out.append(float(x[i]))
    return out


def contact_histories(sol: Solution, shear_yield: float) -> dict[str, np.ndarray]:
    """The 3-D contact outputs by name (n_t, n_w), with the rail damage indicators
    of Appendix A: T-gamma [N] (Eq. 10.1), the WLRM RCF damage index per pass [-]
    and the surface fatigue index [-] (Eq. 10.3) for the shear yield stress [Pa]."""
    assert sol.contact is not None  # a run with 3-D contact stores it
    c = {name: sol.contact[:, :, q] for q, name in enumerate(contact3d.OUTPUTS)}
    c["t_gamma"] = damage.t_gamma(c["longitudinal_force"], c["lateral_creep_force"], c["spin_moment"],
                                  c["longitudinal_creepage"], c["lateral_creepage"], c["spin"])
    c["rcf_damage"] = damage.wlrm_rcf_damage(c["t_gamma"])
    c["fatigue_index"] = damage.surface_fatigue_index(c["longitudinal_force"], c["lateral_creep_force"],
                                                      c["normal_force"], c["semi_axis_a"], c["semi_axis_b"],
                                                      shear_yield)
    return c


def contact_summary(c: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per wheel (n_w,): the extremes of the 3-D contact over the run."""
    n_w = c["normal_force"].shape[1]
    radius = c["rolling_radius"].reshape(len(c["rolling_radius"]), n_w // 2, 2)
    dr = np.repeat(np.abs(radius[:, :, 1] - radius[:, :, 0]).max(axis=0), 2)
    return {"max_normal_force": c["normal_force"].max(axis=0),
            "max_lateral_force": np.abs(c["lateral_force"]).max(axis=0),
            "max_peak_pressure": c["peak_pressure"].max(axis=0),
            "max_t_gamma": c["t_gamma"].max(axis=0),
            "max_rcf_damage": c["rcf_damage"].max(axis=0),
            "max_fatigue_index": c["fatigue_index"].max(axis=0),
            "max_radius_difference": dr,
            "min_y_rail": c["y_rail"].min(axis=0), "max_y_rail": c["y_rail"].max(axis=0),
            "max_wheelset_y": np.abs(c["wheelset_y"]).max(axis=0)}


def support_summary(tr, sol: Solution) -> dict[str, np.ndarray]:
    """Per trackbed spring: where it is, whether it can lift, and its envelopes and events."""
    sup, nl = tr.supports, sol.nonlinear_springs
    n = sup.k.size
    assert sol.support_envelope is not None  # every run stores the support envelopes
    out = {"sleeper": sup.end // 2, "side": sup.end % 2, "y": sup.y, "nonlinear": np.zeros(n, np.int64),
           "gap": sup.gap, "preload": np.zeros(n), **sol.support_envelope,
           "lift_offs": np.zeros(n, np.int64), "gap_closures": np.zeros(n, np.int64),
           "first_closure_time": np.full(n, np.nan)}
    if nl is not None and nl.size:
        ev = sol.support_events
        assert ev is not None  # stored whenever there are nonlinear springs
        out["nonlinear"][nl.sup] = 1
        out["preload"][nl.sup] = nl.p0
        out["lift_offs"][nl.sup] = ev[:, 0]
        out["gap_closures"][nl.sup] = ev[:, 1]
        out["first_closure_time"][nl.sup] = np.where(ev[:, 2] >= 0, sol.time[np.maximum(ev[:, 2], 0)], np.nan)
    return out


def bearer_summary(tr, sol: Solution) -> dict[str, np.ndarray] | None:
    """Envelopes of the beam bearers' node deflections and element moments and stresses."""
    n_bn, n_be = tr.bearer_dof.shape[0], tr.bearer_elements.shape[0]
    if n_bn == 0:
        return None
    env = sol.bearer_envelope
    assert env is not None  # stored whenever there are bearers
    el = np.flatnonzero(np.diff(tr.bearer_sleeper) == 0)
    return {"node_sleeper": tr.bearer_sleeper, "node_y": tr.bearer_y,
            "max_deflection": env[0, :n_bn], "min_deflection": env[1, :n_bn],
            "element_sleeper": tr.bearer_sleeper[el], "element_y": 0.5 * (tr.bearer_y[el] + tr.bearer_y[el + 1]),
            "max_moment": env[0, n_bn:n_bn + n_be], "min_moment": env[1, n_bn:n_bn + n_be],
            "max_stress": env[0, n_bn + n_be:], "min_stress": env[1, n_bn + n_be:]}
