"""Scenario -> track model: sleepers, bearers, rail sections, pads, baseplates, trackbed springs and voids."""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from vtirun.build.checker import Checker
from vtirun.config import schema
from vtirun.model import bearer, fixing, rails, track

RAIL = {"left": track.LEFT, "right": track.RIGHT}


def _per_sleeper(value, n: int, path: tuple, check: Checker) -> np.ndarray:
    """Scalar or list -> array (n,)."""
    if isinstance(value, list):
        if len(value) != n:
            check.add(path, f"has {len(value)} values but there are {n} sleepers")
            return np.full(n, np.nan)
        return np.asarray(value, float)
    return np.full(n, float(value))


def _along(spec, x: np.ndarray, path: tuple, check: Checker) -> np.ndarray:
    """An along-track quantity at the sleeper positions x (n,)."""
    if spec.value is not None:
        return np.full(x.size, spec.value)
    if spec.per_sleeper is not None:
        return _per_sleeper(spec.per_sleeper, x.size, path + ("per_sleeper",), check)
    return np.interp(x, spec.table.x, spec.table.value)


def _damping(spec, k: np.ndarray, x: np.ndarray, path: tuple, check: Checker) -> np.ndarray:
    if isinstance(spec, schema.LossFactor):
        return spec.loss_factor * k / (2 * math.pi * spec.frequency)
    return _along(spec.viscous, x, path + ("viscous",), check)


def sleeper_positions(s: schema.Sleepers) -> np.ndarray:
    if s.positions is not None:
        return np.asarray(s.positions, float)
    return s.first + cast(float, s.spacing) * np.arange(cast(int, s.count))  # both given without positions


def _rail_sections(t: schema.Track):
    base_spec = t.rail
    base = rails.BUILTIN[base_spec.type] if base_spec.type else rails.RailSection(  # all four given without a type
        mass=cast(float, base_spec.mass), area=cast(float, base_spec.area),
        i_vertical=cast(float, base_spec.i_vertical), i_lateral=cast(float, base_spec.i_lateral))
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


def _bearers(t: schema.Track, n: int, length: np.ndarray, mass: np.ndarray, check: Checker):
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
    bearers: list[track.BeamBearer | None] = [None] * n
    if not (short.size or outside.size):
        section = t.sleepers.section.model_dump()
        for s_, kind in enumerate(kinds):
            if kind == "rigid":
                continue
            mult = np.asarray(bearer.PATTERNS[cast(str, patterns[s_])] if isinstance(patterns[s_], str) else patterns[s_])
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


def _voids(t: schema.Track, n: int, check: Checker):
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


def _baseplates(t: schema.Track, xs: np.ndarray, lateral: bool, check: Checker) -> fixing.Baseplates | None:
    """The indirect fixings of ``track.baseplates`` at the sleepers xs (n_s,), or None."""
    b = t.baseplates
    if b is None:
        return None
    p = ("track", "baseplates")
    n = xs.size
    chosen = np.arange(n) if b.sleepers is None else np.asarray(b.sleepers, np.int64)
    missing = chosen[chosen >= n]
    if missing.size:
        check.add(p + ("sleepers",), f"sleeper {missing[0]} does not exist (the track has sleepers 0 to {n - 1})")
        return None
    mass = _along(b.mass, xs, p + ("mass",), check)
    roll = (mass * b.width**2 / 12 if b.roll_inertia is None
            else _along(b.roll_inertia, xs, p + ("roll_inertia",), check))
    k = _along(b.pad.vertical_stiffness, xs, p + ("pad", "vertical_stiffness"), check)
    c = _damping(b.pad.damping, k, xs, p + ("pad", "damping"), check)
    lat_k = lat_c = np.zeros(n)
    if lateral:
        if b.pad.lateral_stiffness is None:
            check.add(p + ("pad", "lateral_stiffness"), "the profile contact (contact.model: profiles) needs the "
                      "baseplate pads' lateral stiffness")
        else:
            lat_k = _along(b.pad.lateral_stiffness, xs, p + ("pad", "lateral_stiffness"), check)
        lat_c = _along(b.pad.lateral_damping, xs, p + ("pad", "lateral_damping"), check)
    sides = np.array([RAIL[r] for r in b.rails])
    sl, side = np.repeat(chosen, sides.size), np.tile(sides, chosen.size)
    return fixing.baseplates(sl, side, mass=mass[sl], roll_inertia=roll[sl], k=k[sl], c=c[sl], width=b.width,
                             lateral_k=lat_k[sl], lateral_c=lat_c[sl])


def build_track(t: schema.Track, elements_per_bay: int, check: Checker,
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
        if t.trackbed.usp is not None:
            k_usp = _along(t.trackbed.usp, xs, p + ("trackbed", "usp"), check)
            k = k * k_usp / (k + k_usp)  # the USP carries the end's whole force: springs in series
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
    plates = _baseplates(t, xs, lateral, check)
    check.raise_if_any()
    base, sections = _rail_sections(t)
    model = track.assemble(
        xs, sections, gauge=t.gauge, sleeper_mass=mass, sleeper_roll_inertia=roll, support_offset=offset,
        pad_k=pad_k, pad_c=pad_c, bed_k=bed_k, bed_c=bed_c, bearers=bearers, adjacent=adjacent,
        gap=gap, tensionless=tensionless, lateral=lat, baseplates=plates,
        rayleigh=t.rail_damping.coefficients() if t.rail_damping else (0.0, 0.0),
        elements_per_bay=elements_per_bay, boundary=t.boundary)
    return model, base
