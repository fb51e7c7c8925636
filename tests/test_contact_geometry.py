"""Tests of vtirun.contact.geometry and vtirun.contact.tables against independent references.

References (none is a snapshot of the package's own output):
  * closed-form geometry: a cone on an inclined crown of the cone's slope
    touches at the crown top, so Delta r = 2 lambda y_w exactly and the contact
    angle is the cone angle; a hollow circular tread (R 0.5 m) on a circular
    crown (R 0.3 m) touches where the line of centres meets them, at
    -y_w R_r / (R_w - R_r) from the crown top; a flat wheel over two crowns
    touches both tops, the gap differing by their height difference;
  * the design arcs of the built-in 60E1 head (crown R300, shoulder R80,
    corner R13) for the curvature read from the spline;
  * the flangeway clearance measured on the placed profiles at gauge height
    (gauge face minus flange face, linear interpolation of the polylines):
    6.655 mm per side for S1002 at 1435 / 1360 mm;
  * symmetry: a centred symmetric wheelset gives Delta r(-y) = -Delta r(y);
  * finite differences of the direct search for the gap's derivatives;
  * published order of magnitude: S1002 / UIC60 1:40, 1435 mm, 1360 mm has an
    equivalent conicity of about 0.1-0.2 at 3 mm amplitude.

Values found (recorded here, checked loosely below): equivalent conicity at
3 mm 0.176 (built-in S1002 on 60E1 1:40) and 0.182 (Manchester benchmark
files), Klingel wavelength ~8.7-8.8 m with s = 0.753 m and r0 = 0.46 m.
Contact jumps, per side, y_w = +-0.2..0.3 mm (taping-line tread to the gauge
side of the tread, ~10 mm on the rail) and +-5.0..5.2 mm (onto the flange
root), both two-point contacts; flange contact (70 deg) from +-6.61 mm.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vtirun.contact import geometry
from vtirun.contact.geometry import (
    ContactGeometryError,
    ContactSearch,
    contact_point,
    normal_penetration,
)
from vtirun.contact.hertz import (
    HertzContact,
    axis_ratios,
    hertz_constants,
    wheel_rail_constants,
    wheel_rail_contact,
)
from vtirun.contact.tables import (
    FIELDS,
    contact_table,
    equivalent_conicity,
    klingel_wavelength,
    linear_conicity,
    lookup,
)
from vtirun.io.simpack import read_simpack
from vtirun.profiles import (
    Profile,
    TrackLayout,
    conical_wheel,
    gauge_point,
    place_rails,
    place_wheels,
    rail_head,
    s1002,
)

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
MM = 1e-3
R0 = 0.46
OFFSET = 0.75   # taping line from the track centre: back_to_back/2 + taping_line, 1360 mm


def _crown(radius, half_width, flank=3.0, ds=2e-4):
    """Local rail: a circular crown of ``radius`` over |y| <= half_width, then
    straight flanks of slope ``flank``; crown top at (0, 0)."""
    y = np.arange(-half_width - 0.015, half_width + 0.015 + ds / 2, ds)
    d = np.minimum(np.abs(y), half_width)
    z = radius - np.sqrt(radius**2 - d**2) + flank * (np.abs(y) - d)
    return y, z


# -- fixtures --------------------------------------------------------------------------

def _s1002_pair(which):
    if which == "builtin":
        layout = TrackLayout(gauge=1.435, back_to_back=1.360, inclination="1:40")
        return place_rails(rail_head("60E1"), layout), s1002(), layout
    if not DATA.is_dir():
        pytest.skip(f"reference data not present at {DATA} (a fresh clone has no ../shared)")
    # The Manchester UIC60 file is already inclined 1:40 (tests/test_profiles.py).
    layout = TrackLayout(gauge=1.435, back_to_back=1.360, inclination=None)
    rail = read_simpack(DATA / "profiles" / "MBench_UIC60_v3.prr")
    return place_rails(rail, layout), read_simpack(DATA / "profiles" / "MBench_S1002_v3.prw"), layout


@pytest.fixture(scope="module", params=["builtin", "mbench"])
def s1002_case(request):
    rails, wheel, layout = _s1002_pair(request.param)
    search = ContactSearch(rails.left, rails.right, wheel, layout, nominal_radius=R0)
    table = contact_table(search, two_point=True)
    return request.param, rails, wheel, layout, search, table


@pytest.fixture(scope="module")
def builtin_case():
    rails, wheel, layout = _s1002_pair("builtin")
    search = ContactSearch(rails.left, rails.right, wheel, layout, nominal_radius=R0)
    return rails, layout, search, contact_table(search)


def _jump_steps(table, threshold=0.5 * MM):
    """Grid steps (n-1,) where the contact point moves more than threshold on either rail."""
    return (np.abs(np.diff(table.contact.y_rail, axis=1)) > threshold).any(axis=0)


# -- a cone on a crown -----------------------------------------------------------------

@pytest.fixture(scope="module")
def cone_case():
    lam, radius, top_y = 0.05, 1.0, OFFSET + 0.015
    y, z = _crown(radius, 0.030)
    right = Profile(y, z, kind="rail").incline("1:20").translate(top_y, -0.014)
    search = ContactSearch(right.mirror(), right, conical_wheel("1:20"), nominal_radius=R0)
    return lam, radius, top_y, search


def test_cone_on_an_inclined_crown_is_exactly_conical(cone_case):
    lam, radius, top_y, search = cone_case
    y_w = np.linspace(-5 * MM, 5 * MM, 41)
    c, _ = search.search(y_w)
    dr = c.rolling_radius[1] - c.rolling_radius[0]
    assert np.abs(dr - 2 * lam * y_w).max() < 1e-9
    assert np.abs(c.angle - math.atan(lam)).max() < 1e-7          # the cone angle, both sides
    assert np.abs(c.y_rail[1] - top_y).max() < 1e-6               # the crown top, fixed
    assert np.abs(c.y_rail[0] + top_y).max() < 1e-6
    # the wheel point over the fixed rail point moves with the wheelset: r = r0 - lam u
    assert np.abs(c.y_wheel[1] - (top_y - OFFSET - y_w)).max() < 1e-6
    assert np.abs(c.rolling_radius[1] - (R0 - lam * c.y_wheel[1])).max() < 1e-9
    gap0 = c.gap[1, 20]
    assert np.abs(c.gap[1] - (gap0 - lam * y_w)).max() < 1e-9    # gap falls at the cone slope
    assert np.abs(c.gap_slope[1] + lam).max() < 1e-6 and np.abs(c.gap_slope[0] - lam).max() < 1e-6
    assert np.abs(c.rail_curvature - 1.0 / radius).max() < 1e-3 / radius
    assert np.abs(c.wheel_curvature).max() < 1e-3                 # a straight cone

    table = contact_table(search, -6 * MM, 6 * MM)
    assert linear_conicity(table.y_w, table.delta_r) == pytest.approx(lam, abs=1e-7)
    assert table.conicity(3 * MM) == pytest.approx(lam, abs=1e-7)
    s = table.half_span
    assert s == pytest.approx(top_y, abs=1e-6)
    assert klingel_wavelength(lam, R0, s) == pytest.approx(2 * math.pi * math.sqrt(R0 * s / lam))


def test_gap_derivatives_match_finite_differences(cone_case, builtin_case):
    for search in (cone_case[3], builtin_case[2]):
        y_w = np.array([-4.1, -1.3, 0.7, 2.9, 4.3]) * MM
        c, _ = search.search(y_w, 0.0)
        h, a = 1e-7, 1e-6
        slope = (search.search(y_w + h)[0].gap - search.search(y_w - h)[0].gap) / (2 * h)
        roll = (search.search(y_w, a)[0].gap - search.search(y_w, -a)[0].gap) / (2 * a)
        assert np.abs(slope - c.gap_slope).max() < 1e-5
        assert np.abs(roll - c.gap_roll).max() < 1e-5
        # the lever arm dominates the roll derivative: ~ -+(y_rail - y_w) on each side
        assert np.all(np.abs(c.gap_roll + (c.y_rail - y_w)) < 0.05)


# -- S1002 on UIC60 / 60E1 at 1:40 ----------------------------------------------------------

def test_layout_definitions_of_the_placed_profiles(s1002_case):
    _, rails, wheel, layout, _, _ = s1002_case
    gauge = gauge_point(rails.right, layout.gauge_depth)
    assert gauge == pytest.approx((layout.gauge / 2, 0.0), abs=1e-9)
    wheels = place_wheels(wheel, layout)
    assert wheels.right.y[0] == pytest.approx(layout.back_to_back / 2, abs=0.5 * MM)  # flange back
    assert wheels.right.at(OFFSET) == pytest.approx(-layout.gauge_depth, abs=1e-6)    # taping line


def test_s1002_is_antisymmetric_about_the_centre(s1002_case):
    *_, table = s1002_case
    dr, c = table.delta_r, table.contact
    assert np.abs(dr + dr[::-1]).max() < 1e-6                        # within 1 um
    assert np.abs(c.angle[0] - c.angle[1][::-1]).max() < 1e-5
    assert np.abs(c.gap[0] - c.gap[1][::-1]).max() < 1e-7
    assert np.abs(c.y_rail[0] + c.y_rail[1][::-1]).max() < 1e-6


def test_s1002_smooth_except_at_genuine_contact_jumps(s1002_case):
    _, _, _, _, _, table = s1002_case
    c, y = table.contact, table.y_w
    # The gap is the minimum of continuous functions: Lipschitz with the
    # steepest contact slope, across jumps too.
    assert (np.abs(np.diff(c.gap, axis=1)) / table.y_step).max() <= np.tan(c.angle.max()) * 1.001
    jump = _jump_steps(table)
    mid = np.abs(y[:-1][jump] + table.y_step / 2)
    # characterised: two tread jumps and the run onto the flange, mirrored on the two sides
    assert np.all(((mid > 0.19 * MM) & (mid < 0.31 * MM)) | ((mid > 4.9 * MM) & (mid < 5.31 * MM))
                  | ((mid > 6.3 * MM) & (mid < 6.71 * MM))), mid
    signed = y[:-1][jump] + table.y_step / 2
    assert np.allclose(np.sort(signed), np.sort(-signed), atol=1e-9)
    tread = np.abs(y[:-1]) < 6.0 * MM
    two = np.isfinite(table.second.gap).any(axis=0)
    for j in np.flatnonzero(jump & tread):      # a genuine jump: two points touch there
        assert two[j] or two[j + 1], y[j]
    last = np.flatnonzero(jump)[-1]             # the run onto the flange ends at ~70 deg
    assert c.angle[1, last + 1] > math.radians(60) >= c.angle[1, last]
    dr = np.abs(np.diff(table.delta_r))
    dang = np.abs(np.diff(c.angle, axis=1)).max(axis=0)
    assert dr[tread & ~jump].max() < 0.1 * MM and dang[tread & ~jump].max() < math.radians(1.0)
    flange = np.abs(y[:-1]) > 6.75 * MM
    # climbing the flange the radius grows at its slope, tan 70 deg per unit of y_w
    assert dr[flange].max() < math.tan(math.radians(70.5)) * table.y_step
    assert dang[flange].max() < math.radians(1.0)


def test_flange_contact_at_the_flangeway_clearance(s1002_case):
    _, rails, wheel, layout, search, table = s1002_case
    # Independent: at gauge height (track z = 0) the rail's gauge face is at
    # gauge/2; the placed wheel's flange face there, by linear interpolation
    # along the polyline from the flange tip toward the tread.
    w = place_wheels(wheel, layout).right
    tip = int(np.argmax(w.z))
    zf, yf = w.z[tip:], w.y[tip:]
    k = int(np.flatnonzero((zf[:-1] >= 0.0) & (zf[1:] < 0.0))[0])
    y_flange = np.interp(0.0, [zf[k + 1], zf[k]], [yf[k + 1], yf[k]])
    thickness = y_flange - layout.back_to_back / 2
    clearance = (layout.gauge - layout.back_to_back) / 2 - thickness
    assert clearance == pytest.approx(6.655 * MM, abs=0.01 * MM)   # 37.5 - 30.845 mm
    steep = table.contact.angle[1] > math.radians(60)
    onset = table.y_w[np.argmax(steep)]
    assert abs(onset - clearance) < 0.5 * MM
    # beyond, the wheel climbs its flange (the angle falls again toward the tip)
    assert np.all(table.contact.y_wheel[1][table.y_w >= onset] < -0.035)
    left = table.y_w[::-1][np.argmax(table.contact.angle[0][::-1] > math.radians(60))]
    assert left == pytest.approx(-onset, abs=1e-9)


def test_s1002_equivalent_conicity_in_the_published_range(s1002_case):
    *_, table = s1002_case
    gamma = table.conicity(3 * MM)
    assert 0.1 < gamma < 0.2                                   # 0.176 built-in, 0.182 Manchester
    wavelength = klingel_wavelength(gamma, R0, table.half_span)
    assert 7.0 < wavelength < 11.0
    assert table.half_span == pytest.approx(0.753, abs=1 * MM)


def test_manchester_and_builtin_agree():
    out = []
    for which in ("builtin", "mbench"):
        rails, wheel, layout = _s1002_pair(which)
        c, _ = ContactSearch(rails.left, rails.right, wheel, layout).search(
            np.array([-4.0, -2.0, 1.0, 3.0, 8.0]) * MM)
        out.append(c)
    a, b = out
    assert np.abs(a.rolling_radius - b.rolling_radius).max() < 0.06 * MM
    assert np.abs(a.angle - b.angle).max() < math.radians(0.2)


# -- curvature and Hertz ---------------------------------------------------------------------

def test_rail_curvature_is_the_design_arc(builtin_case):
    rails, layout, _, table = builtin_case
    # track -> upright local rail frame: undo the translation, then the inclination
    local = rail_head("60E1").incline(layout.inclination, as_graph=True)
    dy, dz = rails.right.y[0] - local.y[0], rails.right.z[0] - local.z[0]
    t = math.atan(layout.inclination)
    yy, zz = table.contact.y_rail[1] - dy, table.contact.z_rail[1] - dz
    u = math.cos(t) * yy - math.sin(t) * zz       # inverse of Profile.rotate
    k = table.contact.rail_curvature[1]
    seen = set()
    for lo, hi, radius in ((0.0, 10.228, 0.300), (10.228, 26.027, 0.080), (26.027, 36.0, 0.013)):
        on = (np.abs(u) > (lo + 0.5) * MM) & (np.abs(u) < (hi - 0.5) * MM)
        if on.any():
            seen.add(radius)
            assert np.abs(k[on] * radius - 1.0).max() < 0.02, radius
    assert seen == {0.300, 0.080, 0.013}


def test_hollow_tread_on_the_crown_curvatures_position_and_hertz():
    layout = TrackLayout(inclination=None)
    rails = place_rails(rail_head("60E1"), layout)
    top = rails.right.highest_point()[0]
    r_w, r_r = 0.5, 0.300
    u = np.arange(-0.040, 0.060 + 1e-9, 2e-4)
    uc = top - OFFSET
    wheel = Profile(u, r_w - np.sqrt(r_w**2 - (u - uc) ** 2), kind="wheel", name="hollow R500")
    search = ContactSearch(rails.left, rails.right, wheel, layout)
    for y_w in (0.0, 1.0 * MM, -2.0 * MM):
        c = search.contact(y_w).right.point
        assert c.y_rail - top == pytest.approx(-y_w * r_r / (r_w - r_r), abs=1e-6)
        assert c.angle == pytest.approx(math.asin(y_w / (r_w - r_r)), abs=1e-5)
        assert c.rail_curvature * r_r == pytest.approx(1.0, rel=0.02)
        assert c.wheel_curvature * r_w == pytest.approx(-1.0, rel=0.02)   # concave: negative
        ref = wheel_rail_contact(c.rolling_radius, r_r, -r_w, contact_angle=c.angle)
        assert c.hertz().constant == pytest.approx(ref.constant, rel=0.02)
        a, b = c.hertz().semi_axes(100e3)
        assert a == pytest.approx(ref.semi_axes(100e3)[0], rel=0.02)
        assert b == pytest.approx(ref.semi_axes(100e3)[1], rel=0.02)


def test_table_hertz_constant_is_the_point_hertz(builtin_case):
    *_, table = builtin_case
    j = int(np.argmin(np.abs(table.y_w - 2 * MM)))
    for k in range(2):
        assert table.hertz_constant[k, j] == pytest.approx(table.contact.take((k, j)).hertz().constant)
    assert np.all(np.isfinite(table.hertz_constant))


# -- normal penetration and roll -------------------------------------------------------------

def test_normal_penetration_signs_follow_eq_5_29_5_30(builtin_case):
    *_, search, _ = builtin_case
    roll = 2e-3
    c, _ = search.search(np.array([-3.0, 1.5, 3.0]) * MM, roll)
    # The exact search at this roll: the rail slope at the contact is the
    # track-frame lean of the normal, delta + phi on the left, delta - phi on the right.
    assert np.abs(np.arctan(c.gap_slope[0]) - (c.angle[0] + roll)).max() < 1e-6
    assert np.abs(-np.arctan(c.gap_slope[1]) - (c.angle[1] - roll)).max() < 1e-6
    assert normal_penetration(1e-4, 0.3, roll, -1.0) == pytest.approx(1e-4 * math.cos(0.3 + roll))
    assert normal_penetration(1e-4, 0.3, roll, 1.0) == pytest.approx(1e-4 * math.cos(0.3 - roll))


def test_small_roll_approximation_of_the_table(builtin_case):
    *_, search, table = builtin_case
    y_w = np.array([1.5, 2.2, 3.1, 3.9, 4.5, -1.7, -2.6, -4.4]) * MM
    for roll in (-1e-3, 1e-3):
        exact, _ = search.search(y_w, roll)
        approx = np.array([table.at(y, roll)["gap"] for y in y_w]).T
        assert np.abs(approx - exact.gap).max() < 0.5e-6          # ~0.2 um measured
        # Reading at y_w instead of the equivalent y_w - r0 roll is much worse.
        naive = np.array([table.at(y)["gap"] + roll * table.at(y)["gap_roll"] for y in y_w]).T
        assert np.abs(naive - exact.gap).max() > 5 * np.abs(approx - exact.gap).max()


# -- tables -------------------------------------------------------------------------------------

def test_table_interpolation_matches_the_direct_search(builtin_case):
    *_, search, table = builtin_case
    rng = np.random.default_rng(7)
    y = table.y_w
    smooth = (np.abs(y[:-1]) > 0.4 * MM) & (np.abs(y[1:]) < 5.0 * MM) & ~_jump_steps(table)
    steps = np.flatnonzero(smooth)
    j = rng.choice(steps, 60, replace=False)
    y_w = y[j] + rng.uniform(0.1, 0.9, j.size) * table.y_step     # off the grid
    exact, _ = search.search(y_w)
    packed, out = table.packed(), np.empty((len(FIELDS), 2))
    got = {name: np.empty((2, y_w.size)) for name in FIELDS}
    for n, yy in enumerate(y_w):
        lookup(packed, table.y_start, table.y_step, table.nominal_radius, yy, 0.0, out)
        for q, name in enumerate(FIELDS):
            got[name][:, n] = out[q]
    for name in ("gap", "rolling_radius", "z_rail"):
        assert np.abs(got[name] - getattr(exact, name)).max() < 1e-6, name
    assert np.abs(got["angle"] - exact.angle).max() < 1e-4
    assert np.abs(got["y_rail"] - exact.y_rail).max() < 5e-6      # ~2 um measured
    with pytest.raises(ValueError, match="outside"):
        lookup(packed, table.y_start, table.y_step, table.nominal_radius, 0.016, 0.0, out)


def test_equivalent_conicity_harmonic_linearisation_reference():
    # Delta r = 2 g y + c y^3: the first harmonic of (y^ sin t)^3 is (3/4) y^3 sin t
    y = np.linspace(-0.01, 0.01, 2001)
    g, cubic, amp = 0.12, 50.0, 3e-3
    got = equivalent_conicity(y, 2 * g * y + cubic * y**3, amp)
    assert got == pytest.approx(g + cubic * 3 / 8 * amp**2, rel=1e-5)
    with pytest.raises(ValueError, match="amplitude"):
        equivalent_conicity(y, y, 0.02)


# -- two-point contact ---------------------------------------------------------------------------

def test_two_point_contact_on_wing_rail_and_nose():
    # A crossing-like slice under a flat wheel: nose and wing rail crowns 50 mm
    # apart with a 45 mm deep flangeway; the wing rail higher by `rise`.
    wheel = conical_wheel(0.0)
    nose, wing = OFFSET - 0.015, OFFSET + 0.035
    ys = np.arange(0.68, 0.83, 1e-4)

    def slice_(rise):
        z = np.minimum(*(np.interp(np.abs(ys - c), *_crown(0.3, 0.010)) - h
                         for c, h in ((nose, 0.0), (wing, rise))))
        return ys, z - 0.014

    for rise, found in ((0.05 * MM, True), (0.2 * MM, False)):
        y, z = slice_(rise)
        left = (-y[::-1], z[::-1])
        res = contact_point(left, (y, z), wheel, 0.0, two_point=True)
        right = res.right
        assert right.point.y_rail == pytest.approx(wing, abs=1e-5)   # the higher one
        if found:
            assert right.second.y_rail == pytest.approx(nose, abs=1e-5)
            assert right.second.gap - right.point.gap == pytest.approx(rise, abs=1e-8)
            assert res.left.second.y_rail == pytest.approx(-nose, abs=1e-5)
        else:
            assert right.second is None
    y, z = slice_(0.05 * MM)
    res = contact_point((-y[::-1], z[::-1]), (y, z), wheel, 0.0, two_point=True, separation=0.06)
    assert res.right.second is None                         # closer than the separation
    assert contact_point((-y[::-1], z[::-1]), (y, z), wheel, 0.0).right.second is None


# -- bad input ------------------------------------------------------------------------------------

@pytest.mark.parametrize("gauge, y_w, side, text", [
    (1.70, 0.0, "left", "no rail surface under it;"),                     # no overlap at all
    (1.58, -0.010, "right", "closest approach is at the end of the wheel"),
    (1.58, 0.010, "left", "closest approach is at the end of the wheel"),
])
def test_too_wide_gauge_names_the_side_and_position(gauge, y_w, side, text):
    layout = TrackLayout(gauge=gauge, inclination="1:40")
    rails = place_rails(rail_head("60E1"), layout)
    with pytest.raises(ContactGeometryError) as err:
        contact_point(rails.left, rails.right, s1002(), y_w, layout=layout)
    assert err.value.side == side and err.value.y == y_w
    msg = str(err.value)
    assert msg.startswith(f"{side} wheel (S1002) at y_w = {y_w * 1e3:+.2f} mm")
    assert text in msg and "wheel spans y =" in msg and f"{side} rail y =" in msg
    assert isinstance(err.value, ValueError)


def test_wrong_kind_of_profile_is_refused():
    with pytest.raises(ValueError, match="expected a rail profile"):
        ContactSearch(s1002(), s1002(), s1002())


def _no_newton(derivatives, lo, x, hi, max_steps=60):
    """A stand-in for geometry._newton_minimum that converges nowhere, so that
    every row takes the bracketed minimisers."""
    return x.copy(), np.zeros(x.size, dtype=bool)


@pytest.mark.parametrize("fallback", ["find_minimum", "minimize_scalar"])
def test_newton_refinement_agrees_with_the_bracketed_minimisers(builtin_case, monkeypatch,
                                                                fallback):
    *_, search, _ = builtin_case
    y_w = np.array([-6.7, -3.3, 0.1, 0.25, 2.7, 5.15, 6.8]) * MM
    ref, ref2 = search.search(y_w, 1e-3)
    monkeypatch.setattr(geometry, "_newton_minimum", _no_newton)
    if fallback == "minimize_scalar":
        monkeypatch.setattr(geometry, "find_minimum", None)
    got, got2 = search.search(y_w, 1e-3)
    assert np.abs(got.y_rail - ref.y_rail).max() < 1e-7
    assert np.abs(got.gap - ref.gap).max() < 1e-10
    assert np.abs(got.angle - ref.angle).max() < 1e-6
    assert np.array_equal(np.isfinite(got2.gap), np.isfinite(ref2.gap))


def test_newton_minimum_on_a_kinked_second_derivative():
    # f' = x - 0.3 + 2 (x - 0.3) [x > 0.3]: C1, f'' jumps at the root itself
    def derivatives(x, rows):
        d = x - 0.3 + 2.0 * np.maximum(x - 0.3, 0.0)
        return d, np.where(x > 0.3, 3.0, 1.0)

    lo, hi = np.array([0.0, 0.29, 0.5]), np.array([1.0, 0.31, 0.9])
    x, done = geometry._newton_minimum(derivatives, lo, 0.5 * (lo + hi), hi)
    assert done.tolist() == [True, True, False]      # no sign change over (0.5, 0.9)
    assert np.abs(x[:2] - 0.3).max() < 1e-9 and x[2] == pytest.approx(0.7)


def test_invalid_rows_as_nan():
    # 60E1 at a gauge of 1.56 m: the right wheel's edge touches for y_w <= -6 mm
    layout = TrackLayout(gauge=1.56, inclination="1:40")
    rails = place_rails(rail_head("60E1"), layout)
    search = ContactSearch(rails.left, rails.right, s1002(), layout)
    y_w = np.array([-10.0, -2.0, 0.0, 2.0, 10.0]) * MM
    with pytest.raises(ContactGeometryError):
        search.search(y_w)
    got, got2 = search.search(y_w, invalid="nan")
    bad = np.isnan(got.gap)
    assert bad[1, 0] and bad[0, -1] and not bad[:, 1:-1].any()
    good = np.flatnonzero(~bad.any(axis=0))
    ref, _ = search.search(y_w[good])       # the valid rows alone: the same values
    assert np.array_equal(got.gap[:, good], ref.gap)
    assert np.array_equal(got.y_rail[:, good], ref.y_rail)
    assert np.isfinite(got.gap[0, 0]) and np.isfinite(got.gap[1, -1])   # the other wheel
    assert all(np.isnan(getattr(got, f)[bad]).all() for f in ("angle", "y_wheel", "gap_roll"))
    assert np.isnan(got2.gap[bad]).all()
    with pytest.raises(ValueError, match="invalid"):
        search.search(y_w, invalid="skip")


# -- vectorised Hertz --------------------------------------------------------------------

def test_vectorised_hertz_matches_hertz_contact():
    rng = np.random.default_rng(7)
    A = np.exp(rng.uniform(-4.0, 4.0, 400))
    B = np.exp(rng.uniform(-4.0, 4.0, 400))
    B[:5] = A[:5]                                             # circles
    B[5:10] = A[5:10] * 1e9                                   # very elongated
    k_h, ca, cb = hertz_constants(A, B, 1.15e11)
    for n in range(A.size):
        ref = HertzContact(A[n], B[n], 1.15e11)
        a, b = ref.semi_axes(1.0)
        assert k_h[n] == pytest.approx(ref.constant, rel=1e-9)
        assert (ca[n], cb[n]) == pytest.approx((a, b), rel=1e-9)
    k = axis_ratios([1.0, 0.5, 1e20, np.nan, np.inf])
    assert k[0] == 1.0 and np.isnan(k[1:]).all()      # a ratio < 1, a line contact, not numbers
    bad = hertz_constants([-1.0, 1.0, 0.0, np.nan, 1.0], [1.0, -2.0, 1.0, 1.0, 1e20], 1e11)
    assert np.isnan(np.array(bad)).all()                      # where HertzContact raises
    assert isinstance(hertz_constants(1.0, 2.0, 1e11)[0], float)


def test_wheel_rail_constants_match_wheel_rail_contact():
    rng = np.random.default_rng(8)
    n = 200
    radius = rng.uniform(0.4, 0.5, n)
    k_rail = rng.choice([0.0, 1 / 0.3, 1 / 0.08, 1 / 0.013], n)
    k_wheel = rng.choice([0.0, -1 / 0.5, 1 / 0.1, -1 / 0.012], n)
    angle = rng.uniform(-0.1, 1.2, n)
    k_h, ca, cb = wheel_rail_constants(radius, k_rail, k_wheel, angle)
    for i in range(n):
        try:
            ref = wheel_rail_contact(radius[i], 1 / k_rail[i] if k_rail[i] else math.inf,
                                     1 / k_wheel[i] if k_wheel[i] else math.inf, angle[i])
        except ValueError:
            assert np.isnan([k_h[i], ca[i], cb[i]]).all(), i
            continue
        a, b = ref.semi_axes(1.0)
        assert (k_h[i], ca[i], cb[i]) == pytest.approx((ref.constant, a, b), rel=1e-9), i
    assert np.isnan(wheel_rail_constants(-0.46, 3.3)).all()          # no wheel radius
    assert np.isnan(wheel_rail_constants(0.46, 3.3, 0.0, math.pi / 2)).all()   # 90 deg


def test_table_hertz_constant_is_the_per_point_one(s1002_case):
    *_, table = s1002_case
    for idx in np.ndindex(2, table.y_w.size):
        if idx[1] % 7:
            continue
        try:
            ref = table.contact.take(idx).hertz().constant
        except ValueError:
            assert np.isnan(table.hertz_constant[idx])
            continue
        assert table.hertz_constant[idx] == pytest.approx(ref, rel=1e-9)


def test_contact_table_grid(builtin_case):
    # its build time is a figure of `python scripts/bench.py tables`, not a test
    *_, search, _ = builtin_case
    table = contact_table(search, -15 * MM, 15 * MM, 0.25 * MM)
    assert table.y_w.size == 121


def test_pchip_rail_option_agrees_on_smooth_rails(builtin_case):
    rails, layout, search, _ = builtin_case
    y_w = np.linspace(-6 * MM, 6 * MM, 13)
    ref, _ = search.search(y_w)
    got, _ = ContactSearch(rails.left, rails.right, s1002(), layout, rail_spline="pchip").search(y_w)
    assert np.abs(got.gap - ref.gap).max() < 1e-8
    assert np.abs(got.y_rail - ref.y_rail).max() < 10e-6
    with pytest.raises(ValueError, match="rail_spline"):
        ContactSearch(rails.left, rails.right, s1002(), layout, rail_spline="linear")
