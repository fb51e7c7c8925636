"""The result of one run: the contract between the numerics, the I/O layer and the
post-processing. Data only: its tables are built by :mod:`vtirun.post.run_tables`."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from vtirun.solver.contact_outputs import OUTPUT_UNITS, OUTPUTS

#: unit of every array field, as written to HDF5
UNITS = {
    "time": "s", "wheel_x": "m", "contact_force": "N", "contact_force_filtered": "N",
    "wheel_z": "m", "rail_z": "m", "irregularity": "m", "static_wheel_load": "N",
    "wheel_rail": "", "wheel_set": "", "sleeper_x": "m",
    "time_hist": "s", "end_z": "m", "ballast_force": "N", "pad_force": "N", "baseplate_pad_force": "N",
    "impact_wheel": "", "impact_x": "m", "p1": "N", "t_p1": "s", "p2": "N", "t_p2": "s",
    "max_displacement": "m", "max_velocity": "m/s", "max_acceleration": "m/s^2",
    "max_ballast_force": "N", "max_ballast_energy": "J", "dissipated_energy": "J",
    "pad_force_max": "N", "baseplate_pad_force_max": "N", "iterations": "", "max_raw": "N", "max_filtered": "N",
    "min_filtered": "N",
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
    #: indirect fixings: the baseplate pads' largest force per seat (2 n_s,) [N], NaN at a
    #: direct fixing; None without baseplates (pad_force_max is the rail pads')
    baseplate_pad_force_max: np.ndarray | None = field(default=None, kw_only=True)
    #: beam bearers: per node (n_bn,) node_sleeper, node_y, max/min_deflection; per
    #: element (n_be,) element_sleeper, element_y, max/min_moment, max/min_stress
    bearers: dict[str, np.ndarray] | None = field(default=None, kw_only=True)
    #: 3-D contact, per wheel (n_w,): extremes over the run (see post.solution.contact_summary)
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

    def seat_force_max(self) -> np.ndarray:
        """(2 n_s,) [N] the largest force on each sleeper's rail seat: the baseplate pad's
        on an indirect fixing, the rail pad's on a direct one."""
        bp = self.baseplate_pad_force_max
        return self.pad_force_max.copy() if bp is None else np.where(np.isnan(bp), self.pad_force_max, bp)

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
    #: the baseplate pads' force histories (n_h, 2 n_s) [N], NaN at a direct fixing; None
    #: without baseplates
    baseplate_pad_force: np.ndarray | None = field(default=None, kw_only=True)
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


@dataclass(frozen=True)
class SettleHistory:
    """The blocks of a settlement file: traffic after each block, passes (n_b,), MGT
    (n_b,), days (n_b,), tamped after it (n_b,) bool; settlement after each block (n_b,
    2 n_s) [m, down], ends ordered [sleeper 0 left, sleeper 0 right, ...] (after the
    tamping, where the block was tamped); ``last`` the summary of the last VTI run
    (sleeper positions, sides, loaded span)."""

    name: str
    law: str
    passes: np.ndarray
    mgt: np.ndarray
    days: np.ndarray
    tamped: np.ndarray
    settlement: np.ndarray
    last: RunSummary
    scenario_yaml: str = ""

    @property
    def n_blocks(self) -> int:
        return int(self.passes.size)

    def loaded(self) -> np.ndarray:
        """(2 n_s,) bool: the ends the loop settles (those every wheelset passed fully)."""
        return self.last.loaded_ends()


@dataclass(frozen=True)
class TrafficRuns:
    """The vehicle types of a traffic mix beyond the modelled one (see vtirun.mix):
    ``names`` of all types (type 0, the modelled vehicle, first), ``of_item`` the type
    of each traffic item, and ``summaries`` the VTI runs of types 1.."""

    names: tuple[str, ...]
    of_item: tuple[int, ...]
    summaries: tuple[RunSummary, ...]
