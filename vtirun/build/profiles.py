"""The profile contact of a scenario (contact.model: profiles): wheel and rail
profiles, the crossing, and the contact table along the vehicle's path.

Reads the profile and slice files the scenario names (relative to its folder)
and keeps the contact tables in the cache of :mod:`vtirun.io.table_cache`, so a
second run of the same geometry does not search again.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, cast

import numpy as np

from vtirun import limits
from vtirun.config import schema
from vtirun.contact import track_table as tt
from vtirun.contact.creep import combined_elastic_constants
from vtirun.contact.geometry import ContactGeometryError
from vtirun.io.profile_text import read_text
from vtirun.io.simpack import read_simpack
from vtirun.io.slices import read_slices
from vtirun.io.table_cache import FileTableCache
from vtirun.model import excitation
from vtirun.profiles import (
    Crossing,
    CrossingDesign,
    ProfileError,
    TrackLayout,
    parametric_crossing,
    place_rails,
    rail_head,
    s1002,
)
from vtirun.profiles.wheel_rim import with_rim_edge
from vtirun.solver.contact_outputs import FIELDS
from vtirun.solver.problem import Contact3D

#: the contact table extends this far [m] beyond the wheels' path
MARGIN = 1.0

#: slice spacing [m] of a parametric crossing (CrossingDesign.slices)
DESIGN_SPACING = 0.01


def _profile(spec, kind: str, builtin, base_dir: Path, key: tuple, check, max_mb: float | None = None):
    if isinstance(spec, str):
        return builtin(spec)
    path = base_dir / spec.file
    try:
        path = path.resolve()
        if path.suffix.lower() in (".prw", ".prr"):
            return read_simpack(path, max_mb=max_mb)
        return read_text(path, kind, units=spec.units, max_mb=max_mb)
    except (ProfileError, OSError, ValueError) as exc:
        check.add(key + ("file",), str(exc) if isinstance(exc, ProfileError) else f"{spec.file[:200]}: {exc}")
        return None


def _crossing(spec: schema.CrossingSpec, base_dir: Path, check, max_slices: float = math.inf,
              max_mb: float | None = None) -> Crossing | None:
    options: dict[str, Any] = {"hand": spec.hand, "direction": spec.direction}
    try:
        if spec.slices is not None:
            slices = read_slices((base_dir / spec.slices).resolve(), max_slices=max_slices, max_mb=max_mb)
            return Crossing.from_slices(slices, **options)
        d = spec.design
        assert d is not None  # slices or a design (schema)
        design = CrossingDesign(n=d.n, topping=d.topping, topping_length=d.topping_length, wing_rise=d.wing_rise,
                                rise_length=d.rise_length, flangeway=d.flangeway, nose_tip=d.nose_tip,
                                tip_width=d.tip_width, wing_length=d.wing_length, nose_radius=d.nose_radius)
        points = [design.throat, design.nose_tip - design.rise_length, design.nose_tip,
                  design.nose_tip + design.topping_length, design.wing_end, design.legs_apart]
        count = (max(points) - min(points) + 1.0) / DESIGN_SPACING
        if not count <= max_slices:
            check.add(("contact", "crossing", "design"), f"the design spans {max(points) - min(points):.4g} m, "
                      f"about {count:.4g} slices at {DESIGN_SPACING * 1e3:g} mm, more than the limit of "
                      f"{max_slices:.4g} ({limits.how_to_raise('slices')})")
            return None
        return parametric_crossing(design, spacing=DESIGN_SPACING, **options)
    except (ProfileError, OSError, ValueError) as exc:
        check.add(("contact", "crossing", "slices" if spec.slices else "design"), str(exc))
        return None


def lateral_range(c3: Contact3D, x: float) -> tuple[float, float]:
    """The lateral displacements y_w [m] around 0 over which the contact table of
    ``c3`` has contact at travel position ``x`` [m] (wheelset roll 0): the grid rows
    on either side of y_w = 0 up to the first without contact. (nan, nan) if the
    centred wheelset has none there."""
    n_y = c3.packed.shape[3]
    ys = c3.y_start + c3.y_step * np.arange(n_y)
    out = np.empty((tt.N_FIELDS, 2))
    ok = np.array([tt.lookup_track(c3.packed, c3.x_tab, c3.y_start, c3.y_step, c3.nominal_radius, float(x),
                                   float(y), 0.0, out) == tt.OK for y in ys])
    j = int(np.argmin(np.abs(ys)))
    if not ok[j]:
        return math.nan, math.nan
    lo = hi = j
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    while hi < n_y - 1 and ok[hi + 1]:
        hi += 1
    return float(ys[lo]), float(ys[hi])


def transfer_position(table: tt.TrackContactTable, side: int) -> float | None:
    """Where the centred wheel's contact jumps furthest sideways on rail ``side``
    (from the wing rail to the nose) [m], or None on a table constant in x."""
    if table.x.size < 2:
        return None
    j = int(np.argmin(np.abs(table.y_w)))
    y = table.packed[tt.Y_RAIL, side, :, j]
    k = int(np.nanargmax(np.abs(np.diff(y))))
    return float(0.5 * (table.x[k] + table.x[k + 1]))


def _on_the_tread(table: tt.TrackContactTable, tread_end: float, check) -> None:
    """The centred wheelset must run on its wheels' treads at the table's first
    position (plain rail): a contact on the rim's corner there is a gauge or a rail
    placement that is wrong, not a crossing's wing rail."""
    j = int(np.argmin(np.abs(table.y_w)))
    on = table.packed[tt.Y_WHEEL, :, 0, j]
    for side, y in zip(("left", "right"), on):
        if y > tread_end + 1e-9:
            check.add(("contact", "gauge"), f"the wheels find no rail tread to run on: the centred {side} wheel "
                      f"runs on its rim's outer corner, "
                      f"{(y - tread_end) * 1e3:.1f} mm beyond the end of its tread, at x = {table.x[0]:.3f} m: "
                      "is the gauge or the rail placement right?")
    check.raise_if_any()


def online_positions(table: tt.TrackContactTable, side: int, visits: np.ndarray, half_range: float,
                     min_gap: float = 1e-7) -> np.ndarray:
    """Table positions [m] for the online search: every wheel position ``visits`` [m]
    (any shape: each wheelset at each time step) within ``half_range`` [m] of the
    transfer of ``table`` on rail ``side``, and the table's own positions elsewhere.
    Positions closer than ``min_gap`` [m] are one (the table's x must increase)."""
    xe = transfer_position(table, side)
    if xe is None or not math.isfinite(xe):
        return table.x
    v = np.ravel(visits)
    near = np.sort(v[np.abs(v - xe) <= half_range])
    far = table.x[np.abs(table.x - xe) > half_range]
    x = np.sort(np.concatenate([near, far]))
    return x[np.concatenate([[True], np.diff(x) > min_gap])]


def build(sc: schema.Scenario, base_dir: Path, path_x: tuple[float, float], r0: float, check,
          visits: np.ndarray | None = None):
    """(Contact3D, extra irregularity components with the crossing's transfer
    event) for the scenario; ``path_x`` (lo, hi) [m] the range the wheels cover;
    ``visits`` [m] every wheelset's position at every time step (needed by
    ``contact.crossing.search: online``)."""
    c = sc.contact
    lim = limits.resolve(sc.limits)
    try:
        layout = TrackLayout(gauge=c.gauge, inclination=c.inclination, back_to_back=c.back_to_back)
    except ValueError as exc:
        check.add(("contact",), str(exc))
        check.raise_if_any()
    n_y = 2 * c.lateral_range / c.lateral_step + 1
    lo, hi = path_x[0] - MARGIN, path_x[1] + MARGIN
    if not n_y <= lim["table_points"]:
        check.add(("contact", "lateral_step"), f"the contact table would have {n_y:.4g} lateral positions, more "
                  f"than the limit of {lim['table_points']:.4g} points ({limits.how_to_raise('table_points')})")
    check.raise_if_any()
    wheel = _profile(c.wheel, "wheel", lambda name: s1002(), base_dir, ("contact", "wheel"), check, lim["file_mb"])
    tread_end = math.inf if wheel is None else float(wheel.y[-1])
    if wheel is not None and c.rim_edge is not None:
        wheel = with_rim_edge(wheel, c.rim_edge)
    rail = _profile(c.rail, "rail", rail_head, base_dir, ("contact", "rail"), check, lim["file_mb"])
    crossing = (_crossing(c.crossing, base_dir, check, lim["slices"], lim["file_mb"]) if c.crossing is not None
                else None)
    check.raise_if_any()
    x_table = None
    if crossing is not None:  # at most: every slice on the path, and one position per table_spacing
        assert c.crossing is not None
        pos = c.crossing.position
        n_x = int(np.count_nonzero((crossing.x > lo - pos) & (crossing.x < hi - pos))) + \
            (hi - lo) / c.crossing.table_spacing + 2
        if n_x * n_y <= 20 * lim["table_points"]:  # cheap enough to lay out: count them
            x_table = tt.crossing_positions(crossing, lo - pos, hi - pos, c.crossing.table_spacing) + pos
            n_x = x_table.size
        if not n_x * n_y <= lim["table_points"]:
            check.add(("contact", "crossing", "table_spacing"),
                      f"the contact table would have {n_x * n_y:.4g} points ({n_x:.4g} positions over "
                      f"{hi - lo:.4g} m of track, every {c.crossing.table_spacing:g} m and at every slice, times "
                      f"{n_y:.4g} lateral positions every contact.lateral_step), more than the limit of "
                      f"{lim['table_points']:.4g} ({limits.how_to_raise('table_points')})")
            check.raise_if_any()
    if crossing is None:
        sides = place_rails(rail, layout)
        x = np.array([lo])

        def rails_at(_x):
            return sides
    else:
        assert c.crossing is not None
        pos = c.crossing.position
        x = cast(np.ndarray, x_table)  # laid out above, else the table was too large and raise_if_any raised

        def rails_at(x_track):
            return crossing.rails_at(x_track - pos, layout)

    def tabulate(x, refine):
        return tt.track_contact_table(rails_at, x, wheel, layout, -c.lateral_range, c.lateral_range,
                                      c.lateral_step, r0, c.two_point, c.young, c.poisson, invalid="nan",
                                      curvature_window=c.curvature_window, cache=FileTableCache(),
                                      wheel_envelope=c.crossing is not None and c.crossing.wheel_envelope,
                                      refine=refine,
                                      refine_y=None if c.crossing is None else (-c.crossing.refine_lateral,
                                                                                c.crossing.refine_lateral))
    try:
        table = tabulate(x, None if c.crossing is None else c.crossing.refine)
        if crossing is not None and c.crossing is not None and c.crossing.search == "online":
            assert visits is not None, "the online search needs the wheels' positions"
            x_online = online_positions(table, 1 if crossing.side == "right" else 0, visits, c.crossing.online_range)
            if not x_online.size * n_y <= lim["table_points"]:
                check.add(("contact", "crossing", "search"),
                          f"the online search needs {x_online.size:.4g} positions times {n_y:.4g} lateral ones, "
                          f"more than the limit of {lim['table_points']:.4g} table points "
                          f"({limits.how_to_raise('table_points')}; or narrow contact.lateral_range)")
                check.raise_if_any()
            table = tabulate(x_online, None)
    except ContactGeometryError as exc:
        check.add(("contact", "gauge"), f"the wheels find no rail: {exc}")
        check.raise_if_any()
    except ValueError as exc:  # a table the geometry cannot give (e.g. a grid of fewer than 2 rows)
        check.add(("contact",), f"no contact table: {exc}")
        check.raise_if_any()
    _on_the_tread(table, tread_end, check)
    shear, _ = combined_elastic_constants(c.young, c.poisson, c.young, c.poisson)
    fields = np.array([tt.FIELDS.index(n) for n in FIELDS], np.int64)

    def lookup(x_, y_, roll):
        out = np.empty((tt.N_FIELDS, 2))
        status = table.lookup(x_, y_, roll, out)
        if status != tt.OK:
            raise ContactGeometryError(f"no contact in the table at x = {x_:.3f} m, y_w = {y_ * 1e3:.2f} mm",
                                       "left", y_)
        return out

    c3 = Contact3D(packed=table.packed, x_tab=table.x, y_start=table.y_start, y_step=table.y_step,
                   nominal_radius=r0, fields=fields, friction=c.friction, shear_modulus=shear, lookup=lookup,
                   two_point=c.two_point, wheelset_spin=c.wheelset_spin)
    components = []
    if crossing is not None:
        side = 1 if crossing.side == "right" else 0
        xe = transfer_position(table, side)
        if xe is not None and math.isfinite(xe):
            components.append(excitation.Component(rails=(side,), x=np.array([xe, xe]), z=np.zeros(2),
                                                   events=(xe,)))
    return c3, components
