"""Tests of vtirun.profiles against independent references.

References (none is a snapshot of the package's own output):
  * the Manchester contact benchmark's S1002 wheel and UIC60 (60E1) rail in
    SIMPACK format, and the plain 56E1 slices of a UK cast crossing in CONTACT
    slice format (third-party data in ../shared/data; skipped when absent);
  * the value 43.031 mm for the benchmark rail's gauge point, as stated in
    CONTACT's own benchmark script (github eve70a/CONTACT);
  * closed-form geometry: circles of known radius, the cone z = -c y, the
    nominal head widths (72 mm, 69.85 mm), rotations of a circle.

Agreement is measured as the distance from each reference point to the other
polyline (not the vertical difference), so steep faces are judged fairly.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from vtirun.io.profile_text import read_text
from vtirun.io.simpack import read_simpack
from vtirun.io.slices import read_slices
from vtirun.profiles import (
    Profile,
    ProfileError,
    TrackLayout,
    conical_wheel,
    gauge_point,
    parse_inclination,
    place_rails,
    place_wheels,
    rail_head,
    running_surfaces,
    s1002,
)

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
MM = 1e-3


@pytest.fixture
def reference_data() -> Path:
    if not DATA.is_dir():
        pytest.skip(f"reference data not present at {DATA} (a fresh clone has no ../shared)")
    return DATA


def distance_to_polyline(py, pz, y, z):
    """Distance [m] of each point (py[i], pz[i]) to the polyline (y, z)."""
    a = np.stack([y[:-1], z[:-1]], axis=1)
    ab = np.stack([np.diff(y), np.diff(z)], axis=1)
    out = np.empty(len(py))
    for i, p in enumerate(np.stack([py, pz], axis=1)):
        t = np.clip(((p - a) * ab).sum(1) / (ab * ab).sum(1), 0.0, 1.0)
        out[i] = np.min(np.hypot(*(p - a - t[:, None] * ab).T))
    return out


def circle(radius, half_width, n=401, kind="rail", convex=True):
    """A circular arc of the given radius about y = 0, z down, convex or concave."""
    y = np.linspace(-half_width, half_width, n)
    sag = radius - np.sqrt(radius**2 - y**2)
    # rail material is below (z+): convex = sag grows with |y|; wheel material above
    sign = 1.0 if (kind == "rail") == convex else -1.0
    return Profile(y, sign * sag, kind=kind, name="circle")


# -- the S1002 wheel ---------------------------------------------------------------

def test_s1002_matches_the_manchester_benchmark(reference_data):
    bench = read_simpack(reference_data / "profiles" / "MBench_S1002_v3.prw")
    wheel = s1002()
    assert bench.kind == "wheel"
    # Both in the standard's local frame: flange back -70 mm, taping line 0.
    d = distance_to_polyline(bench.y, bench.z, wheel.y, wheel.z)
    tread = bench.y > -0.030
    assert d[tread].max() < 0.01 * MM       # tolerance 0.01 mm (achieved ~0.2 um)
    assert d[~tread].max() < 0.01 * MM      # flange, same tolerance (achieved ~0.4 um)
    assert np.abs(wheel.at(bench.y[tread]) - bench.z[tread]).max() < 0.01 * MM


def test_s1002_landmarks_of_the_standard():
    wheel = s1002()
    assert wheel.y[0] == pytest.approx(-0.070) and wheel.y[-1] == pytest.approx(0.060)
    assert wheel.at(0.0) == pytest.approx(0.0, abs=1e-9)               # taping line
    tip_y, tip_z = wheel.y[np.argmax(wheel.z)], wheel.z.max()
    assert tip_z == pytest.approx(0.028, abs=1e-6)                      # flange height 28 mm
    assert tip_y == pytest.approx(-0.055, abs=0.3 * MM)
    assert wheel.at(0.060) == pytest.approx((1.364323640 - 4.0) * MM, abs=1e-7)
    # arcs of the definition: tip R12 convex, root R13 concave
    assert wheel.transverse_radius(-0.055) == pytest.approx(0.012, rel=2e-3)
    assert wheel.transverse_radius(-0.0367) == pytest.approx(-0.013, rel=2e-3)


# -- rail heads ----------------------------------------------------------------------

def test_60e1_matches_the_benchmark_uic60_inclined_1_in_40(reference_data):
    bench = read_simpack(reference_data / "profiles" / "MBench_UIC60_v3.prr")
    assert bench.kind == "rail"
    top_y, top_z = bench.highest_point()
    assert abs(top_y) < 0.5 * MM and abs(top_z) < 1e-3 * MM   # its origin: the highest point
    # Established from the data: the benchmark rail is inclined 1:40 toward -y
    # (its gauge side) with its highest point as origin. Put ours in that frame.
    head = rail_head("60E1", "1:40")
    y0, z0 = head.highest_point()
    head = head.translate(-y0, -z0)
    reach = bench.z < 0.034          # the built-in head ends at its underside fillet, ~35 mm down
    d = distance_to_polyline(bench.y[reach], bench.z[reach], head.y, head.z)
    assert d.max() < 0.05 * MM       # tolerance 0.05 mm (achieved 0.044 mm)
    for other in ("1:20", None):     # the other inclinations do not fit: the 1:40 is real
        h = rail_head("60E1", other)
        h = h.translate(*np.negative(h.highest_point()))
        assert distance_to_polyline(bench.y[reach], bench.z[reach], h.y, h.z).max() > 1 * MM


def test_benchmark_gauge_point_is_the_one_contact_states(reference_data):
    bench = read_simpack(reference_data / "profiles" / "MBench_UIC60_v3.prr")
    y, z = gauge_point(bench, 0.014)
    assert y == pytest.approx(-43.031 * MM, abs=0.001 * MM)
    assert z == pytest.approx(bench.highest_point()[1] + 0.014)
    ours = rail_head("60E1", "1:40")
    top = np.array(ours.highest_point())
    assert (np.array(gauge_point(ours)) - top)[0] == pytest.approx(-43.031 * MM, abs=0.05 * MM)


@pytest.mark.parametrize("name, width", [("60E1", 72.0), ("56E1", 69.85)])
def test_rail_heads_have_their_nominal_width(name, width):
    head = rail_head(name)
    # The corner arc ends on the 1:20 side face at the head's nominal width,
    # about 14-15 mm below the crown; check the width where the face is straight.
    z = 0.0155
    top = np.argmin(head.z)
    left = np.interp(z, head.z[:top][::-1], head.y[:top][::-1])
    right = np.interp(z, head.z[top:], head.y[top:])
    assert right == pytest.approx(-left, abs=1e-9)
    half = width / 2 * MM
    assert right == pytest.approx(half + (z - 0.0145) / 20, abs=0.05 * MM)
    assert head.transverse_radius(0.0) == pytest.approx({"60E1": 0.300, "56E1": 0.305}[name], rel=1e-3)


def test_56e1_matches_the_plain_slices_of_the_uk_crossing(reference_data):
    slices = read_slices(reference_data / "uk_crossing" / "uk_crossing.slcs")
    head = rail_head("56E1")
    for k in (1, 2, 3, 4, 144, 145, 146, 147, 148):
        p = slices.profiles[k - 1]
        # Alignment established from the data: the plain slices are upright
        # (no inclination) with the crown top at z = 0; the head is centred on
        # the midpoint of its two flanks 2-6 mm below the top, about -0.13 mm.
        top = int(np.argmin(p.z))
        assert abs(p.z[top]) < 0.001 * MM
        mids = [(np.interp(d, p.z[:top][::-1], p.y[:top][::-1]) + np.interp(d, p.z[top:], p.y[top:])) / 2
                for d in (0.002, 0.004, 0.006)]
        offset = float(np.mean(mids))
        assert abs(offset) < 0.2 * MM, k
        d = distance_to_polyline(p.y, p.z, head.y + offset, head.z)
        assert d.max() < 0.05 * MM, k   # tolerance 0.05 mm (achieved 0.033 mm)


# -- slices and running surfaces --------------------------------------------------------

def test_uk_crossing_slices(reference_data):
    slices = read_slices(reference_data / "uk_crossing" / "uk_crossing.slcs")
    assert len(slices) == 148
    assert np.all(np.diff(slices.x) > 0.0)
    assert slices.x[0] == pytest.approx(-75.0) and slices.x[-1] == pytest.approx(50.0)
    assert all(p.kind == "rail" and p.source.name == f"Crossing_{k}.txt"
               for k, p in enumerate(slices.profiles, start=1))
    for k in (1, 2, 3, 4, 144, 145, 146, 147, 148):
        segs = running_surfaces(slices.profiles[k - 1])
        assert len(segs) == 1, k
        assert segs[0][0] < -0.030 and segs[0][1] > 0.030     # the whole 56E1 head
    # README: from about U = 0.13 m the nose and the wing rail run together in one slice
    around_nose = [(x, p) for x, p in slices if 0.13 <= x <= 1.0]
    assert len(around_nose) > 40
    for x, p in around_nose:
        nose, wing = running_surfaces(p)
        assert nose[1] < wing[0], x            # the flangeway between them
        wing_top = p.z[p.y >= wing[0]].min()
        assert p.z[(p.y > nose[1]) & (p.y < wing[0])].max() > wing_top + 0.040, x  # ~54 mm deep


def test_running_surfaces_rule_on_a_made_up_section():
    y = np.linspace(-0.05, 0.15, 2001)
    z = np.where((y > 0.02) & (y < 0.06), 0.054, 0.0)      # a 54 mm flangeway
    z = z + np.where(y > 0.12, (y - 0.12) * 2.0, 0.0)        # a steep field flank
    z = z + np.where((y > 0.08) & (y < 0.1), 0.003, 0.0)     # a 3 mm hollow: not a gap
    segs = running_surfaces(Profile(y, z, kind="rail"))
    assert len(segs) == 2
    assert segs[0] == pytest.approx((-0.05, 0.02), abs=1e-4)
    # the flank is trimmed where it falls 20 mm below the top: y = 0.13
    assert segs[1] == pytest.approx((0.06, 0.13), abs=1e-4)


# -- curvature ------------------------------------------------------------------------------

@pytest.mark.parametrize("radius", [0.013, 0.080, 0.300])
def test_curvature_of_a_sampled_circle(radius):
    half = 0.6 * radius
    ys = np.linspace(-0.5 * half, 0.5 * half, 7)
    rail = circle(radius, half)
    assert rail.curvature(ys) == pytest.approx(np.full(7, 1.0 / radius), rel=1e-4)
    assert rail.transverse_radius(ys) == pytest.approx(np.full(7, radius), rel=1e-4)
    convex_wheel = circle(radius, half, kind="wheel")
    assert convex_wheel.curvature(ys) == pytest.approx(np.full(7, -1.0 / radius), rel=1e-4)
    assert convex_wheel.transverse_radius(ys) == pytest.approx(np.full(7, radius), rel=1e-4)
    concave_wheel = circle(radius, half, kind="wheel", convex=False)
    assert concave_wheel.transverse_radius(ys) == pytest.approx(np.full(7, -radius), rel=1e-4)


def test_straight_line_has_infinite_radius():
    line = Profile(np.linspace(0, 0.05, 11), np.linspace(0, -0.0025, 11), kind="wheel")
    assert line.transverse_radius(0.02) == math.inf
    assert line.slope(0.02) == pytest.approx(-0.05)


# -- Profile operations ------------------------------------------------------------------------

def test_at_is_nan_outside_and_methods_agree_on_smooth_data():
    y = np.linspace(-0.03, 0.03, 61)
    p = Profile(y, 0.5 * y**2, kind="rail")
    yy = np.linspace(-0.029, 0.029, 17)
    for method in ("pchip", "cubic", "linear"):
        assert p.at(yy, method) == pytest.approx(0.5 * yy**2, abs=2e-7)
        assert math.isnan(p.at(0.031, method))
    assert len(p.resample(yy)) == 17
    with pytest.raises(ProfileError):
        p.resample([0.0, 0.1])


def test_profile_rejects_unordered_points():
    with pytest.raises(ProfileError, match="increase strictly"):
        Profile([0.0, 0.01, 0.005, 0.02], [0, 0, 0, 0], kind="rail")
    with pytest.raises(ProfileError, match="at least"):
        Profile([0.0, 0.01], [0, 0], kind="rail")
    with pytest.raises(ProfileError, match="kind"):
        Profile([0.0, 0.01, 0.02, 0.03], [0, 0, 0, 0], kind="wheels")


def test_mirror_translate_and_incline():
    head = rail_head("60E1")
    m = head.mirror()
    assert np.all(np.diff(m.y) > 0) and m.mirror().y == pytest.approx(head.y)
    t = head.translate(0.7, -0.01)
    assert t.highest_point() == pytest.approx((0.7, -0.01))
    # Inclining a crown of radius R by slope s moves its highest point to
    # R sin(atan s) on the field side (+y), and lifts it by R (1 - cos).
    r = 0.3
    crown = circle(r, 0.03)
    top_y, top_z = crown.incline("1:40").highest_point()
    phi = math.atan(1 / 40)
    assert top_y == pytest.approx(r * math.sin(phi), abs=1e-4)
    assert top_z == pytest.approx(-r * (1 - math.cos(phi)), abs=1e-6)
    assert crown.incline(None) is crown
    # the built-in 60E1 at 1:40: the top lies on the R300 crown, 7.5 mm to the field side
    assert rail_head("60E1", "1:40").highest_point()[0] == pytest.approx(0.3 * math.sin(phi), abs=0.1 * MM)


def test_rotation_that_makes_a_face_vertical_needs_as_graph():
    head = rail_head("60E1")
    with pytest.raises(ProfileError, match="vertical or overhanging"):
        head.incline("1:20")
    steep = head.incline("1:20", as_graph=True)
    assert np.all(np.diff(steep.y) > 0)
    # the gauge face is now vertical within 1:1000 and the gauge point survives
    face = (steep.y < 0) & (steep.z > 0.016) & (steep.z < 0.030)
    assert np.ptp(steep.y[face]) < 0.020 * MM
    assert gauge_point(steep)[0] < -0.035


def test_parse_inclination():
    assert parse_inclination("1:20") == pytest.approx(0.05)
    assert parse_inclination("1:40") == pytest.approx(0.025)
    assert parse_inclination(None) == parse_inclination("none") == 0.0
    assert parse_inclination(1 / 20) == pytest.approx(0.05)
    for bad in (20, "1/20", "2:40"):
        with pytest.raises(ValueError):
            parse_inclination(bad)


# -- conical wheel -----------------------------------------------------------------------------

@pytest.mark.parametrize("conicity, c", [("1:20", 0.05), ("1:40", 0.025)])
def test_conical_wheel_geometry(conicity, c):
    h, t, alpha, r_root = 0.028, 0.0325, math.radians(70), 0.013
    w = conical_wheel(conicity, flange_height=h, flange_angle=alpha, flange_root_radius=r_root,
                      flange_thickness=t)
    ys = np.linspace(0.0, 0.06, 7)
    assert w.at(ys) == pytest.approx(-c * ys, abs=1e-9)          # the cone
    assert w.z.max() == pytest.approx(h, abs=1e-6)               # flange height
    assert w.y[0] == pytest.approx(-0.070)                       # flange back
    flange = slice(0, int(np.argmax(w.y > -0.030)))
    # flange thickness at 10 mm below the taping-line level, from the flange back
    top = int(np.argmax(w.z))
    face_y = np.interp(0.010, w.z[top:flange.stop][::-1], w.y[top:flange.stop][::-1])
    assert face_y + 0.070 == pytest.approx(t, abs=1e-6)
    # the face is straight at the flange angle
    face = (w.y > w.y[top]) & (w.z > 0.012) & (w.z < 0.017)
    assert np.polyfit(w.y[face], w.z[face], 1)[0] == pytest.approx(-math.tan(alpha), rel=1e-6)
    # root arc: concave radius r_root; tip arc convex with the radius that the
    # back, thickness, height and angle imply
    yy = np.linspace(-0.040, -0.010, 30001)
    root = yy[np.argmin(np.abs(w.slope(yy) + 1.0))]       # 45 deg: between face and tread
    assert w.transverse_radius(root) == pytest.approx(-r_root, rel=1e-3)
    r_tip = (t * math.sin(alpha) - (h - 0.010) * math.cos(alpha)) / (1 + math.sin(alpha) - math.cos(alpha))
    assert w.transverse_radius(w.y[top]) == pytest.approx(r_tip, rel=1e-3)
    assert w.rolling_radius(0.0, 0.46) == pytest.approx(0.46)


def test_conical_wheel_rejects_impossible_flange():
    with pytest.raises(ValueError):
        conical_wheel(flange_thickness=0.005)
    with pytest.raises(ValueError):
        conical_wheel(flange_root_radius=0.2)


# -- track placement ---------------------------------------------------------------------------

@pytest.mark.parametrize("inclination", ["1:20", "1:40", None])
def test_rails_and_wheels_in_the_track_frame(inclination):
    layout = TrackLayout(inclination=inclination)
    rails = place_rails(rail_head("60E1"), layout)
    wheels = place_wheels(s1002(), layout)
    for side, sign in ((rails.right, 1.0), (rails.left.mirror(), 1.0)):
        y, z = gauge_point(side, layout.gauge_depth)
        assert y == pytest.approx(sign * 0.7175, abs=1e-9) and z == pytest.approx(0.0, abs=1e-12)
        assert side.highest_point()[1] == pytest.approx(-0.014, abs=1e-12)
    assert rails.left.y == pytest.approx(-rails.right.y[::-1])
    # flange backs 1360 mm apart, taping lines at +-750 mm on the rail-top level
    assert wheels.right.y[0] == pytest.approx(0.680) and wheels.left.y[-1] == pytest.approx(-0.680)
    assert wheels.right.at(0.750) == pytest.approx(-0.014, abs=1e-9)
    assert wheels.left.at(-0.750) == pytest.approx(-0.014, abs=1e-9)


def test_layout_validation():
    with pytest.raises(ValueError):
        TrackLayout(gauge=1.3)
    with pytest.raises(ValueError):
        TrackLayout(inclination=20)


# -- readers: good input -------------------------------------------------------------------------

def test_read_text_units_header_comments_and_order(tmp_path):
    y = np.linspace(-30.0, 30.0, 13)
    z = y**2 / 600.0
    f = tmp_path / "rail.csv"
    body = "\n".join(f"{a:.6f}, {b:.6f}  # point" for a, b in zip(y[::-1], z[::-1]))
    f.write_text("MiniProf export\ny[mm], z[mm]\n# comment\n\n" + body + "\n")
    p = read_text(f, "rail")
    assert p.y == pytest.approx(y * MM, abs=1e-9) and p.z == pytest.approx(z * MM, abs=1e-9)
    assert p.name == "rail" and p.source == f and p.kind == "rail"
    g = tmp_path / "rail_m.txt"
    g.write_text("\n".join(f"{a * MM} {b * MM}" for a, b in zip(y, z)))
    assert read_text(g, "rail", units="m").z == pytest.approx(z * MM)
    flipped = read_text(g, "rail", units="m", mirror_y=True, z_up=True)
    assert flipped.z == pytest.approx(-z[::-1] * MM)


# -- readers: bad input ------------------------------------------------------------------------

def two_columns(n=10):
    return "".join(f"{-20 + 4 * i:.3f} {0.01 * i * i:.4f}\n" for i in range(n))


@pytest.mark.parametrize("content, message, line", [
    ("1 2 3\n4 5 6\n", "3 columns, expected 2", 1),
    (two_columns(5) + "6.0 abc\n", "not numeric", 6),
    ("", "empty", None),
    ("# only a comment\n\n", "empty", None),
    ("just words\nmore words\n", "not a profile", None),
    ("0 0\n1 0\n2 0\n1.5 0\n3 0\n", "not monotonic", 4),
    ("0 0\n10 0\n20 0\n", "too few points", None),
])
def test_read_text_bad_input(tmp_path, content, message, line):
    f = tmp_path / "bad_profile.txt"
    f.write_text(content)
    with pytest.raises(ProfileError, match=message) as err:
        read_text(f, "rail")
    assert str(f) in str(err.value) and err.value.path == f
    assert err.value.line == line
    if line is not None:
        assert f"{f}:{line}:" in str(err.value)


def test_read_text_wrong_units_are_reported(tmp_path):
    f = tmp_path / "metres.txt"
    f.write_text("".join(f"{y * MM:.6f} 0\n" for y in range(-30, 31, 5)))
    with pytest.raises(ProfileError, match="implausible profile width.*units='mm'"):
        read_text(f, "rail")          # the default, mm, is wrong for this file
    with pytest.raises(ProfileError, match="units"):
        read_text(f, "rail", units="inch")


SIMPACK = """\
  header.begin
    version = 1
    type    = {type}     ! 0=rail, 1=wheel
  header.end
  spline.begin
    comment = 'test profile ! with a bang'
    mirror.y = {mirror}
    inversion = 0
    units.len.f = +1.0e+03
    point.begin
{points}    point.end
  spline.end
"""


def simpack_text(points=None, type=0, mirror=0):
    return SIMPACK.format(type=type, mirror=mirror, points=two_columns() if points is None else points)


def test_read_simpack_flags(tmp_path):
    f = tmp_path / "ok.prr"
    f.write_text(simpack_text())
    p = read_simpack(f)
    assert p.kind == "rail" and len(p) == 10
    assert p.y[0] == pytest.approx(-0.020) and p.z[-1] == pytest.approx(0.81 * MM)
    g = tmp_path / "ok.prw"
    g.write_text(simpack_text(type=1, mirror=1))
    w = read_simpack(g)
    assert w.kind == "wheel" and w.y == pytest.approx(-p.y[::-1])


@pytest.mark.parametrize("content, message, line", [
    (two_columns(), "not a SIMPACK profile", 1),
    (simpack_text(points=""), "empty profile", None),
    (simpack_text(points="1.0\n" + two_columns()), "1 columns, expected 2", 11),
    (simpack_text(points="1 2 3 4\n"), "4 columns", 11),
    (simpack_text(points=two_columns(3) + "x y\n"), "not numeric", 14),
    (simpack_text(points=two_columns(3)), "too few points", None),
    (simpack_text(points="0 0\n1 0\n0.5 0\n2 0\n3 0\n"), "not monotonic", 13),
    (simpack_text(type=1), r"contradicts the suffix \.prr", None),
    (simpack_text(type=7), "expected 0 \\(rail\\) or 1 \\(wheel\\)", None),
    (simpack_text().replace("  spline.end\n", ""), "never closed", None),
    (simpack_text().replace("version = 1", "line.begin"), "unsupported SIMPACK section", 2),
])
def test_read_simpack_bad_input(tmp_path, content, message, line):
    f = tmp_path / "bad.prr"
    f.write_text(content)
    with pytest.raises(ProfileError, match=message) as err:
        read_simpack(f)
    assert str(f) in str(err.value) and err.value.line == line


SLCS = """\
% test slices
   0.000    1000.0   U_OFFSET, S_SCALE
     {n}             NSLC
       0    0    0   NFEAT, NKINK, NACCEL
       1             U_INTPOL
{slices}"""


def write_slices(tmp_path, positions, n=None, bad_file=None):
    (tmp_path / "sl").mkdir(exist_ok=True)
    lines = []
    for k, u in enumerate(positions, start=1):
        name = f"s_{k}.txt"
        text = "".join(f"{(-20 + 4 * i) * MM} {0.01 * i * i * MM}\n" for i in range(10))
        (tmp_path / "sl" / name).write_text(text if k != bad_file else "1 2 3\n")
        lines.append(f" {u:.5f}   'sl/{name}'\n")
    f = tmp_path / "test.slcs"
    f.write_text(SLCS.format(n=len(positions) if n is None else n, slices="".join(lines)))
    return f


def test_read_slices_small(tmp_path):
    s = read_slices(write_slices(tmp_path, [-1.0, 0.0, 2.5]))
    assert len(s) == 3 and s.x == pytest.approx([-1.0, 0.0, 2.5])
    assert s.profiles[0].y[0] == pytest.approx(-0.020)


def test_read_slices_out_of_order(tmp_path):
    f = write_slices(tmp_path, [-1.0, 0.5, 0.2])
    with pytest.raises(ProfileError, match=r"slice 3 at x = 0\.2 m is not after slice 2 at x = 0\.5 m") as err:
        read_slices(f)
    assert err.value.path == f and err.value.line == 8


def test_read_slices_bad_input(tmp_path):
    f = write_slices(tmp_path, [0.0, 1.0], n=3)
    with pytest.raises(ProfileError, match="ends before slice 3") as err:
        read_slices(f)
    assert err.value.path == f
    f = write_slices(tmp_path, [0.0, 1.0], bad_file=2)
    with pytest.raises(ProfileError, match=r"slice 2 .*s_2\.txt:1: not a profile point: 3 columns") as err:
        read_slices(f)
    assert err.value.path == f and err.value.line == 7
    (tmp_path / "sl" / "s_1.txt").unlink()
    with pytest.raises(ProfileError, match="'sl/s_1.txt' not found"):
        read_slices(f)
    f.write_text(f.read_text().replace("1000.0", "many"))
    with pytest.raises(ProfileError, match="U_OFFSET S_SCALE") as err:
        read_slices(f)
    assert err.value.line == 2
