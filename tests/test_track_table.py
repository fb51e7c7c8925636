"""Tests of vtirun.contact.track_table (contact tables along the track) and
vtirun.io.table_cache.

References (none is a snapshot of the module's own output):
  * the one-rail-pair table of vtirun.contact.tables and the per-point Hertz
    and Kalker functions, for a plain line (n_x = 1);
  * a direct ContactSearch on Crossing.rails_at(x) at positions and lateral
    displacements between the table's, on the parametric crossing (built
    here, no data needed) and on the measured UK 56E1 1:9.25 crossing
    (third-party data in ../shared/data; skipped when absent);
  * the physics of running through a crossing: the wheel drops where the wing
    rail diverges from it and rises when the nose takes over, and the contact
    moves from the wing rail (the field side of the nose) to the nose;
  * for the cache: byte equality of what was stored and what is read back.

Tolerances on the lookup against the direct search are those measured and
documented in vtirun/contact/track_table.py (GAP: median well below 1 um, a
few tens of um at most at the kink where the contact changes rail).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

# the UK crossing fixture (skipped without ../shared) and the upright layout of
# the crossing tests (tests/ is on sys.path under pytest)
from test_crossing import LAYOUT as UPRIGHT
from test_crossing import MM, uk  # noqa: F401  (uk: a fixture)

from vtirun.contact import track_table
from vtirun.contact.creep import kalker_coefficients
from vtirun.contact.geometry import ContactGeometryError, ContactSearch
from vtirun.contact.tables import contact_table
from vtirun.contact.track_table import (
    ANGLE,
    C11,
    C33,
    CA,
    CB,
    FIELDS,
    GAP,
    GAP2,
    N_FIELDS,
    RADIUS,
    Y_RAIL,
    TrackContactTable,
    crossing_positions,
    table_key,
    track_contact_table,
)
from vtirun.io.table_cache import ENV_VAR, FileTableCache
from vtirun.profiles import TrackLayout, place_rails, rail_head, s1002
from vtirun.profiles.parametric_crossing import CrossingDesign, parametric_crossing

UM = 1e-6


# -- fixtures ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def plain():
    layout = TrackLayout()   # 60E1 at 1:20, S1002, 1435 / 1360
    rails = place_rails(rail_head("60E1"), layout)
    table = track_contact_table(lambda x: rails, [0.0], s1002(), layout, y_step=1e-4,
                                two_point=True)
    search = ContactSearch(rails.left, rails.right, s1002(), layout, rail_spline="pchip")
    return rails, layout, search, table


@pytest.fixture(scope="module")
def designed():
    # No wing rise: with the default 3 mm the (uncanted) wing rail meets the
    # centred S1002's field-side edge at x ~ 0.26..0.34 m (see track_table.py).
    crossing = parametric_crossing(CrossingDesign(wing_rise=0.0), spacing=0.02)
    x = crossing_positions(crossing, -1.0, 2.0, 0.05)
    t0 = time.perf_counter()
    table = track_contact_table(lambda v: crossing.rails_at(v, UPRIGHT), x, s1002(), UPRIGHT,
                                -10 * MM, 10 * MM, two_point=True)
    return crossing, table, time.perf_counter() - t0


@pytest.fixture(scope="module")
def uk_table(uk):
    x = crossing_positions(uk, -75.0, 50.0, 0.05)
    t0 = time.perf_counter()
    table = track_contact_table(lambda v: uk.rails_at(v, UPRIGHT), x, s1002(), UPRIGHT,
                                invalid="nan", two_point=True)
    return table, time.perf_counter() - t0


def direct_gap(crossing, table, x, y_w, roll=0.0):
    """GAP (2,) [m] of a direct search at (x, y_w, roll), on the table's reference."""
    rails = crossing.rails_at(x, UPRIGHT)
    c, _ = ContactSearch(rails.left, rails.right, s1002(), UPRIGHT,
                         rail_spline="pchip").search([y_w], roll)
    return c.gap[:, 0] - table.gap_ref


def lookup_errors(crossing, table, xs, ys):
    """|GAP lookup - direct| (n, 2) [m] at the points (xs[i], ys[i])."""
    out = np.empty((N_FIELDS, 2))
    errors = []
    for x, y in zip(xs, ys):
        assert table.lookup(x, y, 0.0, out) == 0, (x, y)
        errors.append(np.abs(out[GAP] - direct_gap(crossing, table, x, y)))
    return np.array(errors)


# -- plain line: the table of one rail pair ---------------------------------------------------

def test_plain_table_reproduces_contact_table(plain):
    _, _, search, table = plain
    ref = contact_table(search, -15 * MM, 15 * MM, 1e-4, two_point=True)
    assert table.x.shape == (1,) and table.packed.shape == (N_FIELDS, 2, 1, 301)
    assert table.y_w == pytest.approx(ref.y_w, abs=1e-15)
    c, s = ref.contact, ref.second
    pairs = {"gap": c.gap - table.gap_ref[:, None], "gap_roll": c.gap_roll,
             "gap_slope": c.gap_slope, "angle": c.angle, "radius": c.rolling_radius,
             "y_rail": c.y_rail, "y_wheel": c.y_wheel, "k_h": ref.hertz_constant,
             "gap2": s.gap - table.gap_ref[:, None], "angle2": s.angle, "y_rail2": s.y_rail}
    for name, expected in pairs.items():
        got = table.field(name)[:, 0]
        assert np.array_equal(np.isnan(got), np.isnan(expected)), name
        ok = np.isfinite(expected)
        assert np.abs(got[ok] - expected[ok]).max() <= 1e-12 * max(1.0, np.abs(expected[ok]).max()), name
    assert np.isfinite(table.field("gap2")).any()        # S1002's two-point jumps are there
    # semi-axes and Kalker's coefficients of the same points
    for idx in [(0, 50), (1, 150), (1, 290)]:
        hz = c.take(idx).hertz()
        a, b = hz.semi_axes(1.0)
        k, j = idx
        assert table.packed[CA, k, 0, j] == pytest.approx(a, rel=1e-9)
        assert table.packed[CB, k, 0, j] == pytest.approx(b, rel=1e-9)
        assert table.packed[C11:C33 + 1, k, 0, j] == pytest.approx(kalker_coefficients(a / b), rel=1e-12)


def test_plain_centred_gap_is_zero_and_constant_along_x(plain):
    *_, table = plain
    for x in (-1e3, 0.0, 0.37, 1e3):
        values, status = table.at(x, 0.0)
        assert status == 0
        assert values["gap"] == pytest.approx([0.0, 0.0], abs=1e-15)
    a, _ = table.at(-5.0, 2.33 * MM, 1e-3)
    b, _ = table.at(5.0, 2.33 * MM, 1e-3)
    assert all(np.array_equal(a[n], b[n], equal_nan=True) for n in FIELDS)


def test_plain_roll_correction_matches_the_search(plain):
    _, _, search, table = plain
    out = np.empty((N_FIELDS, 2))
    worst = 0.0
    for y_w in np.linspace(1.5 * MM, 4.5 * MM, 7):
        for sign in (-1, 1):
            for roll in (-1e-3, 1e-3):
                c, _ = search.search([sign * y_w], roll)
                assert table.lookup(0.0, sign * y_w, roll, out) == 0
                worst = max(worst, np.abs(out[GAP] - (c.gap[:, 0] - table.gap_ref)).max())
    assert worst < 0.5 * UM      # as tests/test_contact_geometry.py for tables.py


# -- the lookup's mechanics ---------------------------------------------------------------

def _synthetic(n_x=3, n_y=5):
    """A table whose fields are linear in x and y_w: q + 10 x + 1000 y_w (+ side)."""
    x = np.array([0.0, 1.0, 3.0])[:n_x]
    y = -2 * MM + 1 * MM * np.arange(n_y)
    q = np.arange(N_FIELDS)[:, None, None, None]
    k = np.arange(2)[None, :, None, None]
    packed = (q + 0.5 * k + 10.0 * x[None, None, :, None] + 1000.0 * y[None, None, None, :]
              ).astype(float)
    packed[track_table.GAP_ROLL] = 0.0
    packed[track_table.GAP_SLOPE] = 0.0
    packed[track_table.GAP_ROLL2] = 0.0
    packed[track_table.GAP_SLOPE2] = 0.0
    return TrackContactTable(x, float(y[0]), 1 * MM, np.ascontiguousarray(packed),
                             np.zeros(2), 0.5, True)


def test_lookup_is_bilinear_and_clamps_in_x():
    table = _synthetic()
    out = np.empty((N_FIELDS, 2))
    for x, y in ((0.25, -1.3 * MM), (2.2, 0.7 * MM), (1.0, 2 * MM), (3.0, -2 * MM)):
        assert table.lookup(x, y, 0.0, out) == 0
        expected = np.arange(N_FIELDS)[:, None] + 0.5 * np.arange(2) + 10 * x + 1000 * y
        keep = np.ones(N_FIELDS, bool)
        keep[[track_table.GAP_ROLL, track_table.GAP_SLOPE, track_table.GAP_ROLL2,
              track_table.GAP_SLOPE2]] = False
        assert out[keep] == pytest.approx(expected[keep], abs=1e-12)
    # outside the positions the end positions hold
    table.lookup(-7.0, 0.5 * MM, 0.0, out)
    assert out[ANGLE] == pytest.approx(ANGLE + 0.5 * np.arange(2) + 0.5, abs=1e-12)
    table.lookup(9.0, 0.5 * MM, 0.0, out)
    assert out[ANGLE] == pytest.approx(ANGLE + 0.5 * np.arange(2) + 30.5, abs=1e-12)
    # roll: read at y_w - r0 roll
    table.lookup(0.0, 0.5 * MM, 2e-3, out)
    assert out[RADIUS] == pytest.approx(RADIUS + 0.5 * np.arange(2) + 1000 * (0.5 * MM - 1 * MM))


def test_lookup_status_codes():
    table = _synthetic()
    out = np.empty((N_FIELDS, 2))
    assert table.lookup(0.5, 0.0, 0.0, out) == track_table.OK == 0
    # outside the y_w grid (directly, or through the roll): 1, the nearest end's values
    assert table.lookup(0.5, 2.5 * MM, 0.0, out) == track_table.OUTSIDE == 1
    assert out[ANGLE] == pytest.approx(ANGLE + 0.5 * np.arange(2) + 5 + 2)
    assert table.lookup(0.5, -2.5 * MM, 0.0, out) == 1
    assert table.lookup(0.5, 1.9 * MM, -1e-3, out) == 1          # y_e = 2.4 mm
    assert table.lookup(0.5, math.nan, 0.0, out) == 1
    # a NaN cell: 2 in the cells around it, 0 on a valid node next to it
    table.packed[GAP, 1, 1, 3] = np.nan
    assert table.lookup(1.5, 0.5 * MM, 0.0, out) == track_table.NAN_CELL == 2
    assert table.lookup(0.5, 1.5 * MM, 0.0, out) == 2
    assert table.lookup(0.0, 0.5 * MM, 0.0, out) == 0             # row x = 0 only
    assert table.lookup(1.5, 0.0, 0.0, out) == 0                  # on node j = 2 exactly
    # a NaN in the second point's block is "no second point", not an error
    table.packed[GAP, 1, 1, 3] = 0.0
    table.packed[GAP2:, :, :, :] = np.nan
    assert table.lookup(1.5, 0.5 * MM, 0.0, out) == 0
    assert np.isnan(out[GAP2:]).all()


def test_lookup_compiled_in_a_loop(designed):
    _, table, _ = designed

    rng = np.random.default_rng(3)
    n = 20_000
    xs, ys = np.sort(rng.uniform(-1.0, 2.0, n)), rng.uniform(-6 * MM, 6 * MM, n)
    out = np.empty((N_FIELDS, 2))
    args = (table.packed, table.x, table.y_start, table.y_step, table.nominal_radius)
    assert track_table.lookup_many(*args, xs, ys, 1e-3, out) == 0  # its time: `scripts/bench.py tables`


# -- building ---------------------------------------------------------------------------------

def test_centred_wheelset_without_rail_is_an_error_naming_x():
    layout = TrackLayout(gauge=1.70, inclination="1:40")
    rails = place_rails(rail_head("60E1"), layout)
    for invalid in ("raise", "nan"):
        with pytest.raises(ContactGeometryError) as err:
            track_contact_table(lambda x: rails, [0.0, 2.5], s1002(), layout, invalid=invalid)
        msg = str(err.value)
        assert msg.startswith("contact table at x = 0.0000 m:") and "y_w = +0.00 mm" in msg
        assert "no rail surface under it" in msg


def test_bad_positions_and_grid_are_refused(plain):
    rails, layout, *_ = plain
    with pytest.raises(ValueError, match="increase strictly"):
        track_contact_table(lambda x: rails, [0.0, 0.0], s1002(), layout)
    with pytest.raises(ValueError, match="y_step"):
        track_contact_table(lambda x: rails, [0.0], s1002(), layout, y_step=0.0)


def _check_positions(crossing, lo, hi, spacing=0.05):
    """crossing_positions over [lo, hi]: the ends, every slice between, and no
    interval over which the surface changes longer than ``spacing``."""
    x = crossing_positions(crossing, lo, hi, spacing)
    inside = crossing.x[(crossing.x >= lo) & (crossing.x <= hi)]
    assert x[0] == lo and x[-1] == hi and np.all(np.diff(x) > 0)
    assert np.isin(inside, x).all()
    changes = np.abs(np.diff(crossing.z_at(x), axis=0)).max(axis=1) > 1e-9
    assert np.all(np.diff(x)[changes] <= spacing + 1e-12)
    return x


def test_crossing_positions_parametric(designed):
    crossing = designed[0]
    x = _check_positions(crossing, -5.0, 4.0)
    # nothing added beyond the end slices, which hold
    assert x[1] == crossing.x[0] and x[-2] == crossing.x[-1]
    with pytest.raises(ValueError):
        crossing_positions(crossing, 1.0, 0.0, 0.05)


def test_crossing_positions_uk(uk):
    x = _check_positions(uk, -75.0, 50.0)
    # plain rail needs no more: the slices from -75 m to the first dense one
    assert x[:4] == pytest.approx(uk.x[:4])


# -- the parametric crossing (no data needed) -------------------------------------------------

def test_parametric_table_builds(designed):
    # its build time is a figure of `python scripts/bench.py tables`, not a test
    _, table, _ = designed
    assert table.packed.shape == (N_FIELDS, 2, table.x.size, 81)
    assert not np.isnan(table.packed[GAP]).any()


def test_parametric_lookup_matches_the_direct_search(designed):
    crossing, table, _ = designed
    rng = np.random.default_rng(5)
    xs = rng.uniform(-0.8, 1.8, 60)
    ys = rng.uniform(-6 * MM, 6 * MM, 60)
    err = lookup_errors(crossing, table, xs, ys)
    # measured (150 points): median 0.05 um, 90 % below 1.3 um, max 74 um at
    # the wing-to-nose kink; y_w between grid nodes adds its own kinks
    assert np.median(err) < 1 * UM
    assert np.percentile(err, 90) < 10 * UM
    assert err.max() < 150 * UM


def test_parametric_wheel_drops_and_changes_rail(designed):
    crossing, table, _ = designed
    xs = np.linspace(-0.8, 1.6, 241)
    gap = np.array([table.at(x, 0.0)[0]["gap"] for x in xs])
    y_rail = np.array([table.at(x, 0.0)[0]["y_rail"] for x in xs])
    assert np.abs(gap[:, 0]).max() < 1e-12                        # the plain left rail
    right = gap[:, 1]
    peak = int(np.argmax(right))
    # the wheel drops toward the nose tip as the wing rail diverges, then the
    # (topped) nose takes it and it rises back to plain level
    assert right[peak] > 1.0 * MM and 0.0 < xs[peak] < 0.3
    # (to 15 nm after the nose: the crossing's 0.1 mm lateral grid)
    assert np.abs(right[xs < -0.45]).max() < 1e-9 and np.abs(right[xs > 0.7]).max() < 0.1 * UM
    wing = y_rail[np.argmin(np.abs(xs - 0.10)), 1]
    nose = y_rail[np.argmin(np.abs(xs - 0.20)), 1]
    assert wing > nose + 0.03                                     # from the field side to the nose


# -- the UK crossing ----------------------------------------------------------------------------

def test_uk_table_builds(uk_table):
    table, _ = uk_table
    assert table.x.size == 150 and table.packed.shape[3] == 121
    # the wheel's edge on the wing rail at large negative y_w near x = 0.3 m: NaN rows
    bad = np.isnan(table.packed[GAP]).any(axis=0)                 # (n_x, n_y)
    rows = np.flatnonzero(bad.any(axis=1))
    assert 0.28 < table.x[rows].min() and table.x[rows].max() < 0.31
    assert table.y_w[bad.any(axis=0)].max() < -11 * MM


def test_uk_full_range_raises_by_default_naming_x(uk):
    with pytest.raises(ContactGeometryError) as err:
        track_contact_table(lambda v: uk.rails_at(v, UPRIGHT), [0.2, 0.28766], s1002(), UPRIGHT)
    msg = str(err.value)
    assert msg.startswith("contact table at x = 0.2877 m:") and err.value.side == "right"
    assert err.value.y < -13 * MM and "edge would touch" in msg


def test_uk_nan_cell_is_flagged(uk_table):
    table, _ = uk_table
    out = np.empty((N_FIELDS, 2))
    assert table.lookup(0.29, -14.6 * MM, 0.0, out) == 2
    assert table.lookup(0.29, -5.0 * MM, 0.0, out) == 0


def test_uk_lookup_matches_the_direct_search(uk, uk_table):
    table, _ = uk_table
    xs = np.linspace(-0.5, 1.5, 41)
    err = np.concatenate([lookup_errors(uk, table, xs, np.full(xs.size, y)) for y in (0.0, 3 * MM)])
    # documented (200 x, y_w = 0, +-3 mm): median < 1 nm, 95 % below 5.2 um, max 88 um
    assert np.median(err) < 0.1 * UM
    assert np.percentile(err, 95) < 10 * UM
    assert err.max() < 120 * UM


def test_uk_wheel_dips_and_the_contact_moves_to_the_nose(uk_table):
    table, _ = uk_table
    xs = np.linspace(-0.5, 1.0, 301)
    values = [table.at(x, 0.0)[0] for x in xs]
    gap = np.array([v["gap"] for v in values])
    y_rail = np.array([v["y_rail"][1] for v in values])
    assert np.abs(gap[:, 0]).max() < 1e-12                        # the plain left rail
    right = gap[:, 1]
    before, peak = right[0], int(np.argmax(right))
    # measured: -0.61 mm over the wing rail before, +0.28 mm at x = 0.268 m (direct
    # search: +0.38 mm at 0.277 m), -0.40 mm on the nose
    assert 0.2 < xs[peak] < 0.35
    assert right[peak] - before > 0.5 * MM
    assert right[np.argmin(np.abs(xs - 0.5))] < right[peak] - 0.4 * MM
    # the contact jumps once, from the wing rail (field side) to the nose
    wing_side = y_rail > 0.76
    assert wing_side[xs < 0.25].all() and not wing_side[(xs > 0.32) & (xs < 0.9)].any()
    # (smeared over the one slice interval that holds it, 0.26801..0.28766 m)
    toward_nose = np.flatnonzero(np.diff(y_rail) < -5 * MM)
    assert toward_nose.size >= 1 and np.all((xs[toward_nose] > 0.26) & (xs[toward_nose] < 0.29))
    # the slices on either side of it: the wing rail carries, then the nose
    j = int(np.argmin(np.abs(table.y_w)))
    before, after = np.searchsorted(table.x, [0.26801, 0.28766])
    assert table.packed[Y_RAIL, 1, before, j] > 0.79 > 0.73 > table.packed[Y_RAIL, 1, after, j]


def test_uk_refine_bounds_the_kink_error(uk):
    rails_at = lambda v: uk.rails_at(v, UPRIGHT)  # noqa: E731
    x = crossing_positions(uk, 0.2, 0.4, 0.05)
    kwargs = dict(y_min=-5 * MM, y_max=5 * MM)
    coarse = track_contact_table(rails_at, x, s1002(), UPRIGHT, **kwargs)
    fine = track_contact_table(rails_at, x, s1002(), UPRIGHT, refine=5 * UM, **kwargs)
    assert fine.x.size > coarse.x.size and np.isin(x, fine.x).all()
    xs = np.linspace(0.2, 0.4, 41)
    for table, bound in ((coarse, None), (fine, 12 * UM)):
        # the same reference as the full table's: the plain slice's centred gap
        err = lookup_errors(uk, table, xs, np.zeros(xs.size))
        if bound is None:
            assert err.max() > 30 * UM      # the kink error the refinement is for
        else:
            assert err.max() < bound


# -- the cache ----------------------------------------------------------------------------------

class CountingCache(FileTableCache):
    def __init__(self, folder):
        super().__init__(folder)
        self.gets, self.puts = 0, 0

    def get(self, key):
        self.gets += 1
        return super().get(key)

    def put(self, key, arrays):
        self.puts += 1
        return super().put(key, arrays)


def test_cache_round_trip(plain, tmp_path, monkeypatch):
    rails, layout, *_ = plain
    cache = CountingCache(tmp_path / "cache")
    build = lambda: track_contact_table(lambda x: rails, [0.0, 1.0], s1002(), layout,  # noqa: E731
                                        cache=cache)
    first = build()
    files = list((tmp_path / "cache").glob("contact-*.npz"))
    assert len(files) == 1 and cache.puts == 1
    assert not list((tmp_path / "cache").glob("*.tmp"))             # renamed into place

    def no_search(*args, **kwargs):
        raise AssertionError("a cached table was rebuilt")

    monkeypatch.setattr(track_table, "ContactSearch", no_search)
    again = build()
    assert cache.puts == 1
    assert np.array_equal(again.packed, first.packed, equal_nan=True)
    assert np.array_equal(again.x, first.x) and np.array_equal(again.gap_ref, first.gap_ref)
    assert (again.y_start, again.y_step, again.nominal_radius, again.two_point) == (
        first.y_start, first.y_step, first.nominal_radius, first.two_point)


def test_cache_key_covers_the_inputs(plain):
    rails, layout, *_ = plain
    grid = (-0.015, 2.5e-4, 121)
    base = table_key([rails], [0.0], s1002(), layout, grid, dict(two_point=False))
    moved = (rails.left, rails.right.translate(0.0, 1e-9))
    assert table_key([moved], [0.0], s1002(), layout, grid, dict(two_point=False)) != base
    assert table_key([rails], [0.0], s1002(), layout, grid, dict(two_point=True)) != base
    assert table_key([rails], [0.1], s1002(), layout, grid, dict(two_point=False)) != base
    assert table_key([rails], [0.0], s1002(), TrackLayout(gauge=1.432), grid,
                     dict(two_point=False)) != base
    assert table_key([rails], [0.0], s1002(), layout, (-0.015, 2.5e-4, 120),
                     dict(two_point=False)) != base
    assert table_key([rails], [0.0], s1002(), layout, grid, dict(two_point=False)) == base
    assert len(base) == 64


def test_corrupt_cache_file_is_rebuilt(plain, tmp_path):
    rails, layout, *_ = plain
    cache = CountingCache(tmp_path)
    ref = track_contact_table(lambda x: rails, [0.0], s1002(), layout, cache=cache)
    (path,) = tmp_path.glob("contact-*.npz")
    for junk in (b"not an npz at all", path.read_bytes()[:200]):
        path.write_bytes(junk)
        got = track_contact_table(lambda x: rails, [0.0], s1002(), layout, cache=cache)
        assert np.array_equal(got.packed, ref.packed, equal_nan=True)
        assert "packed" in cache.get(path.stem.removeprefix("contact-"))   # replaced, readable
    # a readable npz that is not a table: rebuilt too
    key = path.stem.removeprefix("contact-")
    cache.put(key, dict(packed=np.zeros(3)))
    got = track_contact_table(lambda x: rails, [0.0], s1002(), layout, cache=cache)
    assert np.array_equal(got.packed, ref.packed, equal_nan=True)
    assert cache.get(key)["packed"].shape == ref.packed.shape


def test_cache_folder_and_failures(tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "env"))
    assert FileTableCache().folder == tmp_path / "env"
    monkeypatch.delenv(ENV_VAR)
    assert FileTableCache().folder == Path.home() / ".cache" / "vtirun"
    # a folder that cannot be made: not written, no error
    blocker = tmp_path / "file"
    blocker.write_text("x")
    cache = FileTableCache(blocker / "sub")
    assert cache.put("ab" * 32, dict(a=np.zeros(2))) is None
    assert cache.get("ab" * 32) is None
    with pytest.raises(ValueError, match="hex digest"):
        cache.path("../escape")
