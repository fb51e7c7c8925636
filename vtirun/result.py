"""The result of one run: the contract between the numerics and the I/O layer."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from vtirun.post.table import Table
from vtirun.solver.contact_outputs import OUTPUT_UNITS, OUTPUTS

#: unit of every array field, as written to HDF5
UNITS = {
    "time": "s", "wheel_x": "m", "contact_force": "N", "contact_force_filtered": "N",
    "wheel_z": "m", "rail_z": "m", "irregularity": "m", "static_wheel_load": "N",
    "wheel_rail": "", "wheel_set": "", "sleeper_x": "m",
    "time_hist": "s", "end_z": "m", "ballast_force": "N", "pad_force": "N",
    "impact_wheel": "", "impact_x": "m", "p1": "N", "t_p1": "s", "p2": "N", "t_p2": "s",
    "max_displacement": "m", "max_velocity": "m/s", "max_acceleration": "m/s^2",
    "max_ballast_force": "N", "max_ballast_energy": "J", "dissipated_energy": "J",
    "pad_force_max": "N", "iterations": "", "max_raw": "N", "max_filtered": "N", "min_filtered": "N",
    "static_ballast_force": "N", "trackbed_stiffness": "N/m", "max_ballast_power": "W",
    # trackbed springs and beam bearers
    "sleeper": "", "side": "", "y": "m", "nonlinear": "", "gap": "m", "preload": "N",
    "max_compression": "m", "min_compression": "m", "max_force": "N", "min_force": "N",
    "lift_offs": "", "gap_closures": "", "first_closure_time": "s",
    "node_sleeper": "", "node_y": "m", "max_deflection": "m", "min_deflection": "m",
    "element_sleeper": "", "element_y": "m", "max_moment": "N*m", "min_moment": "N*m",
    "max_stress": "Pa", "min_stress": "Pa",
    # 3-D contact summary and histories
    "max_normal_force": "N", "max_lateral_force": "N", "max_peak_pressure": "Pa", "max_t_gamma": "N",
    "max_rcf_damage": "", "max_fatigue_index": "", "max_radius_difference": "m", "min_y_rail": "m",
    "max_y_rail": "m", "max_wheelset_y": "m", "t_gamma": "N", "rcf_damage": "", "fatigue_index": "",
    # what the summaries cover
    "lead_in": "m", "lead_in_time": "s", "loaded_span": "m",
    **dict(zip(OUTPUTS, OUTPUT_UNITS)),
}


@dataclass(frozen=True)
class RunSummary:
    """What a study keeps of a run: per-wheel force statistics, impacts and the
    sleeper-end envelopes. Shapes as in :class:`Result`; wheel maxima (n_w,) [N]."""

    name: str
    six_foot_side: str
    filter_cutoff: float
    wheel_rail: np.ndarray
    wheel_set: np.ndarray
    static_wheel_load: np.ndarray
    max_raw: np.ndarray
    max_filtered: np.ndarray
    min_filtered: np.ndarray
    sleeper_x: np.ndarray
    impact_wheel: np.ndarray
    impact_x: np.ndarray
    p1: np.ndarray
    t_p1: np.ndarray
    p2: np.ndarray
    t_p2: np.ndarray
    envelopes: dict[str, np.ndarray]
    pad_force_max: np.ndarray
    #: per trackbed spring (n_sup,): sleeper, side (0 left, 1 right), y, nonlinear,
    #: gap, preload, envelopes, lift-offs, gap closures, first closure time (NaN: none)
    supports: dict[str, np.ndarray] | None = field(default=None, kw_only=True)
    #: beam bearers: per node (n_bn,) node_sleeper, node_y, max/min_deflection; per
    #: element (n_be,) element_sleeper, element_y, max/min_moment, max/min_stress
    bearers: dict[str, np.ndarray] | None = field(default=None, kw_only=True)
    #: 3-D contact, per wheel (n_w,): extremes over the run (see runner.contact_summary)
    contact_summary: dict[str, np.ndarray] | None = field(default=None, kw_only=True)
    #: distance [m] and time [s] of the lead-in over which the irregularity ramps in:
    #: the force maxima and the envelopes start after it
    lead_in: float = field(default=0.0, kw_only=True)
    lead_in_time: float = field(default=0.0, kw_only=True)
    #: (2,) [m] the sleeper ends every wheelset passed fully after its lead-in (see
    #: vtirun.model.span); settlement and its statistics use only these
    loaded_span: np.ndarray = field(default_factory=lambda: np.array([-np.inf, np.inf]), kw_only=True)

    def loaded_ends(self) -> np.ndarray:
        """(2 n_s,) bool: the sleeper ends inside the loaded span."""
        x = np.repeat(self.sleeper_x, 2)
        return (x >= self.loaded_span[0]) & (x <= self.loaded_span[1])

    def span_note(self) -> str:
        """The loaded span and the lead-in, in words, for table titles."""
        a, b = self.loaded_span
        if np.isnan(a):
            return ("loaded span unknown: the file was written before vtirun 0.2, so no sleeper end is evaluated; "
                    "run the scenario again")
        span = (f"sleeper ends at x = {a:.2f} to {b:.2f} m" if a <= b else
                "no sleeper end (the run is too short to pass any fully)")
        lead = f"; lead-in {self.lead_in:g} m ({self.lead_in_time * 1e3:.0f} ms) excluded" if self.lead_in > 0 else ""
        return f"loaded span: {span}{lead}"

    def side_names(self) -> tuple[str, str]:
        """Trackbed side name of the left and the right rail: ('cess', '6ft') or reversed."""
        return ("cess", "6ft") if self.six_foot_side == "right" else ("6ft", "cess")

    def wheel_table(self) -> Table:
        n_w = self.wheel_rail.size
        rail = np.array(["left", "right"])[self.wheel_rail]
        cols = {
            "wheel": np.arange(n_w), "wheelset": self.wheel_set, "rail": rail,
            "static": self.static_wheel_load,
            "max_raw": self.max_raw, "max_filtered": self.max_filtered, "min_filtered": self.min_filtered,
        }
        units = {"static": "kN", "max_raw": "kN", "max_filtered": "kN", "min_filtered": "kN"}
        where = f" after the {self.lead_in:g} m lead-in" if self.lead_in > 0 else ""
        return Table(f"Contact force per wheel{where}", cols, units, {k: 1e-3 for k in units})

    def support_table(self) -> Table:
        """The trackbed springs that can lift off or hang over a gap, with their events."""
        sp_ = self.supports or {}
        pick = np.flatnonzero(sp_.get("nonlinear", np.zeros(0)) > 0)
        names = np.array(self.side_names())
        cols = {"sleeper": sp_["sleeper"][pick] if pick.size else pick,
                "side": names[sp_["side"][pick]] if pick.size else np.array([], str),
                **{k: sp_[k][pick] if pick.size else np.zeros(0) for k in
                   ("y", "gap", "preload", "max_compression", "max_force", "min_force", "lift_offs", "gap_closures",
                    "first_closure_time")}}
        units = {"y": "m", "gap": "mm", "preload": "kN", "max_compression": "mm", "max_force": "kN",
                 "min_force": "kN", "first_closure_time": "ms"}
        scale = {"gap": 1e3, "preload": 1e-3, "max_compression": 1e3, "max_force": 1e-3, "min_force": 1e-3,
                 "first_closure_time": 1e3}
        return Table("Tensionless and voided trackbed springs (force relative to rest)", cols, units, scale)

    def bearer_table(self) -> Table:
        """Per beam bearer: the largest deflection, bending moments and stresses."""
        b = self.bearers or {}
        ns = np.unique(b.get("node_sleeper", np.zeros(0, int)))

        def per(key, arr, fn):
            return np.array([fn(arr[b[key] == s]) for s in ns]) if ns.size else np.zeros(0)

        cols = {"sleeper": ns, "x": self.sleeper_x[ns] if ns.size else np.zeros(0),
                "max_deflection": per("node_sleeper", b.get("max_deflection"), np.max),
                "max_sagging": per("element_sleeper", b.get("max_moment"), np.max),
                "max_hogging": per("element_sleeper", b.get("min_moment"), lambda a: -np.min(a)),
                "max_tension": per("element_sleeper", b.get("max_stress"), np.max),
                "max_compression": per("element_sleeper", b.get("min_stress"), lambda a: -np.min(a))}
        units = {"x": "m", "max_deflection": "mm", "max_sagging": "kN*m", "max_hogging": "kN*m",
                 "max_tension": "MPa", "max_compression": "MPa"}
        scale = {"max_deflection": 1e3, "max_sagging": 1e-3, "max_hogging": 1e-3, "max_tension": 1e-6,
                 "max_compression": 1e-6}
        return Table("Beam bearers: maxima over the run (bottom-fibre stress, tension positive)", cols, units, scale)

    def contact_table(self) -> Table:
        """Per wheel: the 3-D contact's extremes and the rail damage indicators."""
        c = self.contact_summary or {}
        n = self.wheel_rail.size if c else 0
        rail = np.array(["left", "right"])[self.wheel_rail] if n else np.array([], str)
        cols = {"wheel": np.arange(n), "rail": rail,
                **{k: c.get(k, np.zeros(0)) for k in ("max_normal_force", "max_lateral_force", "max_peak_pressure",
                                                     "max_t_gamma", "max_rcf_damage", "max_fatigue_index",
                                                     "max_radius_difference", "min_y_rail", "max_y_rail")}}
        units = {"max_normal_force": "kN", "max_lateral_force": "kN", "max_peak_pressure": "MPa",
                 "max_t_gamma": "N", "max_radius_difference": "mm", "min_y_rail": "mm", "max_y_rail": "mm"}
        scale = {"max_normal_force": 1e-3, "max_lateral_force": 1e-3, "max_peak_pressure": 1e-6,
                 "max_radius_difference": 1e3, "min_y_rail": 1e3, "max_y_rail": 1e3}
        return Table("Wheel-rail contact (3-D): maxima over the run; RCF damage per pass (WLRM), surface "
                     "fatigue index (>= 0: ratchetting)", cols, units, scale)

    def impact_table(self) -> Table:
        rail = np.array(["left", "right"])[self.wheel_rail[self.impact_wheel]] if self.impact_wheel.size else np.array([], str)
        cols = {"wheel": self.impact_wheel, "rail": rail, "event_x": self.impact_x,
                "P1": self.p1, "t_P1": self.t_p1, "P2": self.p2, "t_P2": self.t_p2,
                "P1/static": self.p1 / self.static_wheel_load[self.impact_wheel],
                "P2/static": self.p2 / self.static_wheel_load[self.impact_wheel]}
        units = {"event_x": "m", "P1": "kN", "t_P1": "ms", "P2": "kN", "t_P2": "ms"}
        scale = {"P1": 1e-3, "P2": 1e-3, "t_P1": 1e3, "t_P2": 1e3}
        blank = " (blank: the run ends within the event's window)" if np.isnan(self.p2).any() else ""
        return Table(f"P1/P2 impact forces (P2 low-pass {self.filter_cutoff:g} Hz){blank}", cols, units, scale)

    def sleeper_table(self) -> Table:
        n_s = self.sleeper_x.size
        names = np.array(self.side_names())
        e = self.envelopes
        cols = {"sleeper": np.repeat(np.arange(n_s), 2), "x": np.repeat(self.sleeper_x, 2),
                "side": np.tile(names, n_s),
                "displacement": e["max_displacement"], "velocity": e["max_velocity"],
                "acceleration": e["max_acceleration"], "ballast_force": e["max_ballast_force"],
                "ballast_energy": e["max_ballast_energy"], "dissipated": e["dissipated_energy"],
                "ballast_power": e["max_ballast_power"],
                "loaded": np.where(self.loaded_ends(), "yes", "no").astype(object)}
        units = {"x": "m", "displacement": "mm", "velocity": "mm/s", "acceleration": "m/s^2",
                 "ballast_force": "kN", "ballast_energy": "J", "dissipated": "J", "ballast_power": "W"}
        scale = {"displacement": 1e3, "velocity": 1e3, "ballast_force": 1e-3}
        return Table(f"Sleeper ends: maxima over the run ({self.span_note()})", cols, units, scale)


@dataclass(frozen=True)
class Result(RunSummary):
    """One vehicle-track run: its summary (the inherited fields) and its histories.

    Wheel histories (n_t, n_w) at every step; sleeper-end and pad histories
    (n_h, 2 n_s) every ``decimation`` steps, columns ordered [sleeper 0 left,
    sleeper 0 right, sleeper 1 left, ...] (empty when not stored); envelopes per
    sleeper end (2 n_s,); impacts one row per (wheel, event). The wheel force
    maxima of the summary follow from the force histories. Units: see UNITS.
    """

    max_raw: np.ndarray = field(init=False)
    max_filtered: np.ndarray = field(init=False)
    min_filtered: np.ndarray = field(init=False)
    scenario_yaml: str
    version: str
    time: np.ndarray
    wheel_x: np.ndarray
    contact_force: np.ndarray
    contact_force_filtered: np.ndarray
    wheel_z: np.ndarray
    rail_z: np.ndarray
    irregularity: np.ndarray
    time_hist: np.ndarray
    end_z: np.ndarray
    ballast_force: np.ndarray
    pad_force: np.ndarray
    iterations: np.ndarray
    timing: dict[str, float] = field(default_factory=dict)
    #: 3-D contact histories by name, (n_t, n_w) each (see solver.contact3d.OUTPUTS), or None
    contact: dict[str, np.ndarray] | None = field(default=None, kw_only=True)

    def __post_init__(self):
        after = self.time >= self.lead_in_time - 1e-12  # the lead-in is not the run's result
        if not after.any():
            after = np.ones_like(after)
        object.__setattr__(self, "max_raw", self.contact_force[after].max(axis=0))
        object.__setattr__(self, "max_filtered", self.contact_force_filtered[after].max(axis=0))
        object.__setattr__(self, "min_filtered", self.contact_force_filtered[after].min(axis=0))

    def summary(self) -> RunSummary:
        return RunSummary(**{f.name: getattr(self, f.name) for f in fields(RunSummary)})
