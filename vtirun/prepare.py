"""Scenario -> model: turn a validated scenario into the arrays the numerics take.

This is the one place that knows both the scenario schema and the model
constructors. Checks that need the assembled model (the vehicle must stay on
the track, the time step must resolve the contact, the files must be readable)
are made here and reported against the scenario's key path and line.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vtirun.config import limits, schema
from vtirun.config.errors import Problem, ScenarioError, excerpt, line_of
from vtirun.config.yamlsource import YamlSource
from vtirun.contact import hertz
from vtirun.model import bearer, excitation, rails, track, vehicle
from vtirun.settlement import rates, traffic
from vtirun.solver.problem import Problem as RunProblem
from vtirun.solver.newmark import Newmark

RAIL = {"left": track.LEFT, "right": track.RIGHT}


@dataclass(frozen=True)
class Prepared:
    """A scenario ready to run: the numerical problem and what post-processing needs."""

    problem: RunProblem
    irregularity: excitation.Irregularity
    static_wheel_load: np.ndarray  # (n_w,) [N]


class _Checker:
    """Collects problems with their YAML lines."""

    def __init__(self, source: YamlSource | None):
        self.source = source
        self.problems: list[Problem] = []

    def add(self, path: tuple, message: str):
        src = self.source
        line = line_of(src, tuple(path)) if src is not None else None
        self.problems.append(Problem(src.file if src else None, tuple(path), line, message))

    def raise_if_any(self):
        if self.problems:
            raise ScenarioError(self.problems)


def _per_sleeper(value, n: int, path: tuple, check: _Checker) -> np.ndarray:
    """Scalar or list -> array (n,)."""
    if isinstance(value, list):
        if len(value) != n:
            check.add(path, f"has {len(value)} values but there are {n} sleepers")
            return np.full(n, np.nan)
        return np.asarray(value, float)
    return np.full(n, float(value))


def _along(spec, x: np.ndarray, path: tuple, check: _Checker) -> np.ndarray:
    """An along-track quantity at the sleeper positions x (n,)."""
    if spec.value is not None:
        return np.full(x.size, spec.value)
    if spec.per_sleeper is not None:
        return _per_sleeper(spec.per_sleeper, x.size, path + ("per_sleeper",), check)
    return np.interp(x, spec.table.x, spec.table.value)


def _damping(spec, k: np.ndarray, x: np.ndarray, path: tuple, check: _Checker) -> np.ndarray:
    if isinstance(spec, schema.LossFactor):
        return spec.loss_factor * k / (2 * math.pi * spec.frequency)
    return _along(spec.viscous, x, path + ("viscous",), check)


def sleeper_positions(s: schema.Sleepers) -> np.ndarray:
    if s.positions is not None:
        return np.asarray(s.positions, float)
    return s.first + s.spacing * np.arange(s.count)


def _rail_sections(t: schema.Track):
    base_spec = t.rail
    base = rails.BUILTIN[base_spec.type] if base_spec.type else rails.RailSection(
        mass=base_spec.mass, area=base_spec.area, i_vertical=base_spec.i_vertical, i_lateral=base_spec.i_lateral)
    base = base.with_(**{k: getattr(base_spec, k) for k in
                         ("mass", "area", "i_vertical", "i_lateral", "shear_factor", "e", "g", "head_radius")})
    tables: tuple[list, list] = ([], [])
    for tab in t.rail_sections:
        values = {f: np.array([np.nan if getattr(s, f) is None else getattr(s, f) for s in tab.stations])
                  for f in ("mass", "area", "i_vertical", "i_lateral", "shear_factor")}
        st = rails.SectionTable(np.array([s.x for s in tab.stations]), values)
        for r in ((0, 1) if tab.rail == "both" else (RAIL[tab.rail],)):
            tables[r].append(st)
    return base, rails.sections_function((base, base), tables)


def _bearers(t: schema.Track, n: int, length: np.ndarray, mass: np.ndarray, check: _Checker):
    """Beam bearers (n,) (None for rigid sleepers) and the adjacent-track springs (n, 3)."""
    p = ("track", "sleepers")
    sl = t.sleepers
    kinds = sl.model if isinstance(sl.model, list) else [sl.model] * n
    patterns = sl.pattern if isinstance(sl.pattern, list) and sl.pattern and not isinstance(sl.pattern[0], (int, float)) \
        else [sl.pattern] * n
    for key, values in (("model", kinds), ("pattern", patterns)):
        if len(values) != n:
            check.add(p + (key,), f"has {len(values)} values but there are {n} sleepers")
            return [None] * n, None
    six = (np.full(n, np.nan) if sl.six_foot_overhang is None
           else _per_sleeper(sl.six_foot_overhang, n, p + ("six_foot_overhang",), check))
    six = np.where(np.isnan(six), (length - t.gauge) / 2, six)
    right = t.six_foot_side == "right"
    short = np.flatnonzero(length <= t.gauge)
    if short.size:
        check.add(p + ("length",), f"sleeper {short[0]} is {length[short[0]]:g} m long, not longer than the gauge "
                  f"{t.gauge:g} m between the rail seats")
    outside = np.flatnonzero((six <= 0) | (length - t.gauge - six <= 0))
    if outside.size and not short.size:
        check.add(p + ("six_foot_overhang",), f"puts the rail seats of sleeper {outside[0]} outside the bearer "
                  f"(length {length[outside[0]]:g} m, gauge {t.gauge:g} m, 6ft overhang {six[outside[0]]:g} m)")
    bearers = [None] * n
    if not (short.size or outside.size):
        section = t.sleepers.section.model_dump()
        for s_, kind in enumerate(kinds):
            if kind == "rigid":
                continue
            mult = np.asarray(bearer.PATTERNS[patterns[s_]] if isinstance(patterns[s_], str) else patterns[s_])
            if mult[:2].sum() + mult[2] == 0 or mult[3:].sum() + mult[2] == 0:
                check.add(p + ("pattern",), f"sleeper {s_}: the pattern leaves one end without support")
                continue
            bearers[s_] = bearer.track_bearer(kind, length[s_], t.gauge, mass[s_], section, patterns[s_], six[s_],
                                              right, sl.elements)
    adjacent = None
    if sl.adjacent_track is not None:
        a = sl.adjacent_track
        y_end = np.where(right, 1.0, -1.0) * (t.gauge / 2 + six)
        rigid_end = np.where(right, 1.0, -1.0) * length / 2
        y = np.array([y_end[s_] if bearers[s_] is not None else rigid_end[s_] for s_ in range(n)])
        adjacent = np.column_stack([y, _per_sleeper(a.vertical_stiffness, n, p + ("adjacent_track", "vertical_stiffness"),
                                                    check),
                                    _per_sleeper(a.roll_stiffness, n, p + ("adjacent_track", "roll_stiffness"), check)])
    return bearers, adjacent


def _voids(t: schema.Track, n: int, check: _Checker):
    """Gap (n, 2) [m] and tensionless flag (n, 2) per sleeper end [left, right]."""
    gap = np.zeros((n, 2))
    right_is_six = t.six_foot_side == "right"
    for i, v in enumerate(t.trackbed.voids):
        if v.sleeper >= n:
            check.add(("track", "trackbed", "voids", i, "sleeper"), f"sleeper {v.sleeper} does not exist "
                      f"(the track has sleepers 0 to {n - 1})")
            continue
        sides = {"both": (0, 1), "six_foot": (1 if right_is_six else 0,), "cess": (0 if right_is_six else 1,)}[v.side]
        for side in sides:
            gap[v.sleeper, side] = v.gap
    return gap, np.full((n, 2), t.trackbed.tensionless)


def build_track(t: schema.Track, elements_per_bay: int, check: _Checker,
                lateral: bool = False) -> tuple[track.TrackModel, rails.RailSection]:
    p = ("track",)
    xs = sleeper_positions(t.sleepers)
    n = xs.size
    sl = t.sleepers
    mass = _per_sleeper(sl.mass, n, p + ("sleepers", "mass"), check)
    length = _per_sleeper(sl.length, n, p + ("sleepers", "length"), check)
    roll = (mass * length**2 / 12 if sl.roll_inertia is None
            else _per_sleeper(sl.roll_inertia, n, p + ("sleepers", "roll_inertia"), check))
    offset = (length / math.sqrt(12) if sl.support_offset is None
              else _per_sleeper(sl.support_offset, n, p + ("sleepers", "support_offset"), check))
    pad_k = np.full((n, 2), t.pads.vertical_stiffness)
    pad_c = np.stack([_damping(t.pads.damping, pad_k[:, 0], xs, p + ("pads", "damping"), check)] * 2, axis=1)
    sides = {}
    for name in ("cess", "six_foot"):
        side = t.trackbed.both or getattr(t.trackbed, name)
        sp = p + ("trackbed", "both" if t.trackbed.both else name)
        k = _along(side.stiffness, xs, sp + ("stiffness",), check)
        sides[name] = (k, _damping(side.damping, k, xs, sp + ("damping",), check))
    right = "six_foot" if t.six_foot_side == "right" else "cess"
    left = "cess" if right == "six_foot" else "six_foot"
    bed_k = np.stack([sides[left][0], sides[right][0]], axis=1)
    bed_c = np.stack([sides[left][1], sides[right][1]], axis=1)
    if np.any(offset >= length / 2):
        check.add(p + ("sleepers", "support_offset"), "trackbed springs must lie within the sleeper length")
    bearers, adjacent = _bearers(t, n, length, mass, check)
    gap, tensionless = _voids(t, n, check)
    lat = None
    if lateral:
        if t.pads.lateral_stiffness is None:
            check.add(p + ("pads", "lateral_stiffness"), "the profile contact (contact.model: profiles) needs the "
                      "pads' lateral stiffness")
        if t.trackbed.lateral is None:
            check.add(p + ("trackbed", "lateral"), "the profile contact (contact.model: profiles) needs the "
                      "trackbed's lateral stiffness: trackbed.lateral.stiffness")
        if t.pads.lateral_stiffness is not None and t.trackbed.lateral is not None:
            lp = p + ("trackbed", "lateral")
            lat = {"pad_k": np.full((n, 2), t.pads.lateral_stiffness), "pad_c": np.full((n, 2), t.pads.lateral_damping),
                   "bed_k": _along(t.trackbed.lateral.stiffness, xs, lp + ("stiffness",), check),
                   "bed_c": _along(t.trackbed.lateral.damping, xs, lp + ("damping",), check)}
    check.raise_if_any()
    base, sections = _rail_sections(t)
    model = track.assemble(
        xs, sections, gauge=t.gauge, sleeper_mass=mass, sleeper_roll_inertia=roll, support_offset=offset,
        pad_k=pad_k, pad_c=pad_c, bed_k=bed_k, bed_c=bed_c, bearers=bearers, adjacent=adjacent,
        gap=gap, tensionless=tensionless, lateral=lat,
        rayleigh=t.rail_damping.coefficients() if t.rail_damping else (0.0, 0.0),
        elements_per_bay=elements_per_bay, boundary=t.boundary)
    return model, base


def _lateral_suspension(s: schema.Suspension) -> vehicle.Lateral:
    return vehicle.Lateral(s.lateral_stiffness, s.lateral_damping, s.longitudinal_stiffness, s.longitudinal_damping)


def build_vehicle(v: schema.Vehicle, check: _Checker, lateral: bool = False) -> vehicle.VehicleModel:
    ws = [vehicle.Wheelset(w.x, w.mass, w.roll_inertia, v.contact_half_span, w.yaw_inertia) for w in v.wheelsets]
    bogies = [vehicle.Bogie(b.x, b.mass, b.roll_inertia, b.pitch_inertia, tuple(b.wheelsets),
                            b.primary.stiffness, b.primary.damping, b.primary.half_span, b.yaw_inertia,
                            _lateral_suspension(b.primary)) for b in v.bogies]
    body = None
    if v.car_body is not None:
        c = v.car_body
        body = vehicle.CarBody(c.mass, c.roll_inertia, c.pitch_inertia, c.secondary.stiffness,
                               c.secondary.damping, c.secondary.half_span, c.yaw_inertia,
                               _lateral_suspension(c.secondary))
    try:
        vm = vehicle.assemble(ws, bogies, body, None if body else v.axle_load, lateral=lateral)
    except ValueError as exc:
        check.add(("vehicle",), str(exc))
        check.raise_if_any()
    if body is not None and v.axle_load is not None:
        worst = np.max(np.abs(vm.axle_loads / v.axle_load - 1))
        if worst > 0.05:
            check.add(("vehicle", "axle_load"),
                      f"the masses give static axle loads of {np.round(vm.axle_loads / 1e3, 1).tolist()} kN, "
                      f"more than 5% from the {v.axle_load / 1e3:.1f} kN given")
    return vm


#: the largest vertical rail irregularity a measured file may hold [m]: a crossing's
#: dip is a few mm, a severe track defect a few tens
MAX_IRREGULARITY = 0.05


def _read_measured(m: schema.Measured, base_dir: Path, path: tuple, check: _Checker, file_mb: float | None = None):
    from vtirun.io.text import InputFileError, read_input

    file = Path(m.file) if Path(m.file).is_absolute() else base_dir / m.file
    try:
        rows = list(csv.DictReader(io.StringIO(read_input(file, "irregularity file", limit_mb=file_mb),
                                               newline="")))
    except InputFileError as exc:
        where = ", ".join(([f"line {exc.line}"] if exc.line else []) + ([exc.detail] if exc.detail else []))
        check.add(path + ("file",), f"cannot read irregularity file '{exc.path}': {exc.reason}"
                  + (f" ({where})" if where else ""))
        return []
    except csv.Error as exc:
        check.add(path + ("file",), f"'{file}' is not a CSV file ({str(exc)[:80]})")
        return []
    try:
        x = np.array([float(r[m.x_column]) for r in rows])
        cols = {rail: np.array([float(r[c]) for r in rows]) for rail, c in m.columns.items()}
    except KeyError as exc:
        check.add(path + ("columns",), f"'{file}' has no column {excerpt(exc.args[0])}")
        return []
    except (TypeError, ValueError):
        check.add(path + ("file",), f"'{file}' holds a value that is not a number")
        return []
    if x.size < 2 or np.any(np.diff(x) <= 0):
        check.add(path + ("file",), f"'{file}': x must increase strictly over at least two rows")
        return []
    for name, v in (("x", x), *cols.items()):
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:  # a NaN would reach the step loop and read as a diverged run
            check.add(path + ("file",), f"'{file}' line {bad[0] + 2}: the {name} value is not a finite number")
            return []
    for rail, z in cols.items():
        if np.max(np.abs(z)) * m.scale > MAX_IRREGULARITY:
            worst = float(np.max(np.abs(z)))
            check.add(path + ("scale",), f"'{file}': a {rail} rail value of {worst:g} times scale {m.scale:g} is "
                      f"{worst * m.scale * 1e3:.4g} mm, more than any rail irregularity "
                      f"({MAX_IRREGULARITY * 1e3:g} mm): is the file in mm (scale: 0.001)?")
            return []
    sign = 1.0 if m.positive == "down" else -1.0
    return [excitation.measured(RAIL[rail], x, sign * m.scale * z) for rail, z in cols.items()]


def build_irregularity(items, base_dir: Path, check: _Checker, file_mb: float | None = None) -> excitation.Irregularity:
    comps = []
    for i, e in enumerate(items):
        path = ("excitation", i)
        if isinstance(e, schema.DippedJoint):
            make = excitation.vee_dip if e.shape == "vee" else excitation.cosine_dip
            comps.append(make(e.position, e.dip_angle, e.half_length, [RAIL[r] for r in e.rails]))
        elif isinstance(e, schema.CrossingTrajectory):
            comps.append(excitation.crossing_path(RAIL[e.rail], e.transfer, e.wing_angle, e.wing_length,
                                                  e.nose_length))
        elif isinstance(e, schema.Measured):
            comps += _read_measured(e, base_dir, path, check, file_mb)
    return excitation.Irregularity(tuple(comps))


def check_settlement(block: schema.Settlement, axle_load: float, check: _Checker) -> None:
    """Laws known with valid coefficients, traffic with passes, a target beyond the first block."""
    for i, spec in enumerate(block.laws):
        try:
            rates.resolve([spec])
        except KeyError as exc:
            check.add(("settlement", "laws", i, "name"), str(exc.args[0]))
        except ValueError as exc:
            check.add(("settlement", "laws", i, "coefficients"), str(exc))
    try:
        tr = traffic.combine(block.traffic, axle_load)
    except ValueError as exc:
        check.add(("settlement", "traffic"), str(exc))
        return
    lt = block.long_term
    if lt is not None and block.laws:
        try:
            driver = rates.resolve(block.laws[:1])[0]
        except (KeyError, ValueError):
            driver = None
        if driver is not None and "passes" not in driver.info.inputs:
            check.add(("settlement", "laws", 0, "name"),
                      f"law {driver.label!r} gives no settlement per pass, so it cannot drive the long-term loop "
                      "(put a law with passes first)")
    if lt is not None:
        target = tr.passes(days=lt.target_days or 0.0, mgt=lt.target_mgt or 0.0)
        if target < tr.passes(mgt=lt.first_block_mgt):
            check.add(("settlement", "long_term"),
                      f"the target ({target:.3g} passes) is below the first block of {lt.first_block_mgt:g} MGT "
                      f"({tr.passes(mgt=lt.first_block_mgt):.3g} passes)")


def _placeholder_vehicle(load: schema.ExternalLoad) -> vehicle.VehicleModel:
    """A one-DOF stand-in carrying the applied loads' positions (no mass on the track)."""
    rails_ = np.array([RAIL[r] for r in load.rails], np.int64)
    nw = rails_.size
    nominal = load.static * nw  # the tonnage a load carries is its static part
    return vehicle.VehicleModel(("load.z",), np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1),
                                np.zeros((nw, 1)), np.zeros(nw), rails_, np.zeros(nw, np.int64),
                                np.array([nominal]))


def applied_forces(load: schema.ExternalLoad, n_w: int):
    """t (n,) [s] -> forces (n, n_w) [N] of the external load."""
    omega = 2 * math.pi * load.frequency
    t_peak = None if load.peak_at is None else (load.peak_at - load.position) / load.speed

    def forces(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        wave = np.sin(omega * t) if t_peak is None else np.cos(omega * (t - t_peak))
        return np.repeat((load.static + load.amplitude * wave)[:, None], n_w, axis=1)

    return forces


def _check_output(out: schema.Output, dt: float, duration: float, check: _Checker) -> None:
    """The P1/P2 windows span two steps at least, and the P2 filter's cut-off lies
    between one period per run and the Nyquist frequency of the time step."""
    for key in ("p1_window", "p2_window"):
        if getattr(out, key) < 2 * dt:
            check.add(("output", key), f"{getattr(out, key):.3g} s is shorter than 2 time steps ({2 * dt:.3g} s): "
                      "the peak would be the force at the event itself")
    if not 1.0 / duration <= out.filter_cutoff <= 0.5 / dt:
        check.add(("output", "filter_cutoff"), f"{out.filter_cutoff:.4g} Hz is outside {1.0 / duration:.4g} Hz (one "
                  f"period in the {duration:.4g} s run) to {0.5 / dt:.4g} Hz (half the step rate)")


def _check_path(check: _Checker, tm, start: float, wheel_x: np.ndarray, distance: float, start_key: tuple,
                end_key: tuple):
    x_first, x_last = tm.sleeper_x[0], tm.sleeper_x[-1]
    behind = start + wheel_x.min()
    ahead = start + wheel_x.max() + distance
    if behind < x_first:
        check.add(start_key, f"the rearmost wheel starts at x = {behind:.3f} m, before the first sleeper "
                             f"at {x_first:.3f} m")
    if ahead > x_last:
        check.add(end_key, f"the leading wheel would end at x = {ahead:.3f} m, past the last sleeper at "
                           f"{x_last:.3f} m")


def _check_sizes(sc: schema.Scenario, lim: dict, three_d: bool, check: _Checker) -> None:
    """Steps, DOFs and stored histories within the limits (vtirun.config.limits),
    from the scenario alone: before any array is allocated."""
    def over(name, count, key, what):
        if not count <= lim[name]:  # also NaN
            shown = f"{float(count):.4g}" if math.isfinite(count) else "too many"
            check.add(key, f"{what}: {shown}, more than the limit of {lim[name]:.4g} ({limits.how_to_raise(name)})")
            return True
        return False

    sv, sl = sc.solver, sc.track.sleepers
    n_s = sl.count if sl.positions is None else len(sl.positions)
    kinds = sl.model if isinstance(sl.model, list) else [sl.model]
    per_sleeper = max(3, 2 * (sl.elements + 1) if "flexible" in kinds else 10 if "semi-flexible" in kinds else 3)
    nodes = (n_s - 1) * sv.elements_per_bay + 2 * max(1, sv.elements_per_bay // 2) + 1
    dofs = 2 * nodes * (4 if three_d else 2) + n_s * per_sleeper
    if over("dofs", dofs, ("solver", "elements_per_bay"), "the track model would have about this many degrees of "
            "freedom (sleepers x elements_per_bay x rails and sleeper DOFs)"):
        return
    mover = sc.vehicle if sc.vehicle is not None else sc.load
    if sv.duration is not None:
        steps, key, how = sv.duration / sv.time_step, ("solver", "duration"), "duration / time_step"
    elif mover.speed > 0:
        steps, key, how = sv.distance / (mover.speed * sv.time_step), ("solver", "distance"), \
            "distance / (speed x time_step)"
    else:
        return  # a stationary load without a duration: prepare reports it
    if over("steps", steps, key, f"the run would take this many time steps ({how})"):
        return
    n_w = 2 * len(sc.vehicle.wheelsets) if sc.vehicle is not None else len(sc.load.rails)
    if over("history_values", steps * n_w, key, "each per-wheel history would hold this many values (steps x wheels)"):
        return
    over("history_values", (steps / sc.output.decimation + 1) * 2 * n_s, ("output", "decimation"),
         "each sleeper-end history would hold this many values (steps / decimation x sleeper ends); "
         "raise the decimation")


def prepare(sc: schema.Scenario, source: YamlSource | None = None, base_dir: Path | None = None) -> Prepared:
    """Build the run problem; raises ScenarioError naming key paths (and lines)."""
    check = _Checker(source)
    if base_dir is None:
        base_dir = Path(source.file).parent if source is not None and source.file else Path.cwd()
    three_d = sc.contact.model == "profiles"
    if three_d and sc.vehicle is None:
        check.add(("contact", "model"), "the profile contact needs a vehicle (wheelsets), not a prescribed load")
        check.raise_if_any()
    lim = limits.resolve(sc.limits)
    _check_sizes(sc, lim, three_d, check)  # before anything is allocated
    check.raise_if_any()
    tm, base = build_track(sc.track, sc.solver.elements_per_bay, check, lateral=three_d)
    vm = build_vehicle(sc.vehicle, check, three_d) if sc.vehicle is not None else _placeholder_vehicle(sc.load)
    irr = build_irregularity(sc.excitation, base_dir, check, lim["file_mb"])
    check.raise_if_any()

    sv = sc.solver
    mover = sc.vehicle if sc.vehicle is not None else sc.load
    speed = mover.speed
    start = sc.vehicle.start if sc.vehicle is not None else sc.load.position
    if sv.duration is not None:
        n_steps = int(math.ceil(sv.duration / sv.time_step))
    elif speed > 0:
        n_steps = int(math.ceil(sv.distance / (speed * sv.time_step)))
    else:
        check.add(("solver", "distance"), "a stationary load needs a duration, not a distance")
        check.raise_if_any()
    distance = speed * n_steps * sv.time_step
    start_key = ("vehicle", "start") if sc.vehicle is not None else ("load", "position")
    _check_path(check, tm, start, vm.wheel_x, distance, start_key,
                ("solver", "distance" if sv.distance is not None else "duration"))

    _check_output(sc.output, sv.time_step, n_steps * sv.time_step, check)
    try:
        nmk = Newmark(sv.time_step, sv.gamma, sv.beta, sv.allow_conditionally_stable)
    except ValueError as exc:
        check.add(("solver", "beta"), str(exc))
    if sc.vehicle is not None:
        k_hertz, wheel_load = _contact(sc, tm, base, vm, check)
        applied = applied_static = None
    else:
        k_hertz, wheel_load = np.zeros(vm.n_wheels), np.full(vm.n_wheels, sc.load.static)
        applied, applied_static = applied_forces(sc.load, vm.n_wheels), wheel_load
        if sc.load.frequency > 0 and sv.time_step > 1 / (20 * sc.load.frequency):
            check.add(("solver", "time_step"), f"{sv.time_step:.3g} s is too coarse for a {sc.load.frequency:g} Hz "
                      f"load: at most {1 / (20 * sc.load.frequency):.3g} s (20 steps per period)")
    if sc.settlement is not None:
        if sc.load is not None and sc.load.static == 0:
            check.add(("settlement",), "settlement needs a load with a static part: the tonnage and the "
                      "static ballast force come from it")
        else:
            check_settlement(sc.settlement, float(np.mean(vm.axle_loads)), check)
    check.raise_if_any()
    c3 = lateral0 = None
    if three_d:
        from vtirun import prepare_profiles  # the profile machinery only for 3-D runs

        x0 = start + float(np.min(vm.wheel_x))
        c3, events = prepare_profiles.build(sc, base_dir, (x0, start + float(np.max(vm.wheel_x)) + distance),
                                            sc.vehicle.wheel_radius, check)
        irr = excitation.Irregularity(irr.components + tuple(events))
        lateral0 = np.array([w.lateral_start for w in sc.vehicle.wheelsets])
        for i, w in enumerate(sc.vehicle.wheelsets):
            lo, hi = prepare_profiles.lateral_range(c3, start + w.x)
            if not lo - 1e-9 <= w.lateral_start <= hi + 1e-9:
                check.add(("vehicle", "wheelsets", i, "lateral_start"),
                          f"{w.lateral_start * 1e3:g} mm is outside the range of the contact table at the wheelset's "
                          f"start x = {start + w.x:.3f} m: {lo * 1e3:.2f} to {hi * 1e3:.2f} mm (the table spans "
                          f"+-{sc.contact.lateral_range * 1e3:g} mm, contact.lateral_range)")
        check.raise_if_any()
    lead_in = 0.0 if sc.vehicle is None or speed <= 0 else _lead_in(sv.lead_in, start, vm, irr, distance, check)
    check.raise_if_any()
    problem = RunProblem(
        track=tm, vehicle=vm, speed=speed, start_x=start, n_steps=n_steps, newmark=nmk,
        irregularity=irr, k_hertz=k_hertz, tolerance=sv.tolerance,
        max_iterations=sv.max_iterations, decimation=sc.output.decimation, applied=applied,
        applied_static=applied_static, contact3d=c3, initial_lateral=lateral0, lead_in=lead_in,
        conditionally_stable=sv.allow_conditionally_stable)
    if three_d and np.any(lateral0 != 0):
        _check_lateral_start(sc, problem, check)
    return Prepared(problem, irr, wheel_load)


def _check_lateral_start(sc: schema.Scenario, problem: RunProblem, check: _Checker) -> None:
    """A wheelset started off centre rolls as it settles on both rails, which moves its
    contact further out: the static start must still find it in the contact table.
    Solved here as the run will (one factorisation), so that a start the table does
    not cover is bad input (exit 2), not a failed run."""
    from vtirun.contact.geometry import ContactGeometryError
    from vtirun.linalg import banded
    from vtirun.solver.coupled import static_state

    try:
        static_state(problem, banded.factorize(problem.track.stiffness).solve, problem.start_x, 0.0)
    except ContactGeometryError as exc:
        starts = [abs(w.lateral_start) for w in sc.vehicle.wheelsets]
        i = int(np.argmax(starts))
        check.add(("vehicle", "wheelsets", i, "lateral_start"),
                  f"{sc.vehicle.wheelsets[i].lateral_start * 1e3:g} mm: the wheelsets find no contact as they settle "
                  f"at the start ({exc}): a displaced wheelset rolls, which moves its contact beyond the table's "
                  f"+-{sc.contact.lateral_range * 1e3:g} mm (contact.lateral_range); start it nearer the centre")
        check.raise_if_any()


#: default lead-in [m]: a few wavelengths of the wheel-on-track bounce (20-100 Hz)
#: at line speeds, so that the ramp excites no free oscillation of its own
LEAD_IN = 3.0


def _lead_in(given: float | None, start: float, vm, irr: excitation.Irregularity, distance: float,
             check: _Checker) -> float:
    """The lead-in [m]: the given one, checked to end before every wheel's first impact
    event and within the run, or by default LEAD_IN shortened to half of either, and
    none where every wheel starts on a level rail (zero irregularity and slope): a
    dipped joint or a crossing further on then keeps its whole shape."""
    room = distance
    rough = False
    for w in range(vm.n_wheels):
        a = start + float(vm.wheel_x[w])
        ahead = [e - a for e in irr.events(int(vm.wheel_rail[w])) if e > a]
        if ahead:
            room = min(room, ahead[0])
        x = a + np.array([-1e-3, 0.0, 1e-3])
        rough = rough or bool(np.any(irr(np.full(x.shape, vm.wheel_rail[w]), x) != 0.0))
    if given is None:
        return min(LEAD_IN, 0.5 * room) if rough else 0.0
    if given > 0 and given >= room:
        check.add(("solver", "lead_in"), f"{given:g} m is longer than the {room:.3f} m from the wheels' start to "
                  "the first impact event or the end of the run; the ramp would reduce what it reaches")
    return given


def _contact(sc: schema.Scenario, tm, base, vm, check: _Checker) -> tuple[np.ndarray, np.ndarray]:
    """Hertz constants (n_w,) and static wheel loads (n_w,); checks the time step
    against the contact frequency."""
    v, sv = sc.vehicle, sc.solver
    try:
        tread = math.inf if v.wheel_transverse_radius is None else v.wheel_transverse_radius
        contact = hertz.wheel_rail_contact(v.wheel_radius, base.head_radius, tread,
                                           e=sc.contact.young, nu=sc.contact.poisson)
    except ValueError as exc:
        check.add(("vehicle", "wheel_transverse_radius"), f"no Hertz contact with this geometry: {exc}")
        check.raise_if_any()
    wheel_load = vm.axle_loads[vm.wheel_set] / 2.0
    # the fastest mode the contact excites: the Hertz spring between the wheel and
    # the smallest rail mass the mesh resolves (one element)
    m_rail = float(np.min(tm.sections.mass * tm.element_length[None, :]))
    m_wheel = float(np.min([w.mass for w in v.wheelsets])) / 2.0
    k_lin = contact.linear_stiffness(float(np.max(wheel_load)))
    f_contact = math.sqrt(k_lin * (1 / m_wheel + 1 / m_rail)) / (2 * math.pi)
    dt_max = 1.0 / (10.0 * f_contact)
    if sv.time_step > dt_max:
        check.add(("solver", "time_step"),
                  f"{sv.time_step:.3g} s is too coarse for the wheel-rail contact: its frequency is about "
                  f"{f_contact:.0f} Hz, so the time step must be at most {dt_max:.3g} s (10 steps per period)")
    return np.full(vm.n_wheels, contact.constant), wheel_load
