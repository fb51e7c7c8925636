"""Issue 13 item 3: the tabulated crossing contact against the online search
(contact.crossing.search: online, the contact searched at every position a wheel
reaches at a time step near the transfer) through the transfer: gap within 10 um,
P1 and P2 within 1%."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from vtirun.build import prepare
from vtirun.build.profiles import online_positions
from vtirun.config import load
from vtirun.contact import track_table as tt
from vtirun.runner import run

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"


def _runs(name: str, online_range: str, lateral_range: str = "8 mm"):
    """The scenario run with the default table and with the online search (a narrower
    lateral range than the default for both: the online table has one position per step
    and wheelset near the transfer)."""
    d0 = yaml.safe_load((ROOT / "configs" / name).read_text())
    d0.pop("settlement", None)
    cr = d0["contact"]["crossing"]
    if "slices" in cr:
        cr["slices"] = str(SHARED / "uk_crossing" / "uk_crossing.slcs")
    d0["contact"]["lateral_range"] = lateral_range
    d0["limits"] = {"table_points": 2_000_000}
    out = {}
    for mode in ("table", "online"):
        d = yaml.safe_load(yaml.safe_dump(d0))
        d["contact"]["crossing"].update(search=mode, online_range=online_range)
        sc, src = load.loads(yaml.safe_dump(d), str(ROOT / "configs" / name))
        prep = prepare(sc, src)
        out[mode] = (run(sc, prep, ""), prep.problem.contact3d)
    return out


def _check(out, window: float):
    (r_on, c_on), (r_tab, c_tab) = out["online"], out["table"]
    side = 1  # the crossing is on the right rail in the shipped scenarios
    wheels = np.flatnonzero(np.arange(r_on.contact_force.shape[1]) % 2 == side)
    for w in wheels:
        x, y = r_on.wheel_x[:, w], r_on.contact["wheelset_y"][:, w]
        at = np.abs(x - r_on.impact_x[np.flatnonzero(r_on.impact_wheel == w)[0]]) < window
        on = tt.sample(c_on.packed, c_on.x_tab, c_on.y_start, c_on.y_step, c_on.nominal_radius, x[at], y[at])
        tab = tt.sample(c_tab.packed, c_tab.x_tab, c_tab.y_start, c_tab.y_step, c_tab.nominal_radius, x[at], y[at])
        gap = np.abs(tab[:, tt.GAP, side] - on[:, tt.GAP, side])
        assert np.nanmax(gap) < 10e-6, f"wheel {w}: table gap {np.nanmax(gap) * 1e6:.1f} um from the online search"
        radius = np.abs(tab[:, tt.RADIUS, side] - on[:, tt.RADIUS, side])
        assert np.nanmedian(radius) < 10e-6
    np.testing.assert_allclose(r_tab.p1, r_on.p1, rtol=0.01)
    np.testing.assert_allclose(r_tab.p2, r_on.p2, rtol=0.01)


def test_online_positions_are_every_visit_near_the_transfer():
    x = np.linspace(0.0, 2.0, 41)
    packed = np.zeros((tt.N_FIELDS, 2, x.size, 3))
    packed[tt.Y_RAIL, 1] = np.where(x < 1.01, 0.74, 0.72)[:, None]  # the contact jumps between 1.0 and 1.05
    table = tt.TrackContactTable(x, -1e-3, 1e-3, packed, np.zeros(2), 0.46)
    visits = 0.3 + 0.00066 * np.arange(2500)
    pos = online_positions(table, 1, visits, 0.2)
    near = visits[np.abs(visits - 1.025) <= 0.2]
    assert np.all(np.isin(near, pos)) and np.all(np.diff(pos) > 0)
    assert np.array_equal(pos[pos < 1.025 - 0.2], x[x < 1.025 - 0.2])


def test_the_table_agrees_with_the_online_search_on_the_parametric_crossing():
    _check(_runs("parametric_crossing.yaml", "0.12 m"), 0.08)


@pytest.mark.slow
def test_the_table_agrees_with_the_online_search_on_the_measured_crossing():
    if not SHARED.is_dir():
        pytest.skip(f"needs the measured crossing at {SHARED} (a fresh clone has no ../shared)")
    _check(_runs("uk_crossing_facing.yaml", "0.5 m"), 0.3)
