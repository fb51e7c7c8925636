"""The 3-D vehicle-track interaction: profile contact, lateral dynamics, creep (issue 3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, SHARED_DATA
from conftest import changed as _changed
from typer.testing import CliRunner

from vtirun.build import prepare
from vtirun.cli import app
from vtirun.config.schema import Scenario
from vtirun.contact.tables import equivalent_conicity, klingel_wavelength
from vtirun.contact.track_table import FIELDS
from vtirun.post.run_tables import impact_table
from vtirun.post.solution import postprocess
from vtirun.solver import coupled

PLAIN = {
    "name": "free wheelset on plain line",
    "track": {
        "rail": {"type": "60E1"},
        "sleepers": {"spacing": 0.6, "count": 55, "mass": 300.0, "length": 2.6},
        "pads": {"vertical_stiffness": 150e6, "damping": {"viscous": 30e3}, "lateral_stiffness": 400e6,
                 "lateral_damping": 240e3},
        "trackbed": {"both": {"stiffness": 70e6, "damping": {"viscous": 60e3}},
                     "lateral": {"stiffness": 40e6, "damping": 240e3}},
    },
    "vehicle": {"speed": 10.0, "start": 3.0, "axle_load": 100e3,
                "wheelsets": [{"x": 0.0, "mass": 1500.0, "yaw_inertia": 800.0, "lateral_start": 0.002}]},
    "contact": {"model": "profiles", "wheel": "S1002", "rail": "60E1", "inclination": "1:40", "gauge": 1.435,
                "back_to_back": 1.360},
    "excitation": {"kind": "smooth"},
    "solver": {"time_step": 5e-5, "distance": 25.0},
}
UK = ROOT / "configs" / "uk_crossing_facing.yaml"
needs_data = pytest.mark.skipif(not (SHARED_DATA / "uk_crossing").is_dir(),
                                reason=f"reference data not present at {SHARED_DATA} (a fresh clone has no ../shared)")


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("VTIRUN_CACHE", str(tmp_path_factory.getbasetemp() / "contact-tables"))


def _run(doc: dict, base_dir: Path = ROOT):
    sc = Scenario.model_validate(doc)
    prep = prepare(sc, None, base_dir)
    sol = coupled.solve(prep.problem)
    return prep, sol, postprocess(sc, prep, sol, "")


def test_free_wheelset_oscillates_with_the_klingel_wavelength():
    prep, sol, res = _run(PLAIN)
    y = res.contact["wheelset_y"][:, 0]
    x = sol.wheel_x[:, 0]
    k = np.flatnonzero(np.diff(np.sign(y)) != 0)
    crossings = x[k] - y[k] * (x[k + 1] - x[k]) / (y[k + 1] - y[k])
    assert crossings.size >= 4
    wavelength = crossings[2] - crossings[0]
    amplitude = 0.5 * (y.max() - y.min())
    c3 = prep.problem.contact3d
    y_grid = c3.y_start + c3.y_step * np.arange(c3.packed.shape[3])
    radius = c3.packed[FIELDS.index("radius"), :, 0]
    conicity = equivalent_conicity(y_grid, radius[1] - radius[0], amplitude)
    expected = klingel_wavelength(conicity, 0.46, 0.7535)
    assert wavelength == pytest.approx(expected, rel=0.05)
    # a free wheelset on tangent track neither grows nor decays fast at low speed
    assert 0.8 * 0.002 < amplitude < 1.05 * 0.002


def test_centred_wheelset_on_symmetric_track_stays_centred_and_loads_like_the_vertical_model():
    doc = _changed(PLAIN, **{"vehicle.wheelsets": [{"x": 0.0, "mass": 1500.0}], "solver.distance": 3.0})
    _, sol, res = _run(doc)
    assert np.abs(res.contact["wheelset_y"]).max() < 1e-6
    fy = res.contact["lateral_force"]
    np.testing.assert_allclose(fy[:, 0], -fy[:, 1], atol=1e-6 * np.abs(fy).max())
    # the wheel load is shared with the vertical part of the lateral spin-creep force
    np.testing.assert_allclose(sol.contact_force[-1], 50e3, rtol=0.03)
    # the contact angle on the tread is small and the normal force carries the load
    assert np.all(np.abs(res.contact["contact_angle"]) < 0.1)



def test_static_start_spreads_the_rails_by_the_contact_loads():
    """The rails' static lateral load balances the lateral forces on the wheels (the
    track's share of the contact loads sums to minus the wheels' share)."""
    from vtirun.linalg import banded
    from vtirun.model.track import Y

    doc = _changed(PLAIN, **{"vehicle.wheelsets": [{"x": 0.0, "mass": 1500.0, "lateral_start": 0.004}],
                             "solver.distance": 0.1})
    p = prepare(Scenario.model_validate(doc), None, ROOT).problem
    s0 = coupled.static_state(p, banded.factorize(p.track.stiffness).solve, p.start_x)
    f = coupled.lateral_start_load(p, s0)
    y_dofs = p.track.rail_dof[:, :, Y].ravel()
    on_rails = f[y_dofs[y_dofs >= 0]].sum()
    _, _, res = _run(doc)
    on_wheels = res.contact["lateral_force"][0].sum()
    assert abs(on_rails) > 1e3  # a wheelset 4 mm off centre pushes the rails sideways
    # the run's first step already sees the rails spread, which moves the contact a little
    assert on_rails == pytest.approx(-on_wheels, rel=0.02)


def test_creep_forces_stay_within_the_friction_limit():
    _, _, res = _run(_changed(PLAIN, **{"solver.distance": 6.0}))
    c = res.contact
    tangential = np.hypot(c["longitudinal_force"], c["lateral_creep_force"])
    assert np.all(tangential <= 0.4 * c["normal_force"] * (1 + 1e-9) + 1e-9)
    assert np.all(c["t_gamma"] >= 0)


@needs_data
def test_uk_crossing_transfer_dip_and_impacts():
    doc = yaml.safe_load(UK.read_text())
    prep, sol, res = _run(doc, UK.parent)
    w = 1  # the leading right wheel runs over the crossing
    x = sol.wheel_x[:, w]
    y_rail = res.contact["y_rail"][:, w]
    before, after = (x > 15.9) & (x < 16.4), (x > 16.7) & (x < 17.0)
    assert y_rail[before].min() > 0.765 and y_rail[after].max() < 0.735  # wing rail, then nose
    gap = res.contact["gap"][:, w]
    around = (x > 16.3) & (x < 16.9)
    i = np.argmax(np.where(around, gap, -np.inf))
    assert gap[i] > gap[before].mean() + 5e-4 and gap[i] > gap[after].mean() + 3e-4  # the wheel drops, then recovers
    imp = impact_table(res).columns
    row = list(imp["wheel"]).index(w)
    assert imp["P1"][row] > imp["P2"][row] > 1.5 * res.static_wheel_load[w]
    assert abs(imp["event_x"][row] - 16.57) < 0.1

    trailing = impact_table(_run(_changed(doc, **{"contact.crossing.direction": "trailing"}), UK.parent)[2]).columns
    assert abs(trailing["P1"][0] - imp["P1"][row]) > 0.1 * imp["P1"][row]

    slow = impact_table(_run(_changed(doc, **{"vehicle.speed": 20.0}), UK.parent)[2]).columns
    assert slow["P1"][0] < imp["P1"][row] and slow["P2"][0] < imp["P2"][row]


def _cli(tmp_path, doc, extra_files=()):
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(doc))
    res = CliRunner().invoke(app, ["simulate", str(path), "-o", str(tmp_path / "r.h5"), "-q"])
    return res


@pytest.mark.parametrize("change, message", [
    ({"contact.gauge": 1.6}, "find no rail"),
    ({"track.pads.lateral_stiffness": None}, "lateral stiffness"),
    ({"contact.wheel": {"file": "wheel.txt"}}, "wheel.txt"),
    ({"contact.crossing": {"slices": "bad.slcs", "position": 10.0}}, "bad.slcs"),
])
def test_bad_profile_input(tmp_path, change, message):
    (tmp_path / "wheel.txt").write_text("0 1 2\n3 4 5\n")  # three columns: not a profile
    (tmp_path / "bad.slcs").write_text("0 1000\n2\n0 0 0\n1\n 1.0 'a.txt'\n 0.5 'a.txt'\n")
    (tmp_path / "a.txt").write_text("".join(f"{-20 + 4 * i} {0.01 * i * i}\n" for i in range(10)))
    res = _cli(tmp_path, _changed(PLAIN, **{"solver.distance": 1.0}, **change))
    assert res.exit_code == 2, res.output
    assert message in res.output and "scenario.yaml" in res.output
    assert not (tmp_path / "r.h5").exists()


def test_run_file_holds_the_contact_histories_and_summary(tmp_path):
    doc = _changed(PLAIN, **{"solver.distance": 1.0})
    res = _cli(tmp_path, doc)
    assert res.exit_code == 0, res.output
    from vtirun.io import hdf5

    r = hdf5.read(tmp_path / "r.h5")
    assert r.contact["y_rail"].shape == r.contact_force.shape
    assert r.contact_summary["max_peak_pressure"].min() > 5e8
    out = CliRunner().invoke(app, ["summary", str(tmp_path / "r.h5"), "--table", "contact", "--format", "csv"])
    assert out.exit_code == 0 and "max_t_gamma" in out.output


def test_parametric_crossing_impacts_grow_with_the_nose_topping():
    path = ROOT / "configs" / "parametric_crossing.yaml"
    doc = yaml.safe_load(path.read_text())
    p1, p2 = [], []
    for topping in (0.0045, 0.0052, 0.006):
        imp = impact_table(_run(_changed(doc, **{"contact.crossing.design.topping": topping}), path.parent)[2]).columns
        p1.append(imp["P1"][0])
        p2.append(imp["P2"][0])
    assert np.all(np.diff(p1) > 0) and np.all(np.diff(p2) > 0)


def test_two_point_split_follows_the_parallel_hertz_law():
    """Two parallel Hertz springs (wing rail and nose) share a vertical force by their
    common approach; the second carries nothing until its offset is closed."""
    from vtirun.solver.contact3d import split_two_point

    for offset in (0.0, 2e-6, 1e-5):
        f1 = split_two_point(80e3, 5e-8, 6e-8, offset)
        d = 5e-8 * f1 ** (2 / 3)
        assert f1 + (max(d - offset, 0.0) / 6e-8) ** 1.5 == pytest.approx(80e3, rel=1e-9)
    # equal springs without offset share equally
    assert split_two_point(80e3, 5e-8, 5e-8, 0.0) == pytest.approx(40e3, rel=1e-9)
    assert split_two_point(80e3, 5e-8, 6e-8, 1.0) == pytest.approx(80e3)  # the second never touches
