"""Contact tables along the track: the rigid contact geometry of a wheelset,
tabulated over the travel position x and the lateral displacement y_w, for the
compiled time-step loop (a crossing panel, or plain line).

What is tabulated
-----------------
At each table position x_i (n_x,) [m], increasing, in the travel coordinate of
:meth:`vtirun.profiles.crossing.Crossing.rails_at`, the rails there are searched
(:class:`~vtirun.contact.geometry.ContactSearch`) at zero roll on one uniform
grid y_w = y_start + j y_step (n_y,) [m], as :mod:`vtirun.contact.tables` does
for one rail pair. Every quantity is stored per side (0 left, 1 right) in ONE
C-contiguous float64 array ``packed`` of shape (N_FIELDS, 2, n_x, n_y), indexed
by the module constants:

==========  ==================================================================
GAP         vertical gap [m] of the wheel at nominal height (how far the
            wheelset must move down to touch, geometry.py) minus ``gap_ref``,
            the gap of the centred wheelset (y_w = 0) at the first table
            position, per side: plain track gives 0; > 0 means the rail is
            further away than on the reference plain line (a dip)
GAP_ROLL    d(gap)/d(roll) [m/rad] at zero roll (geometry.py)
GAP_SLOPE   d(gap)/d(y_w) [-]
ANGLE       contact angle relative to the axle [rad] (geometry.py convention)
RADIUS      rolling radius [m]
Y_RAIL      lateral position of the contact on the rail, track frame [m]
Y_WHEEL     lateral position on the wheel, its local frame [m]
K_H         Hertz constant [m/N^(2/3)], delta = K_H P^(2/3)
CA, CB      semi-axis constants [m/N^(1/3)]: a = CA P^(1/3) along x, b = CB P^(1/3)
C11..C33    Kalker's coefficients C11, C22, C23, C33 [-] at a/b = CA/CB
==========  ==================================================================

and the same 14 quantities of the second contact point, ``SECOND`` rows on
(GAP2, GAP_ROLL2, ..., C33_2; the two-point rule of geometry.py), NaN where
there is none and everywhere unless built with ``two_point=True``. K_H, CA, CB
and the Kalker coefficients are NaN where Hertz does not apply (a conformal,
non-convex gap).

Roll
----
As in :mod:`vtirun.contact.tables`: the table is read at the equivalent lateral
displacement y_e = y_w - r0 roll and the gap (both points) corrected at first
order, gap += roll (gap_roll + r0 gap_slope); the rest are zero-roll values at
y_e. Errors as measured there (median 0.2 um at 1 mrad on the tread).

Why tables at the slice positions and linear interpolation in x
---------------------------------------------------------------
The rail surface of a :class:`~vtirun.profiles.crossing.Crossing` is continuous
in x (PCHIP through the slices), and the gap, the minimum over the wheel of a
continuous distance, is continuous in x too, also where the minimum moves from
the wing rail to the nose: there the two local minima are equal, and the gap
only has a kink. So linear interpolation of GAP between neighbouring positions
has the error of interpolating a continuous, piecewise smooth function: h^2/8
times its curvature along x, or about h/4 times the change of slope at a kink,
h the interval. Away from kinks that is small (the median error measured below
is under 1 nm); at a kink it is what limits,
and it is one-sided: the interpolated gap cuts the corner of the peak, so the
table's wheel drops a little less than the rigid one.

Measured on the UK 1:9.25 crossing (uk_crossing.slcs; S1002, upright rails,
1435/1360 mm), GAP of the table minus a direct ContactSearch on
Crossing.rails_at(x) at 200 x from -0.5 to 1.5 m, y_w = 0 and +-3 mm:

* the slices over -75..50 m plus :func:`crossing_positions` at 50 mm (150
  positions, built in 3.7 s): median < 1 nm, 95 % below 5.2 um, 99 % below
  25 um, max 88 um, at the transfer kink (x = 0.27..0.29 m, slices 20 mm
  apart; the slope of the gap along x changes by ~0.016 there) and at the
  crank of the wing rail (x = -0.41 m, 33 mm apart);
* every 10 mm (370 positions, 9.6 s): 95 % below 0.7 um, max 42 um (the kink
  error falls only like h);
* ``refine=5e-6, refine_y=(-5e-3, 5e-3)`` (283 positions, 10.2 s): 99 %
  below 2.9 um, max 8.2 um.

The centred wheel there dips by ~1.0 mm (GAP from -0.61 mm over the raised
wing rail to +0.38 mm at x = 0.277 m, direct search) before the nose takes it
(-0.40 mm at 0.5 m); the plain slice positions give a peak of +0.28 mm, ~10 %
of the dip short over one slice interval, and ``refine`` brings that to ~1 %. Use refine (and the cache,
:mod:`vtirun.io.table_cache`) where the impact at the nose matters.

The contact *position* and *angle* jump where the contact moves from one rail
to the other; linear interpolation smears that jump over the one table
interval that holds it (20 mm at the UK crossing's transfer, 5 mm where its
nose appears, less with ``refine``), as the y_w interpolation of tables.py does over one grid step. The
time-step loop sees a fast ramp instead of a step; with the two-point option
both points are available where both are within the tolerance.

Positions where no contact exists
---------------------------------
Large |y_w| in a crossing can put the wheel's field-side edge on the wing rail
(on the UK crossing at x = 0.3 m for y_w < -14.2 mm); the search raises
:class:`~vtirun.contact.geometry.ContactGeometryError` there. ``invalid="nan"``
stores NaN for such rows instead; :func:`lookup_track` flags a NaN cell
(status 2). A centred wheelset (y_w = 0) without contact is always an error,
naming x and y_w: the rails are wrong (a gauge far too wide), not the grid,
or the rigid profiles cannot carry the wheel there: a raised or far diverging
wing rail can carry the centred wheel beyond the end of its defined tread (the
default :class:`~vtirun.profiles.parametric_crossing.CrossingDesign` puts the
bare S1002's field-side end on the wing rail at x ~ 0.26..0.34 m). Scenarios
therefore continue the wheel by its rim's rounded corner
(:mod:`vtirun.profiles.wheel_rim`, ``contact.rim_edge``), on which such a contact
is a tangency.

Units: metres, radians, newtons. Shapes: x (n_x,), packed (N_FIELDS, 2, n_x,
n_y), lookup out (N_FIELDS, 2).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, fields

import numba
import numpy as np

from vtirun.contact.creep import kalker_coefficients
from vtirun.contact.geometry import (
    NOMINAL_RADIUS,
    SEARCH_STEP,
    TWO_POINT_SEPARATION,
    TWO_POINT_TOL,
    ContactGeometryError,
    ContactSearch,
    WheelContact,
)
from vtirun.contact.wheel_envelope import wheel_envelope as envelope
from vtirun.profiles.polyline import Profile
from vtirun.profiles.track import TrackLayout

#: a nearly conformal contact (lateral relative curvature below this times the
#: longitudinal one) is tabulated as the Hertz contact at that ratio
#: (:func:`vtirun.contact.hertz.wheel_rail_constants`): a rounded nose under a concave
#: flange root is otherwise a Hertz constant of NaN that stops a run
CONFORMAL_RATIO = 0.1

# -- fields ------------------------------------------------------------------------

#: The quantities of one contact point, in packed order.
POINT_FIELDS = ("gap", "gap_roll", "gap_slope", "angle", "radius", "y_rail", "y_wheel",
                "k_h", "ca", "cb", "c11", "c22", "c23", "c33")
(GAP, GAP_ROLL, GAP_SLOPE, ANGLE, RADIUS, Y_RAIL, Y_WHEEL,
 K_H, CA, CB, C11, C22, C23, C33) = range(len(POINT_FIELDS))
#: Row offset of the second point's block: GAP2 = GAP + SECOND, etc.
SECOND = len(POINT_FIELDS)
(GAP2, GAP_ROLL2, GAP_SLOPE2, ANGLE2, RADIUS2, Y_RAIL2, Y_WHEEL2,
 K_H2, CA2, CB2, C11_2, C22_2, C23_2, C33_2) = range(SECOND, 2 * SECOND)
#: All field names in packed order ("gap", ..., "c33", "gap2", ..., "c33_2").
FIELDS = POINT_FIELDS + tuple(n + ("_2" if n[-1].isdigit() else "2") for n in POINT_FIELDS)
N_FIELDS = len(FIELDS)

#: lookup_track status codes.
OK, OUTSIDE, NAN_CELL = 0, 1, 2

#: Bumped whenever what a table holds or how it is computed changes, so that
#: cached tables of an older version are never used (part of the cache key).
FORMAT_VERSION = 4

# lookup_track accepts y_w this far [grid steps] outside the grid: rounding of the ends.
_EDGE = 1e-9
# Largest difference [m] between two rail surfaces that still counts as the same rail.
_SAME_RAIL = 1e-9


@dataclass(frozen=True)
class TrackContactTable:
    """Contact tables at the positions ``x`` (n_x,) [m] on the grid y_w =
    ``y_start`` + j ``y_step`` [m], j < n_y; ``packed`` (N_FIELDS, 2, n_x, n_y)
    as in the module docstring; ``gap_ref`` (2,) [m] the gap subtracted from
    GAP and GAP2; ``nominal_radius`` r0 [m]; ``two_point`` whether the second
    points were kept. For n_x = 1 the table is constant in x."""

    x: np.ndarray
    y_start: float
    y_step: float
    packed: np.ndarray
    gap_ref: np.ndarray
    nominal_radius: float
    two_point: bool = False

    @property
    def y_w(self) -> np.ndarray:
        """The y_w grid (n_y,) [m]."""
        return self.y_start + self.y_step * np.arange(self.packed.shape[3])

    def field(self, name: str) -> np.ndarray:
        """One quantity by name (FIELDS), a view (2, n_x, n_y)."""
        return self.packed[FIELDS.index(name)]

    def lookup(self, x: float, y_w: float, roll: float, out: np.ndarray) -> int:
        """:func:`lookup_track` on this table; ``out`` (N_FIELDS, 2). Returns the status."""
        return lookup_track(self.packed, self.x, self.y_start, self.y_step, self.nominal_radius,
                            float(x), float(y_w), float(roll), out)

    def at(self, x: float, y_w: float, roll: float = 0.0) -> tuple[dict[str, np.ndarray], int]:
        """(name -> (left, right) values, status) at ``x``, ``y_w`` [m], ``roll`` [rad]."""
        out = np.empty((N_FIELDS, 2))
        status = self.lookup(x, y_w, roll, out)
        return {name: out[q] for q, name in enumerate(FIELDS)}, status

    def arrays(self) -> dict[str, np.ndarray | np.generic]:
        """Everything as named arrays (what a cache stores)."""
        return dict(x=self.x, y_start=np.float64(self.y_start), y_step=np.float64(self.y_step),
                    packed=self.packed, gap_ref=self.gap_ref,
                    nominal_radius=np.float64(self.nominal_radius),
                    two_point=np.bool_(self.two_point), format_version=np.int64(FORMAT_VERSION))

    @classmethod
    def from_arrays(cls, arrays) -> "TrackContactTable":
        """The table from :meth:`arrays` (e.g. read back from a cache); raises
        ValueError if they are not a table of this FORMAT_VERSION."""
        try:
            version = int(arrays["format_version"])
            x = np.ascontiguousarray(arrays["x"], dtype=float)
            packed = np.ascontiguousarray(arrays["packed"], dtype=float)
            table = cls(x, float(arrays["y_start"]), float(arrays["y_step"]), packed,
                        np.asarray(arrays["gap_ref"], dtype=float),
                        float(arrays["nominal_radius"]), bool(arrays["two_point"]))
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"not a contact table: {err}") from err
        if version != FORMAT_VERSION:
            raise ValueError(f"contact table format {version}, expected {FORMAT_VERSION}")
        if (x.ndim != 1 or packed.ndim != 4 or packed.shape[:3] != (N_FIELDS, 2, x.size)
                or packed.shape[3] < 2 or table.gap_ref.shape != (2,)):
            raise ValueError(f"contact table of inconsistent shapes x {x.shape}, packed "
                             f"{packed.shape}")
        return table


# -- building ----------------------------------------------------------------------

def _yz(profile) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(profile, Profile):
        return profile.y, profile.z
    y, z = profile
    return np.asarray(y, dtype=float), np.asarray(z, dtype=float)


def table_key(rails, x, wheel, layout: TrackLayout, grid: tuple[float, float, int],
              options: dict) -> str:
    """SHA-256 (hex) of everything that determines a table: FORMAT_VERSION, the
    positions x, every rail pair ``rails`` (n_x pairs of Profiles or (y, z)),
    the wheel(s), the layout, the grid (y_min, y_step, n_y) and the builder's
    ``options`` (name -> scalar)."""
    h = hashlib.sha256()

    def add(label: str, data) -> None:
        h.update(label.encode())
        if isinstance(data, np.ndarray):
            a = np.ascontiguousarray(data, dtype=np.float64)
            h.update(str(a.shape).encode())
            h.update(a.tobytes())
        else:
            h.update(repr(data).encode())

    add("format", FORMAT_VERSION)
    add("x", np.asarray(x, dtype=float))
    wheels = wheel if isinstance(wheel, (tuple, list)) and len(wheel) == 2 and all(
        isinstance(w, Profile) for w in wheel) else (wheel,)
    for w in wheels:
        for a in _yz(w):
            add("wheel", a)
    add("layout", tuple((f.name, getattr(layout, f.name)) for f in fields(layout)))
    add("grid", tuple(float(v) for v in grid))
    add("options", tuple(sorted(options.items())))
    for pair in rails:
        for side in pair:
            for a in _yz(side):
                add("rail", a)
    return h.hexdigest()


def _grid_rows(point: WheelContact) -> WheelContact:
    """The grid's columns of a search that had the centred wheelset appended."""
    return WheelContact(**{f.name: getattr(point, f.name)[:, :-1] for f in fields(WheelContact)})


def _fill_point(out: np.ndarray, point: WheelContact, e: float, nu: float) -> None:
    """Fill one point's 14 rows of ``out`` (14, 2, n) from ``point`` (arrays (2, n))."""
    out[GAP] = point.gap
    out[GAP_ROLL] = point.gap_roll
    out[GAP_SLOPE] = point.gap_slope
    out[ANGLE] = point.angle
    out[RADIUS] = point.rolling_radius
    out[Y_RAIL] = point.y_rail
    out[Y_WHEEL] = point.y_wheel
    out[K_H], out[CA], out[CB] = point.hertz_constants(e, nu, CONFORMAL_RATIO)
    ratio = out[CA] / out[CB]
    hertz = np.isfinite(ratio)
    out[C11:C33 + 1] = np.nan
    if hertz.any():
        out[C11:C33 + 1, hertz] = np.array(kalker_coefficients(ratio[hertz], nu))


def track_contact_table(rails_at, x, wheel, layout: TrackLayout = TrackLayout(),
                        y_min: float = -0.015, y_max: float = 0.015, y_step: float = 2.5e-4,
                        nominal_radius: float = NOMINAL_RADIUS, two_point: bool = False,
                        e: float = 2.1e11, nu: float = 0.3, *, invalid: str = "raise",
                        gap_ref=None, refine: float | None = None, min_spacing: float = 5e-4,
                        refine_y: tuple[float, float] | None = None,
                        tol: float = TWO_POINT_TOL, separation: float = TWO_POINT_SEPARATION,
                        step: float = SEARCH_STEP, rail_spline: str = "pchip",
                        curvature_window: float = 0.0, wheel_envelope: bool = False,
                        cache=None) -> TrackContactTable:
    """Tabulate the contact along the track.

    ``rails_at(x)`` -> (left, right) rail Profiles (or (y, z) arrays) in the
    track frame at travel position x [m], e.g. ``lambda x:
    crossing.rails_at(x, layout)``; ``x`` (n_x,) [m] strictly increasing table
    positions (n_x = 1: constant along the track), e.g. from
    :func:`crossing_positions`. ``wheel``, ``layout``, ``nominal_radius`` r0
    [m], ``step`` [m], ``rail_spline`` and ``curvature_window`` [m] as for
    :class:`~vtirun.contact.geometry.ContactSearch` (default ``"pchip"``, which
    crossing slices need; see there). The grid y_w = y_min .. y_max [m] by
    ``y_step`` [m] (n_y = (y_max - y_min)/y_step + 1, rounded, >= 2).
    ``two_point``, ``tol``, ``separation``: the second points (geometry.py).
    Hertz and Kalker for steel of modulus ``e`` [Pa] and Poisson's ratio ``nu``.

    ``invalid``: ``"raise"`` (default) raises ContactGeometryError, naming x
    and y_w, at the first grid row without a valid contact; ``"nan"`` stores
    NaN rows there. Either way a centred wheelset (y_w = 0) without contact
    raises.

    ``gap_ref``: (2,) [m] the reference gap subtracted from GAP and GAP2; by
    default the centred wheelset's gap at x[0] (which should be plain rail).
    Pass a plain-line table's ``gap_ref`` to put several tables on one datum.

    ``refine`` [m]: None (default) tabulates at ``x`` only. A tolerance adds
    positions where linear interpolation of GAP misses the direct search by
    more than it at the middle of an interval (checked on every y_w row),
    halving down to ``min_spacing`` [m]: the kink where the contact moves from
    the wing rail to the nose needs that (module docstring). ``refine_y``
    (lo, hi) [m] checks only y_w in that range (default all): flange contacts
    at large |y_w| on a diverging wing rail change fast along x and would
    otherwise ask for most of the added positions. Intervals over which the
    rails do not change are not checked.

    ``wheel_envelope``: the table as the wheel's circle of radius ``nominal_radius``
    meets the rail along x (:mod:`vtirun.contact.wheel_envelope`) instead of the
    cross-section under its centre: a wheel rolls onto a blunt nose tip and bridges a
    short dip.

    ``cache``: None (build every time) or an object with ``get(key)`` ->
    arrays or None and ``put(key, arrays)`` (e.g.
    :class:`vtirun.io.table_cache.FileTableCache`); the key is
    :func:`table_key` of all the inputs. A cached entry that is not a valid
    table is rebuilt and replaced.
    """
    x, n_y = _grid(x, y_min, y_max, y_step, refine, min_spacing)
    y_w = float(y_min) + float(y_step) * np.arange(n_y)
    rails = [tuple(rails_at(float(xi))) for xi in x]
    if gap_ref is not None:
        gap_ref = np.array(gap_ref, dtype=float).reshape(2)
    options = dict(two_point=bool(two_point), e=float(e), nu=float(nu), invalid=invalid,
                   tol=float(tol), separation=float(separation), step=float(step),
                   rail_spline=rail_spline, nominal_radius=float(nominal_radius),
                   curvature_window=float(curvature_window), wheel_envelope=bool(wheel_envelope),
                   gap_ref=None if gap_ref is None else tuple(gap_ref.tolist()),
                   refine=refine, min_spacing=float(min_spacing),
                   refine_y=None if refine_y is None else tuple(float(v) for v in refine_y))
    key = None
    if cache is not None:
        key = table_key(rails, x, wheel, layout, (y_min, y_step, n_y), options)
        cached = _from_cache(cache, key, x, n_y)
        if cached is not None:
            return cached

    def row(xi, pair, y):
        """(N_FIELDS, 2, y.size) quantities and the centred gaps (2,) at xi."""
        return _table_row(xi, pair, y, wheel, layout, nominal_radius, step, rail_spline,
                          two_point, tol, separation, invalid, e, nu, curvature_window)

    row_blocks, centred = zip(*(row(xi, pair, y_w) for xi, pair in zip(x, rails)))
    positions, blocks = list(x), list(row_blocks)
    if refine is not None:
        check = np.arange(n_y)  # every row: the transfer kink moves with y_w (every 4th left 13 um)
        if refine_y is not None:
            check = check[(y_w[check] >= refine_y[0]) & (y_w[check] <= refine_y[1])]
        positions, blocks = _refine_positions(positions, blocks, rails, rails_at, row, y_w,
                                              check, refine, min_spacing)
    if gap_ref is None:
        gap_ref = centred[0]
    packed = np.stack(blocks, axis=2)                  # (N_FIELDS, 2, n_x, n_y)
    if wheel_envelope:
        packed = envelope(packed, np.asarray(positions, float), nominal_radius, SECOND, GAP,
                          SECOND if two_point else None)
    packed[GAP] -= gap_ref[:, None, None]
    packed[GAP2] -= gap_ref[:, None, None]
    table = TrackContactTable(np.array(positions), float(y_min), float(y_step),
                              np.ascontiguousarray(packed), gap_ref, float(nominal_radius),
                              bool(two_point))
    if cache is not None:
        cache.put(key, table.arrays())
    return table


def _grid(x, y_min: float, y_max: float, y_step: float, refine, min_spacing: float) -> tuple[np.ndarray, int]:
    """The table positions x as a checked (n_x,) array [m] and the number of lateral
    grid rows n_y; ValueError on a grid :func:`track_contact_table` cannot lay out."""
    x = np.array(x, dtype=float, ndmin=1)
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise ValueError(f"x must be a finite scalar or 1-D array, got shape {x.shape}")
    if np.any(np.diff(x) <= 0.0):
        raise ValueError("table positions x must increase strictly")
    if not (y_step > 0.0 and y_max > y_min):
        raise ValueError(f"need y_step > 0 and y_max > y_min, got {y_min!r}..{y_max!r} by {y_step!r}")
    if refine is not None and not (refine > 0.0 and min_spacing > 0.0):
        raise ValueError(f"refine and min_spacing must be > 0 [m], got {refine!r}, {min_spacing!r}")
    return x, int(round((y_max - y_min) / y_step)) + 1


def _from_cache(cache, key: str, x: np.ndarray, n_y: int) -> TrackContactTable | None:
    """The cached table of ``key``, or None when there is none or the entry is not a
    table of this grid (it is then rebuilt and replaced)."""
    hit = cache.get(key)
    if hit is None:
        return None
    try:
        table = TrackContactTable.from_arrays(hit)
    except ValueError:
        return None
    if table.packed.shape[3] == n_y and table.x[0] == x[0] and table.x[-1] == x[-1]:
        return table
    return None


def _table_row(xi, pair, y, wheel, layout, nominal_radius, step, rail_spline, two_point, tol,
               separation, invalid, e, nu, curvature_window=0.0):
    """One position's table rows (N_FIELDS, 2, y.size), GAP not yet referenced,
    and the centred wheelset's gaps (2,). The centred wheelset is searched with
    the grid, as one extra row, for the reference gap and the "no rail at all"
    check."""
    search = ContactSearch(pair[0], pair[1], wheel, layout, nominal_radius, step, rail_spline,
                           curvature_window)
    try:
        first, second = search.search(np.append(y, 0.0), 0.0, tol=tol, separation=separation,
                                      invalid=invalid)
        if np.isnan(first.gap[:, -1]).any():
            search.search(np.array([0.0]))   # raises, with the reason
    except ContactGeometryError as failed:
        err = failed
        try:  # a centred wheelset without contact is the more telling message
            search.search(np.array([0.0]))
        except ContactGeometryError as centred:
            err = centred
        raise ContactGeometryError(f"contact table at x = {xi:.4f} m: {err}",
                                   err.side, err.y) from err
    block = np.full((N_FIELDS, 2, y.size), np.nan)
    _fill_point(block[:SECOND], _grid_rows(first), e, nu)
    if two_point:
        _fill_point(block[SECOND:], _grid_rows(second), e, nu)
    return block, first.gap[:, -1].copy()


def _refine_positions(positions, blocks, rails, rails_at, row, y_w, check, refine, min_spacing):
    """Positions and blocks with midpoints added where GAP's linear
    interpolation misses by more than ``refine`` [m] at the y_w indices ``check``."""
    out_x, out_b = [positions[0]], [blocks[0]]
    for k in range(len(positions) - 1):
        if all(np.array_equal(a, b) for p, q in zip(rails[k], rails[k + 1])
               for a, b in zip(_yz(p), _yz(q))):
            out_x.append(positions[k + 1])
            out_b.append(blocks[k + 1])
            continue
        # depth-first halving of [a, b]; the accepted positions come out in order
        stack = [(positions[k + 1], blocks[k + 1]), (positions[k], blocks[k])]
        while len(stack) > 1:
            (a, block_a), (b, block_b) = stack[-1], stack[-2]
            mid = 0.5 * (a + b)
            if b - a >= 2.0 * min_spacing:
                pair = tuple(rails_at(mid))
                coarse, _ = row(mid, pair, y_w[check])
                guess = 0.5 * (block_a[GAP][:, check] + block_b[GAP][:, check])
                miss = np.abs(coarse[GAP] - guess)
                if np.any(miss[np.isfinite(miss)] > refine):
                    stack.insert(len(stack) - 1, (mid, row(mid, pair, y_w)[0]))
                    continue
            stack.pop()
            out_x.append(b)
            out_b.append(block_b)
    return out_x, out_b


def crossing_positions(crossing, x_min: float, x_max: float, max_spacing: float = 0.05
                       ) -> np.ndarray:
    """Table positions [m] (travel coordinate, increasing) for ``crossing``
    (a :class:`~vtirun.profiles.crossing.Crossing`) over [x_min, x_max]: x_min,
    x_max and every slice position between them, plus evenly spaced extra
    positions in each interval longer than ``max_spacing`` [m] over which the
    surface changes. Where it does not (plain rail between identical slices,
    and beyond the end slices, which hold), linear interpolation is exact
    (PCHIP is constant between equal neighbouring slices), and no extra
    position is added."""
    if not (max_spacing > 0.0 and x_max > x_min):
        raise ValueError(f"need max_spacing > 0 and x_max > x_min, got {max_spacing!r}, "
                         f"{x_min!r}..{x_max!r}")
    inside = crossing.x[(crossing.x > x_min) & (crossing.x < x_max)]
    points = np.concatenate(([float(x_min)], inside, [float(x_max)]))
    z = crossing.z_at(points)                       # (n, n_grid)
    out = [points[:1]]
    for k in range(points.size - 1):
        a, b = points[k], points[k + 1]
        changes = np.nanmax(np.abs(z[k + 1] - z[k])) > _SAME_RAIL
        parts = math.ceil((b - a) / max_spacing - 1e-9) if changes else 1
        out.append(np.linspace(a, b, parts + 1)[1:])
    return np.concatenate(out)


# -- the compiled lookup -----------------------------------------------------------

@numba.njit(cache=True, inline="always")
def _lerp(a, b, f):
    # f == 0 must not read b: it may be a NaN row next to a valid grid node.
    return a if f == 0.0 else a + f * (b - a)


@numba.njit(cache=True)
def lookup_track(packed, x_tab, y_start, y_step, nominal_radius, x, y_w, roll, out):
    """The contact at travel position ``x`` [m], lateral displacement ``y_w``
    [m] and roll ``roll`` [rad] from ``packed`` (n_fields, 2, n_x, n_y) at the
    positions ``x_tab`` (n_x,) on the grid y_start + j y_step [m], into ``out``
    (n_fields, 2): linear in x between the neighbouring positions (binary
    search; clamped to the end positions outside them) and in y_w at y_w -
    nominal_radius * roll, the gaps corrected for the roll (module docstring).

    Returns a status: 0 ok; 1 y_w - r0 roll outside the grid (``out`` then holds
    the values at the nearest end of the grid); 2 a NaN in a first-point field
    (a row without contact, or no Hertz ellipse). No allocation; compiled,
    callable from Python and from other numba code."""
    n_f, _, n_x, n_y = packed.shape
    status = 0
    t = (y_w - nominal_radius * roll - y_start) / y_step
    if not (-_EDGE <= t <= n_y - 1 + _EDGE):        # also NaN
        status = 1
        t = 0.0 if not t > 0.0 else n_y - 1.0
    j = min(max(int(math.floor(t)), 0), n_y - 2)
    fy = min(max(t - j, 0.0), 1.0)
    if fy == 1.0:                                     # at the last node: read it, not past it
        j, fy = j + 1, 0.0
    i, fx = 0, 0.0
    if n_x > 1:
        if x >= x_tab[n_x - 1]:
            i = n_x - 1
        elif x > x_tab[0]:
            lo, hi = 0, n_x - 1
            while hi - lo > 1:
                mid = (lo + hi) >> 1
                if x_tab[mid] <= x:
                    lo = mid
                else:
                    hi = mid
            i = lo
            fx = (x - x_tab[i]) / (x_tab[i + 1] - x_tab[i])
    j1 = min(j + 1, n_y - 1)
    i1 = min(i + 1, n_x - 1)
    for q in range(n_f):
        for k in range(2):
            v = _lerp(packed[q, k, i, j], packed[q, k, i, j1], fy)
            if fx != 0.0:
                v = _lerp(v, _lerp(packed[q, k, i1, j], packed[q, k, i1, j1], fy), fx)
            out[q, k] = v
    for p in range(0, n_f, SECOND):
        for k in range(2):
            out[p + GAP, k] += roll * (out[p + GAP_ROLL, k] + nominal_radius * out[p + GAP_SLOPE, k])
    if status == 0:
        for q in range(min(SECOND, n_f)):
            for k in range(2):
                if math.isnan(out[q, k]):
                    return 2
    return status


@numba.njit(cache=True)
def lookup_many(packed, x_tab, y_start, y_step, nominal_radius, xs, ys, roll, out):
    """:func:`lookup_track` at the positions xs, ys (n,) [m] in turn, into ``out``
    (n_fields, 2) (the last one stays there); returns how many lookups failed."""
    bad = 0
    for n in range(xs.size):
        bad += lookup_track(packed, x_tab, y_start, y_step, nominal_radius, xs[n], ys[n], roll, out) != 0
    return bad


def sample(packed, x_tab, y_start, y_step, nominal_radius, xs, ys, roll: float = 0.0) -> np.ndarray:
    """Every field at the positions xs, ys (n,) [m] (wheelset roll ``roll`` [rad]):
    (n, N_FIELDS, 2), NaN where the lookup fails. For comparing two tables (or a table
    and the online search) along a run's trajectory."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    out = np.full((xs.size, packed.shape[0], 2), np.nan)
    one = np.empty((packed.shape[0], 2))
    for n in range(xs.size):
        if lookup_track(packed, x_tab, y_start, y_step, nominal_radius, float(xs[n]), float(ys[n]), roll, one) == OK:
            out[n] = one
    return out
