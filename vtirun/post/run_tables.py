"""The tables of a run's summary (``vtirun summary``, ``report``, ``table forces``):
one function per table, each taking a :class:`~vtirun.result.RunSummary` and giving a
:class:`~vtirun.post.table.Table` with display units."""

from __future__ import annotations

import numpy as np

from vtirun.post.table import Table
from vtirun.result import RunSummary


def wheel_table(s: RunSummary) -> Table:
    """Per wheel: its static load and the largest and smallest contact force after the lead-in."""
    n_w = s.wheel_rail.size
    rail = np.array(["left", "right"])[s.wheel_rail]
    cols = {
        "wheel": np.arange(n_w), "wheelset": s.wheel_set, "rail": rail,
        "static": s.static_wheel_load,
        "max_raw": s.max_raw, "max_filtered": s.max_filtered, "min_filtered": s.min_filtered,
    }
    units = {"static": "kN", "max_raw": "kN", "max_filtered": "kN", "min_filtered": "kN"}
    where = f" after the {s.lead_in:g} m lead-in" if s.lead_in > 0 else ""
    return Table(f"Contact force per wheel{where}", cols, units, {k: 1e-3 for k in units}, legend=(
        f"static: the static wheel load; max_raw: the largest contact force as computed; max_filtered, "
        f"min_filtered: the extremes after the {s.filter_cutoff:g} Hz low-pass (the load the trackbed feels; below "
        "zero only where the filter rings after the raw force dropped to zero, the wheel off the rail)."))


def support_table(s: RunSummary) -> Table:
    """The trackbed springs that can lift off or hang over a gap, with their events."""
    sp_ = s.supports or {}
    pick = np.flatnonzero(sp_.get("nonlinear", np.zeros(0)) > 0)
    names = np.array(s.side_names())
    cols = {"sleeper": sp_["sleeper"][pick] if pick.size else pick,
            "side": names[sp_["side"][pick]] if pick.size else np.array([], str),
            **{k: sp_[k][pick] if pick.size else np.zeros(0) for k in
               ("y", "gap", "preload", "max_compression", "max_force", "min_force", "lift_offs", "gap_closures",
                "first_closure_time")}}
    units = {"y": "m", "gap": "mm", "preload": "kN", "max_compression": "mm", "max_force": "kN",
             "min_force": "kN", "lift_offs": "1", "gap_closures": "1", "first_closure_time": "ms"}
    scale = {"gap": 1e3, "preload": 1e-3, "max_compression": 1e3, "max_force": 1e-3, "min_force": 1e-3,
             "first_closure_time": 1e3}
    return Table("Tensionless and voided trackbed springs (force relative to rest)", cols, units, scale,
                 "the run's trackbed springs are all linear (the scenario's track.trackbed has neither "
                 "tensionless: true nor voids)", legend=(
                     "y: the spring's lateral position on the sleeper, from the track centreline, + to the right; "
                     "compression + down; lift_offs, gap_closures: counts over the run; first_closure_time: "
                     "from the start of the run."), index=2)


def bearer_table(s: RunSummary) -> Table:
    """Per beam bearer: the largest deflection, bending moments and stresses."""
    b = s.bearers or {}
    ns = np.unique(b.get("node_sleeper", np.zeros(0, int)))

    def per(key, arr, fn):
        return np.array([fn(arr[b[key] == s]) for s in ns]) if ns.size else np.zeros(0)

    cols = {"sleeper": ns, "x": s.sleeper_x[ns] if ns.size else np.zeros(0),
            "max_deflection": per("node_sleeper", b.get("max_deflection"), np.max),
            "max_sagging": per("element_sleeper", b.get("max_moment"), np.max),
            "max_hogging": per("element_sleeper", b.get("min_moment"), lambda a: -np.min(a)),
            "max_tension": per("element_sleeper", b.get("max_stress"), np.max),
            "max_compression": per("element_sleeper", b.get("min_stress"), lambda a: -np.min(a))}
    units = {"x": "m", "max_deflection": "mm", "max_sagging": "kN*m", "max_hogging": "kN*m",
             "max_tension": "MPa", "max_compression": "MPa"}
    scale = {"max_deflection": 1e3, "max_sagging": 1e-3, "max_hogging": 1e-3, "max_tension": 1e-6,
             "max_compression": 1e-6}
    return Table("Beam bearers: maxima over the run (bottom-fibre stress, tension positive)", cols, units, scale,
                 "the run's track has no beam bearers (every sleeper is rigid)")


def contact_table(s: RunSummary) -> Table:
    """Per wheel: the 3-D contact's extremes and the rail damage indicators."""
    c = s.contact_summary or {}
    n = s.wheel_rail.size if c else 0
    rail = np.array(["left", "right"])[s.wheel_rail] if n else np.array([], str)
    cols = {"wheel": np.arange(n), "rail": rail,
            **{k: c.get(k, np.zeros(0)) for k in ("max_normal_force", "max_lateral_force", "max_peak_pressure",
                                                 "max_t_gamma", "max_rcf_damage", "max_fatigue_index",
                                                 "max_radius_difference", "min_y_rail", "max_y_rail")}}
    units = {"max_normal_force": "kN", "max_lateral_force": "kN", "max_peak_pressure": "MPa",
             "max_t_gamma": "N", "max_rcf_damage": "1", "max_fatigue_index": "1", "max_radius_difference": "mm",
             "min_y_rail": "mm", "max_y_rail": "mm"}
    scale = {"max_normal_force": 1e-3, "max_lateral_force": 1e-3, "max_peak_pressure": 1e-6,
             "max_radius_difference": 1e3, "min_y_rail": 1e3, "max_y_rail": 1e3}
    legend = ("t_gamma: T gamma, the creep force times the creepage, the energy dissipated in the contact "
              "per metre rolled (N = J/m), the input of wear and RCF models; rcf_damage: the rolling contact "
              "fatigue damage per pass of the WLRM damage function (dimensionless; 1 = a crack initiates); "
              "fatigue_index: the surface fatigue index FI_surf = mu - 2 pi a b k / (3 N) (>= 0: ratchetting, "
              "surface cracks grow); radius_difference: the rolling radius difference of the wheelset's two "
              "wheels; y_rail: the contact point's lateral position in the track frame, from the track "
              "centreline, + to the right (a left-rail contact is negative).")
    return Table("Wheel-rail contact (3-D): maxima over the run", cols, units, scale,
                 "the run used the vertical contact model (Hertz, no creep); the 3-D contact and its damage "
                 "indicators need contact.model: profiles in the scenario", legend=legend)


def impact_table(s: RunSummary) -> Table:
    """Per (wheel, impact event): P1 and P2, their times and their ratio to the static load."""
    rail = np.array(["left", "right"])[s.wheel_rail[s.impact_wheel]] if s.impact_wheel.size else np.array([], str)
    cols = {"wheel": s.impact_wheel, "rail": rail, "event_x": s.impact_x,
            "P1": s.p1, "t_P1": s.t_p1, "P2": s.p2, "t_P2": s.t_p2,
            "P1/static": s.p1 / s.static_wheel_load[s.impact_wheel],
            "P2/static": s.p2 / s.static_wheel_load[s.impact_wheel]}
    units = {"event_x": "m", "P1": "kN", "t_P1": "ms", "P2": "kN", "t_P2": "ms", "P1/static": "1", "P2/static": "1"}
    scale = {"P1": 1e-3, "P2": 1e-3, "t_P1": 1e3, "t_P2": 1e3}
    blank = " (blank: the run ends within the event's window)" if np.isnan(s.p2).any() else ""
    return Table(f"P1/P2 impact forces (P2 low-pass {s.filter_cutoff:g} Hz){blank}", cols, units, scale,
                 "the run's irregularity has no crossing or dipped joint, so no wheel met an impact", legend=(
                     "event_x: where the wheel meets the joint or the crossing transfer, in the scenario's x; "
                     "P1: the largest unfiltered force in the P1 window after it (the wheel against the rail "
                     f"mass), P2: the largest force after the {s.filter_cutoff:g} Hz low-pass in the P2 window "
                     "(wheel, rail and sleepers on the trackbed); t_P1, t_P2: their times after the wheel meets "
                     "the event; P/static: over the static wheel load."))


def sleeper_table(s: RunSummary, every: bool = True) -> Table:
    """Per sleeper end: the envelopes (displacement, velocity, acceleration, ballast force,
    energy and power) and whether the end is in the loaded span; every end, or (``every``
    False) those of the loaded span, where the envelopes are the run's result (when it has any)."""
    n_s = s.sleeper_x.size
    names = np.array(s.side_names())
    e = s.envelopes
    keep = np.ones(2 * n_s, bool) if every or not s.loaded_ends().any() else s.loaded_ends()
    cols = {"sleeper": np.repeat(np.arange(n_s), 2), "x": np.repeat(s.sleeper_x, 2),
            "side": np.tile(names, n_s),
            "displacement": e["max_displacement"], "velocity": e["max_velocity"],
            "acceleration": e["max_acceleration"], "ballast_force": e["max_ballast_force"],
            "ballast_energy": e["max_ballast_energy"], "dissipated": e["dissipated_energy"],
            "ballast_power": e["max_ballast_power"],
            "loaded": np.where(s.loaded_ends(), "yes", "no").astype(object)}
    cols = {k: np.asarray(v)[keep] for k, v in cols.items()}
    units = {"x": "m", "displacement": "mm", "velocity": "mm/s", "acceleration": "m/s^2",
             "ballast_force": "kN", "ballast_energy": "J", "dissipated": "J", "ballast_power": "W"}
    scale = {"displacement": 1e3, "velocity": 1e3, "ballast_force": 1e-3}
    which = "" if keep.all() else f"; shown: these {int(keep.sum())} of {keep.size} ends (--all: every end)"
    return Table(f"Sleeper ends: maxima over the run ({s.span_note()}){which}", cols, units, scale, legend=(
        "x: the scenario's coordinate of the sleeper; displacement, velocity and acceleration of the sleeper end, "
        "+ down; ballast_force: the trackbed spring-damper force (+ compression), ballast_energy its largest "
        "F z, dissipated: the energy dissipated in its damper over the run, ballast_power: the largest F dz/dt."),
        index=3)


def seat_table(s: RunSummary, every: bool = True) -> Table:
    """Per rail seat: the largest rail-pad force and, on an indirect fixing, the largest
    baseplate-pad force (blank at a direct seat); every seat, or (``every`` False) those
    of the loaded span."""
    n_s = s.sleeper_x.size
    keep = np.ones(2 * n_s, bool) if every or not s.loaded_ends().any() else s.loaded_ends()
    cols = {"sleeper": np.repeat(np.arange(n_s), 2), "x": np.repeat(s.sleeper_x, 2),
            "rail": np.tile(np.array(["left", "right"], dtype=object), n_s), "rail_pad": s.pad_force_max}
    if s.baseplate_pad_force_max is not None:
        cols["baseplate_pad"] = s.baseplate_pad_force_max
    cols = {k: np.asarray(v)[keep] for k, v in cols.items()}
    units = {"x": "m", "rail_pad": "kN", "baseplate_pad": "kN"}
    which = "" if keep.all() else f"; shown: these {int(keep.sum())} of {keep.size} seats (--all: every seat)"
    return Table(f"Rail seats: largest pad forces over the run ({s.span_note()}){which}", cols, units,
                 {"rail_pad": 1e-3, "baseplate_pad": 1e-3}, legend=(
                     "rail_pad: the rail pad's force (+ compression), on the sleeper's seat (direct fixing) or on the "
                     "baseplate (indirect); baseplate_pad: the baseplate pad's, on the seat (blank: a direct seat)."),
                 index=3)


#: name (as ``vtirun summary --table``) -> the function that builds it
TABLES = {"wheels": wheel_table, "impacts": impact_table, "sleepers": sleeper_table,
          "supports": support_table, "bearers": bearer_table, "contact": contact_table, "seats": seat_table}


def applicable(s: RunSummary) -> list[str]:
    """The names of the tables that apply to a run: wheels, impacts and sleepers always;
    seats (with baseplates), supports, bearers and contact where the run has them."""
    return ["wheels", "impacts", "sleepers"] + (["seats"] if s.baseplate_pad_force_max is not None else []) + (
        ["supports"] if s.supports is not None and s.supports["nonlinear"].any() else []) + (
        ["bearers"] if s.bearers is not None else []) + (
        ["contact"] if s.contact_summary is not None else [])


def run_tables(s: RunSummary, names: list[str] | None = None, every: bool = True) -> list[Table]:
    """The named tables of a run, or (``names`` None) every table that applies to it
    (:func:`applicable`); ``every`` False: the sleeper table of the loaded span only."""
    per_end = {"sleepers": sleeper_table, "seats": seat_table}
    return [per_end[n](s, every) if n in per_end else TABLES[n](s)
            for n in (applicable(s) if names is None else names)]
