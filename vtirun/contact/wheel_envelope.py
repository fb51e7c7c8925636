"""The contact table as a round wheel meets the rail along the track.

A contact table holds, at each position x, the contact found in the cross-section
under the wheel centre: a wheel as thin as a disc seen end on. A real wheel is a
circle of rolling radius R in the x-z plane too, and where the rail changes within a
contact length it touches ahead of (or behind) its centre: it rolls onto a blunt nose
tip over sqrt(2 R h) (35 mm for a 1.3 mm step under a 0.46 m wheel) where the
cross-section model lifts it within the 1 mm between two slices, and it bridges a
short dip instead of dropping into it. :func:`wheel_envelope` turns the table into
what the circle sees::

    gap_R(x) = min over x' of  gap(x') + R - sqrt(R^2 - (x' - x)^2)

over the rail within R of x (linear between table positions, as the lookup reads
it), and takes every other quantity of the contact point (position, angle, radius,
Hertz and Kalker constants) at the minimising x', where the wheel touches. Where the gap does not change along x the
table is unchanged; on a ramp of slope s the contact sits s R ahead and the gap is
lower by about R s^2 / 2 (23 um at 1 %), as for the rigid wheel. The longitudinal
tilt of the contact normal that goes with a contact ahead of the centre is not
modelled (the table has no field for it): its force is N sin(s), a few per cent of N
on the steepest ramps.

Shapes: ``packed`` (n_fields, 2, n_x, n_y) with the gap of the first point in row
``gap_row`` and, if ``second`` is given, the second point's fields from row
``second``; ``x`` (n_x,) increasing [m].
"""

from __future__ import annotations

import numpy as np


def _shift(x: np.ndarray, radius: float, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For offset k in table positions: indices i (targets), j = i + k (sources) and
    the drop R - sqrt(R^2 - (x_j - x_i)^2) [m], inf where |x_j - x_i| >= R."""
    n = x.size
    i = np.arange(max(0, -k), min(n, n - k))
    j = i + k
    d = np.abs(x[j] - x[i])
    with np.errstate(invalid="ignore"):
        drop = np.where(d < radius, radius - np.sqrt(np.maximum(radius * radius - d * d, 0.0)), np.inf)
    return i, j, drop


def _segments(x: np.ndarray, gap: np.ndarray, valid: np.ndarray, radius: float, k: int):
    """For segment offset k: targets i, segments [x_j, x_j+1] with j = i + k, and the
    circle's lowest point over the segment's linear gap, (value, fraction along the
    segment, drop) (2, len(i), n_y) each: the circle meets a linear piece where its own
    slope equals the piece's, x' = x_i - s R (parabola; then clipped to the piece and
    valued with the circle)."""
    n = x.size
    i = np.arange(max(0, -k), min(n, n - 1 - k))
    j = i + k
    dx = (x[j + 1] - x[j])[None, :, None]
    g0, g1 = gap[:, j], gap[:, j + 1]
    slope = (g1 - g0) / dx
    xi = x[i][None, :, None]
    xs = np.clip(xi - slope * radius, x[j][None, :, None], x[j + 1][None, :, None])
    frac = (xs - x[j][None, :, None]) / dx
    d = np.abs(xs - xi)
    with np.errstate(invalid="ignore"):
        drop = np.where(d < radius, radius - np.sqrt(np.maximum(radius * radius - d * d, 0.0)), np.inf)
    value = np.where(valid[:, j] & valid[:, j + 1], g0 + frac * (g1 - g0), np.inf) + drop
    return i, j, value, frac, drop


def wheel_envelope(packed: np.ndarray, x: np.ndarray, radius: float, n_point: int, gap_row: int = 0,
                   second: int | None = None) -> np.ndarray:
    """``packed`` as a wheel of rolling radius ``radius`` [m] meets it (module
    docstring): a new array; the first ``n_point`` rows are one contact point's
    fields, with the gap in row ``gap_row``; rows ``second`` .. ``second + n_point``
    the second point's, taken from the same position with its gap shifted by the
    same drop. NaN gaps (no contact there) are never chosen; a position with no
    contact under the centre stays without.

    Between table positions the rail is the linear interpolation the lookup uses, and
    the circle's lowest point over each piece is found (every field interpolated
    there): the minimum over the positions alone would sit up to h^2 / (8 R) too high
    on a ramp (27 um for h = 10 mm), where the circle touches between them."""
    if not radius > 0.0:
        raise ValueError(f"wheel radius must be > 0 [m], got {radius!r}")
    gap = packed[gap_row]                                   # (2, n_x, n_y)
    valid = np.isfinite(gap)
    best = np.where(valid, gap, np.inf)
    source = np.broadcast_to(np.arange(x.size)[None, :, None], gap.shape).copy()
    frac_at = np.zeros(gap.shape)
    drop_at = np.zeros(gap.shape)
    span = np.ptp(gap[valid]) if valid.any() else 0.0
    # no point further than the wheel would need to reach to bridge the table's whole
    # range of gaps
    reach = min(radius, float(np.sqrt(2.0 * radius * span)) + 1e-12)

    def take(i, j, cand, frac, drop):
        better = (cand < best[:, i]) & valid[:, i]
        if better.any():
            best[:, i] = np.where(better, cand, best[:, i])
            source[:, i] = np.where(better, j[None, :, None], source[:, i])
            frac_at[:, i] = np.where(better, frac, frac_at[:, i])
            drop_at[:, i] = np.where(better, drop, drop_at[:, i])

    for k in range(1, x.size):                              # single positions (a piece may lack a valid end)
        if np.min(x[k:] - x[:-k]) >= reach:
            break
        for kk in (k, -k):
            i, j, drop = _shift(x, radius, kk)
            cand = np.where(valid[:, j], gap[:, j], np.inf) + drop[None, :, None]
            take(i, j, cand, np.zeros(cand.shape), np.broadcast_to(drop[None, :, None], cand.shape))
    for k in range(0, x.size - 1):                          # the pieces between them, both ways
        near = [kk for kk in (k, -k - 1) if _distance(x, kk) < reach]
        if not near:
            break
        for kk in near:
            i, j, cand, frac, drop = _segments(x, gap, valid, radius, kk)
            take(i, j, cand, frac, drop)
    out = packed.copy()
    sides, _, cols = np.indices(gap.shape)
    nxt = np.minimum(source + 1, x.size - 1)
    rows = range(n_point) if second is None else [*range(n_point), *range(second, second + n_point)]
    for r in rows:
        a, b = packed[r][sides, source, cols], packed[r][sides, nxt, cols]
        out[r] = np.where(frac_at > 0.0, a + frac_at * (b - a), a)
    out[gap_row] = np.where(valid, out[gap_row] + drop_at, np.nan)
    if second is not None:
        out[second + gap_row] = out[second + gap_row] + drop_at
    return out


def _distance(x: np.ndarray, k: int) -> float:
    """The least distance [m] between a position x_i and the piece [x_i+k, x_i+k+1]."""
    n = x.size
    i = np.arange(max(0, -k), min(n, n - 1 - k))
    if i.size == 0:
        return np.inf
    if k >= 1:
        return float(np.min(x[i + k] - x[i]))
    if k <= -2:
        return float(np.min(x[i] - x[i + k + 1]))
    return 0.0
