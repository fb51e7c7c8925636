"""A crossing's rail top surface at any position along the track, and its section properties.

A crossing is given as cross-sections ("slices") of the crossing rail at
increasing positions: measured ones (:func:`vtirun.io.slices.read_slices`, e.g.
the UK 56E1 1:9.25 cast crossing) or designed ones
(:mod:`vtirun.profiles.parametric_crossing`). :class:`Crossing` turns them into
the running surface at any x, the input of the wheel-rail contact search.

Frames
------
Each slice is a right-hand *local* rail profile (:mod:`vtirun.profiles.polyline`):
y to the field side, z down, the plain rail's crown top at (0, 0). Through the
crossing the wing rail moves toward +y and the nose grows on the -y side of the
flangeway (:mod:`vtirun.profiles.slices` establishes this from the UK data).
The slices' own positions are the crossing's *data* coordinate, increasing in
the facing direction (switch toe -> wing rail -> nose -> heel).

A vehicle runs through it in one of two directions (thesis §2.1):

* ``"facing"``, from the switch toe toward the nose: wing rail first, then nose;
* ``"trailing"``, from the nose toward the switch toe: x reversed.

All methods take ``x`` [m] in the vehicle's direction of travel, measured from
the data origin: ``x = x_data`` facing, ``x = -x_data`` trailing. (Subtract the
crossing's position along the track first.) Beyond the first and the last
slice the end slices hold: a crossing data set begins and ends on plain rail.

Hand and side: on the through route of a right-hand (``"RH"``) turnout the
diverging route's left rail crosses the through route's *right* rail, so the
crossing is the right rail when facing; trailing, the vehicle's right is the
track's left, so the crossing is its left rail (LH the other way round). The
other rail is plain; the local profile is the same on either side (the wing
rail is always on the field side of the nose), :meth:`Crossing.rails_at`
mirrors it onto the left when needed.

Interpolation along x (thesis §5.3.2: "piecewise cubically interpolated")
-------------------------------------------------------------------------
All slices are resampled on one lateral grid (``dy``, 0.1 mm) with each
slice's own monotone cubic (:meth:`Profile.at`), and z is interpolated along x,
grid column by column, with scipy's ``PchipInterpolator``: a piecewise cubic,
C1, that passes through every slice. PCHIP rather than the C2 cubic spline
because it is *monotone between neighbouring slices*: at every y the surface
between two slices lies between their two heights, never above both. The
surface appears abruptly at the nose (from nothing to 23 mm below the crown
between x = 0.1140 and 0.1189 m in the UK data) and the slice spacing varies
from 5 mm to 25 m; a cubic spline through such columns overshoots, creating
bumps above the real rail that a minimum-gap search would find. PCHIP is also
local (four slices shape each interval), so a change at the nose does not ripple
into the plain rail.

Missing material
----------------
Slices have different lateral extents (the nose slices reach y = -42 mm, the
wing-rail slices start near the wing's gauge face, others end early). Beyond a
slice's ends there is no material: there the slice is continued by a steep face,
falling at ``FILL_SLOPE`` (dz/dy = 10) from its end point, down to
``NO_MATERIAL`` (0.1 m below the crown), deeper than any flangeway (55 mm) or
flange (~30 mm) reaches, so a minimum-gap search ignores it. A steep face, not a
jump straight to that depth: the contact search refines on cubic splines of the
profile, and a spline through a 0.1 m step on a 0.1 mm grid rings ~11 mm *above*
the rail next to it, while through the 10:1 face it rises 0.09 mm at most.
Interpolating along x from a slice without material to one with it makes the
new part (the nose tip) rise out of that depth within one slice interval. The
profiles returned therefore contain near-vertical faces where material ends:
evaluate them with the default monotone interpolation, or expect errors of that
order with cubic splines at those faces.

Section properties
------------------
The UK slices are open lines over the rail top (at most 55 mm deep of a rail
158 mm tall, first and last points apart), not closed cross-sections; and a
:class:`Profile`, a graph z(y), can never hold a closed outline. So bending
properties along a crossing come from a table, or from closed outlines given as
polygons: :func:`polygon_section` (shoelace formulas) and
:func:`sections_from_polygons`, which returns the
:class:`vtirun.model.rails.SectionTable` that the track model already
interpolates linearly between stations (:func:`vtirun.model.rails.section_field`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.interpolate import PchipInterpolator

from vtirun.model.rails import SectionTable
from vtirun.profiles.polyline import Profile, ProfileError
from vtirun.profiles.segments import FLANGEWAY_DEPTH, running_surfaces
from vtirun.profiles.sliceset import SliceSet
from vtirun.profiles.track import Sides, TrackLayout, gauge_point, place_rails

# Depth [m] below the crown that stands for "no material": below any flangeway
# floor (55 mm in the UK data) and any flange tip (~30 mm), so never in contact.
NO_MATERIAL = 0.1
# Slope dz/dy [-] of the face that continues a slice beyond its ends (see the
# module docstring: steep enough to mean "nothing here", not a spline-ringing step).
FILL_SLOPE = 10.0
# A rail slice in the local frame has its highest point near z = 0 (the UK
# crossing: within 3.4 mm). Beyond this [m] it is in some other frame or unit.
MAX_TOP_OFFSET = 0.025
# Lateral grid step [m] of the interpolated surface.
GRID_STEP = 1e-4
# Density of rail steel [kg/m^3]: 56E1, 71.69 cm^2 -> 56.28 kg/m (nominal 56.30).
STEEL_DENSITY = 7850.0

HANDS = ("RH", "LH")
DIRECTIONS = ("facing", "trailing")


class RunningSurface(NamedTuple):
    """One running surface (wing rail or nose) in a section, metres: its
    lateral extent y_start..y_end and its highest point (y_top, z_top)."""

    y_start: float
    y_end: float
    y_top: float
    z_top: float


def crossing_side(hand: str, direction: str) -> str:
    """``"right"`` or ``"left"``: the rail, in the vehicle's frame, that holds the
    crossing on the through route of a ``hand`` ("RH"/"LH") turnout run in
    ``direction`` ("facing"/"trailing"); see the module docstring."""
    hand_ = str(hand).upper()
    if hand_ not in HANDS:
        raise ValueError(f"hand must be one of {HANDS}, got {hand!r}")
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    return "right" if (hand_ == "RH") == (direction == "facing") else "left"


def sample_with_fill(profile: Profile, y: np.ndarray) -> np.ndarray:
    """z [m] of ``profile`` at lateral positions y (n,) [m]: its monotone cubic
    inside it, beyond its ends the steep "no material" face (``FILL_SLOPE``),
    everything capped at ``NO_MATERIAL``."""
    z = profile.at(y)
    z = np.where(y < profile.y[0], profile.z[0] + FILL_SLOPE * (profile.y[0] - y), z)
    z = np.where(y > profile.y[-1], profile.z[-1] + FILL_SLOPE * (y - profile.y[-1]), z)
    return np.minimum(z, NO_MATERIAL)


class Crossing:
    """The running surface of a crossing rail at any position.

    ``x`` (n,) [m] strictly increasing slice positions in the crossing's data
    coordinate (facing direction) and ``profiles`` one right-hand local rail
    Profile per position; n >= 2. ``hand`` "RH"/"LH" and ``direction``
    "facing"/"trailing" (module docstring). ``plain``: the other rail's local
    profile, by default the first slice (a crossing data set starts on plain
    rail). ``dy`` [m]: the lateral grid step. ``source``: the slices file, for
    messages.

    Attributes: ``slices`` (the SliceSet as given), ``side`` ("right"/"left"),
    ``y`` (n_y,) the lateral grid [m], ``x`` (n,) the slice positions in the
    travel direction [m], increasing.

    Raises :class:`ProfileError` naming ``source`` and the slice position for
    fewer than two slices, positions that do not increase (duplicates
    included), or a slice that is not a rail profile in the local frame.
    """

    def __init__(self, x, profiles, *, hand: str = "RH", direction: str = "facing",
                 plain: Profile | None = None, dy: float = GRID_STEP, source=None):
        self.side = crossing_side(hand, direction)
        self.hand, self.direction = str(hand).upper(), direction
        slices = SliceSet(x, profiles, source)  # checks: one per profile, increasing x
        if len(slices) < 2:
            raise ProfileError(f"a crossing needs at least 2 slices, got {len(slices)}", source)
        for k, (pos, p) in enumerate(slices, start=1):
            _check_slice(k, pos, p, source)
        if not dy > 0.0:
            raise ValueError(f"dy must be > 0 [m], got {dy!r}")
        self.slices = slices
        self.source = slices.source
        self.plain = slices.profiles[0] if plain is None else plain
        lo = min(p.y[0] for p in slices.profiles)
        hi = max(p.y[-1] for p in slices.profiles)
        self.y = lo + dy * np.arange(int(np.floor((hi - lo) / dy + 1e-9)) + 1)
        self.y.setflags(write=False)
        table = np.stack([sample_with_fill(p, self.y) for p in slices.profiles])
        self._along_x = PchipInterpolator(slices.x, table, axis=0, extrapolate=False)
        self.x = slices.x.copy() if direction == "facing" else -slices.x[::-1]
        self.x.setflags(write=False)

    @classmethod
    def from_slices(cls, slices: SliceSet, **options) -> "Crossing":
        """A Crossing from a :class:`SliceSet` (options as for the constructor)."""
        return cls(slices.x, slices.profiles, source=slices.source, **options)

    def __repr__(self) -> str:
        src = f", source={str(self.source)!r}" if self.source else ""
        return (f"Crossing({len(self.slices)} slices, x {self.x[0]:.4g}..{self.x[-1]:.4g} m, "
                f"{self.hand} {self.direction}, {self.side} rail{src})")

    def data_x(self, x):
        """The crossing's data coordinate [m] of travel positions x [m]."""
        x = np.asarray(x, dtype=float)
        return x if self.direction == "facing" else -x

    # -- the surface -------------------------------------------------------------

    def z_at(self, x) -> np.ndarray:
        """z [m] (down) of the surface on the grid ``y`` at travel positions x
        [m]: shape ``np.shape(x) + (n_y,)``. Vectorised: one call for a whole
        table of positions. Outside the slices the end slices hold."""
        xd = np.clip(self.data_x(x), self.slices.x[0], self.slices.x[-1])
        return self._along_x(xd)

    def surface_at(self, x: float) -> Profile:
        """The running surface at travel position x [m] as a right-hand local
        rail Profile on the grid ``y``, "no material" at depth ``NO_MATERIAL``."""
        return Profile(self.y, self.z_at(float(x)), kind="rail",
                       name=f"crossing x = {float(x):.4f} m", source=self.source)

    def segments_at(self, x: float, depth: float = FLANGEWAY_DEPTH) -> list[RunningSurface]:
        """The running surfaces at travel position x [m], in increasing y, by
        :func:`running_surfaces` (``depth`` [m]): one on plain and wing rail,
        [nose, wing rail] where both are present, one on the nose after."""
        surface = self.surface_at(x)
        out = []
        for y0, y1 in running_surfaces(surface, depth):
            inside = (surface.y >= y0) & (surface.y <= y1)
            i = int(np.argmin(np.where(inside, surface.z, np.inf)))
            out.append(RunningSurface(y0, y1, float(surface.y[i]), float(surface.z[i])))
        return out

    def top_along(self, y, x) -> np.ndarray:
        """z [m] (down) of the surface at lateral position(s) y [m] for travel
        positions x [m], shape ``np.shape(x) + np.shape(y)``: the rail top under
        a line along the track, e.g. to plot the dip a wheel rolls through. The
        same values as ``surface_at(x).at(y)``; NaN outside the grid."""
        rows = self.z_at(np.atleast_1d(np.asarray(x, dtype=float)))
        out = PchipInterpolator(self.y, rows, axis=1, extrapolate=False)(np.asarray(y, dtype=float))
        return out.reshape(np.shape(x) + np.shape(y))

    # -- in the track ------------------------------------------------------------

    def rails_at(self, x: float, layout: TrackLayout = TrackLayout()) -> Sides:
        """Left and right rails in the track frame at travel position x [m].

        The plain rail is placed as :func:`place_rails` places it (with the
        layout's inclination). The crossing rail is not inclined (its slices
        are its installed shape; cast crossings stand upright) and is moved by
        the one constant offset that puts the gauge point of its first slice at
        y = gauge/2, z = 0, so that the wing rail and the nose keep their
        measured lateral positions. Mirrored onto the left when ``side`` is left.
        """
        y_g, z_g = gauge_point(self.slices.profiles[0], layout.gauge_depth)
        crossing = self.surface_at(x).translate(0.5 * layout.gauge - y_g, -z_g)
        plain = place_rails(self.plain, layout)
        if self.side == "right":
            return Sides(left=plain.left, right=crossing)
        return Sides(left=crossing.mirror(), right=plain.right)

    def orient(self, table: SectionTable) -> SectionTable:
        """A section table whose stations are in the crossing's data coordinate,
        re-expressed in the travel coordinate (reversed when trailing)."""
        if self.direction == "facing":
            return table
        return SectionTable(-np.asarray(table.x, float)[::-1],
                            {k: np.asarray(v, float)[::-1] for k, v in table.values.items()})


def _check_slice(k: int, x: float, p, source) -> None:
    where = f"slice {k} (x = {x:.6g} m)"
    if not isinstance(p, Profile):
        raise ProfileError(f"{where}: not a profile but {type(p).__name__}", source)
    origin = f" from {p.source}" if p.source else ""
    if p.kind != "rail":
        raise ProfileError(f"{where}: a {p.kind} profile{origin}, a crossing needs rail slices",
                           source)
    top = float(p.z.min())
    if abs(top) > MAX_TOP_OFFSET:
        raise ProfileError(f"{where}: its highest point{origin} is at z = {top * 1e3:.1f} mm; a rail "
                           f"slice in the local frame has its top within {MAX_TOP_OFFSET * 1e3:.0f} mm "
                           "of z = 0 (another frame or units?)", source)


# -- section properties --------------------------------------------------------------

@dataclass(frozen=True)
class SectionProperties:
    """Of a closed cross-section: ``area`` [m^2]; centroid (``y_c``, ``z_c``) [m];
    second moments about the centroid [m^4]: ``i_vertical`` = int (z - z_c)^2 dA
    (bending in the vertical plane, about the lateral axis), ``i_lateral`` =
    int (y - y_c)^2 dA, and the product ``i_yz`` = int (y - y_c)(z - z_c) dA."""

    area: float
    y_c: float
    z_c: float
    i_vertical: float
    i_lateral: float
    i_yz: float


def polygon_section(y, z) -> SectionProperties:
    """Section properties of the closed polygon with vertices (y[i], z[i]) [m],
    shapes (n,), n >= 3, in either orientation; the last vertex may repeat the
    first. Green's theorem on each edge (shoelace formulas); the polygon must
    not cross itself (not checked)."""
    y, z = np.asarray(y, dtype=float), np.asarray(z, dtype=float)
    if y.ndim != 1 or y.shape != z.shape:
        raise ProfileError(f"polygon: y and z must be 1-D of equal length, got {y.shape} and {z.shape}")
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(z))):
        raise ProfileError("polygon: coordinates must be finite")
    if y.size > 1 and y[0] == y[-1] and z[0] == z[-1]:
        y, z = y[:-1], z[:-1]
    if y.size < 3:
        raise ProfileError(f"polygon: {y.size} vertices, a closed section needs at least 3")
    # about a point inside the polygon's box, so the sums do not cancel
    y0, z0 = float(y.mean()), float(z.mean())
    a, b = y - y0, z - z0
    a1, b1 = np.roll(a, -1), np.roll(b, -1)
    cross = a * b1 - a1 * b
    area = cross.sum() / 2.0
    if not abs(area) > 1e-12 * max(np.ptp(a), np.ptp(b)) ** 2:
        raise ProfileError("polygon: zero area (its vertices are collinear or repeat)")
    ya = ((a + a1) * cross).sum() / (6.0 * area)
    zb = ((b + b1) * cross).sum() / (6.0 * area)
    # the sums carry the orientation's sign, as the area does; dividing it out
    sign = 1.0 if area > 0 else -1.0
    izz = sign * ((b * b + b * b1 + b1 * b1) * cross).sum() / 12.0
    iyy = sign * ((a * a + a * a1 + a1 * a1) * cross).sum() / 12.0
    iyz = sign * ((a * b1 + 2.0 * a * b + 2.0 * a1 * b1 + a1 * b) * cross).sum() / 24.0
    area = abs(area)
    return SectionProperties(area=area, y_c=y0 + ya, z_c=z0 + zb,
                             i_vertical=izz - area * zb * zb, i_lateral=iyy - area * ya * ya,
                             i_yz=iyz - area * ya * zb)


def sections_from_polygons(x, polygons, density: float = STEEL_DENSITY) -> SectionTable:
    """A section table (area, mass, i_vertical, i_lateral) from closed outlines:
    ``x`` (n,) [m] increasing stations, ``polygons`` n pairs (y, z) of vertex
    arrays [m], ``density`` [kg/m^3] for the mass per metre. The track model
    interpolates it linearly between the stations
    (:func:`vtirun.model.rails.section_field`)."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size != len(polygons) or x.size < 2:
        raise ProfileError(f"sections need one polygon per station and at least 2 stations, got "
                           f"{x.size} stations and {len(polygons)} polygons")
    if np.any(np.diff(x) <= 0.0):
        raise ProfileError("section stations must increase strictly")
    props = [polygon_section(py, pz) for py, pz in polygons]
    area = np.array([p.area for p in props])
    return SectionTable(x, {"area": area, "mass": density * area,
                            "i_vertical": np.array([p.i_vertical for p in props]),
                            "i_lateral": np.array([p.i_lateral for p in props])})
