"""Direct and indirect fixings (track.baseplates) against their limits and closed forms.

An indirect fixing is rail -> rail pad (k1, c1) -> baseplate (mass m, roll inertia I)
-> baseplate pad (k2, c2) -> rail seat; see vtirun.model.fixing."""

import csv

import h5py
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import ROOT, changed, plain_line
from typer.testing import CliRunner

from vtirun.build import checker, prepare
from vtirun.build.track import build_track
from vtirun.cli import app
from vtirun.config.schema import Scenario
from vtirun.io import hdf5
from vtirun.model import fixing
from vtirun.model.receptance import load_vector, peaks, receptance
from vtirun.post.solution import postprocess
from vtirun.solver.coupled import solve

runner = CliRunner()

#: a short run over a dipped joint (the wheel passes sleepers 5 to 8 of 20, 0.6 m apart)
RUN = {"track.sleepers.count": 20, "vehicle.start": 3.0, "solver.distance": 2.0,
       "excitation": {"kind": "dipped_joint", "position": 4.2, "dip_angle": 0.01}}
ETA, F_REF = 0.2, 300.0


def pad(k: float, eta: float = ETA, f_ref: float = F_REF) -> dict:
    """A pad of stiffness k [N/m] with hysteretic damping: c = eta k / (2 pi f_ref)."""
    return {"vertical_stiffness": k, "damping": {"loss_factor": eta, "frequency": f_ref}}


def run(**changes):
    sc = Scenario.model_validate(plain_line(**{**RUN, **changes}))
    prep = prepare(sc)
    return postprocess(sc, prep, solve(prep.problem), "")


def track_of(**changes):
    return prepare(Scenario.model_validate(plain_line(**changes))).problem.track


def rel(a, b) -> float:
    """Largest difference of a from b relative to the largest |b|."""
    return float(np.nanmax(np.abs(np.asarray(a) - b)) / np.nanmax(np.abs(b)))


@pytest.mark.parametrize("excitation", [{"kind": "smooth"}, RUN["excitation"]], ids=["smooth", "dipped joint"])
def test_a_very_stiff_baseplate_pad_is_the_direct_fixing(excitation):
    """k2 = 1000 k1: the baseplate moves with the seat, so the limit is the direct fixing
    whose sleeper also carries both baseplates: mass m_s + 2 m, roll inertia
    I_s + 2 (m (g/2)^2 + I) with I = m w^2 / 12 (gauge g = 1.5 m, width w = 0.35 m).
    The rail-seat (rail pad) force and the ballast force, maxima per sleeper end and
    histories, and the wheel force agree within 0.5 % (of the largest value). The
    baseplate pad carries the rail pad's force less the baseplate's inertia, m a_seat:
    on smooth rail within 0.5 % of it too, but not at the dipped joint (m a reaches
    1.5 kN there, 2.5 % of the largest pad force). A baseplate pad only as stiff as the
    rail pad is outside 0.5 % (so the test can fail)."""
    m, w, m_s, length = 15.0, 0.35, 300.0, 2.5
    i_s = m_s * length**2 / 12 + 2 * (m * 0.75**2 + m * w**2 / 12)
    direct = run(**{"track.sleepers.mass": m_s + 2 * m, "track.sleepers.roll_inertia": i_s,
                    "excitation": excitation})
    plates = {"mass": m, "width": w, "pad": pad(150e9)}
    stiff = run(**{"track.baseplates": plates, "excitation": excitation})
    assert rel(stiff.pad_force_max, direct.pad_force_max) < 5e-3
    assert rel(stiff.pad_force, direct.pad_force) < 5e-3
    assert rel(stiff.envelopes["max_ballast_force"], direct.envelopes["max_ballast_force"]) < 5e-3
    assert rel(stiff.ballast_force, direct.ballast_force) < 5e-3
    assert rel(stiff.contact_force, direct.contact_force) < 5e-3
    on_plate = rel(stiff.baseplate_pad_force, direct.pad_force)
    assert on_plate < 5e-3 if excitation["kind"] == "smooth" else 0.01 < on_plate < 0.05
    soft = run(**{"track.baseplates": {**plates, "pad": pad(150e6)}, "excitation": excitation})
    assert rel(soft.pad_force_max, direct.pad_force_max) > 5e-3


def series_pair(m: float):
    """Indirect (k1 = 400, k2 = 250 kN/mm, baseplates of mass m [kg]) and direct fixing
    with the pads in series, k1 k2 / (k1 + k2): changes for plain_line."""
    k1, k2 = 400e6, 250e6
    return ({"track.pads": pad(k1), "track.baseplates": {"mass": m, "pad": pad(k2)}},
            {"track.pads": pad(fixing.series(k1, k2))})


@pytest.mark.parametrize("bearer", ["rigid", "flexible"])
def test_a_massless_baseplate_is_the_two_pads_in_series_in_the_receptance(bearer):
    """Without mass the baseplate only passes the force on: the two Kelvin pads in series
    have the complex stiffness (k1 + i w c1)(k2 + i w c2) / (k1 + k2 + i w (c1 + c2)),
    which is the Kelvin pad k1 k2 / (k1 + k2), c1 c2 / (c1 + c2) exactly when c1/k1 =
    c2/k2 (here: the same loss factor at the same frequency). m -> 1e-5 kg leaves the
    baseplate's own mode near 10^5 Hz, which changes H below 3 kHz by about (f/f_b)^2.
    On rigid sleepers and on flexible beam bearers (the baseplate pad on the bearer's
    seat node, its roll on the node's rotation)."""
    indirect, direct = series_pair(1e-5)
    base = {"track.sleepers.count": 16, "track.sleepers.model": bearer, "vehicle.start": 3.0,
            "solver.distance": 0.1}
    f = np.arange(0.0, 3000.0, 10.0)
    h_i = receptance(track_of(**base, **indirect), 4.35, f)
    h_d = receptance(track_of(**base, **direct), 4.35, f)
    assert np.max(np.abs(h_i - h_d) / np.abs(h_d)) < 2e-5
    # a real baseplate (12 kg) changes it by far more
    h_12 = receptance(track_of(**base, **series_pair(12.0)[0]), 4.35, f)
    assert np.max(np.abs(h_12 - h_d) / np.abs(h_d)) > 0.05


def test_a_massless_baseplate_is_the_two_pads_in_series_in_a_time_run():
    """The same pair over the dipped joint: wheel force, rail-pad and baseplate-pad forces
    (both equal the series pad's) and ballast forces agree to 1e-7 of their largest."""
    indirect, direct = series_pair(1e-5)
    a, b = run(**indirect), run(**direct)
    assert rel(a.contact_force, b.contact_force) < 1e-7
    for got in (a.pad_force, a.baseplate_pad_force):
        assert rel(got, b.pad_force) < 1e-7
    assert rel(a.ballast_force, b.ballast_force) < 1e-7
    assert rel(a.baseplate_pad_force_max, b.pad_force_max) < 1e-7


def two_mass_receptance(f, rail_mass, k1, k2, plate_mass, eta, f_ref):
    """Closed form: rail (mass M) on K1 = n k1 on the n baseplates (n m) on K2 = n k2 on
    rigid ground, loaded on the rail by a unit harmonic force. With K_j* = K_j (1 + i
    eta f / f_ref) (the pads' c = eta k / (2 pi f_ref)) the equations
        (K1* - w^2 M) z_r - K1* z_b = 1,   -K1* z_r + (K1* + K2* - w^2 m) z_b = 0
    give the receptance H = z_r = (K1* + K2* - w^2 m) / ((K1* - w^2 M)(K1* + K2* - w^2 m) - K1*^2)."""
    w2 = (2 * np.pi * f) ** 2
    c1, c2 = (k * (1 + 1j * eta * f / f_ref) for k in (k1, k2))
    return (c1 + c2 - w2 * plate_mass) / ((c1 - w2 * rail_mass) * (c1 + c2 - w2 * plate_mass) - c1**2)


def two_mass_frequencies(rail_mass, k1, k2, plate_mass) -> np.ndarray:
    """The undamped natural frequencies [Hz] of the same two masses: roots of
    det([[K1 - w^2 M, -K1], [-K1, K1 + K2 - w^2 m]]) = 0."""
    m = np.diag([rail_mass, plate_mass])
    k = np.array([[k1, -k1], [-k1, k1 + k2]])
    return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)) / (2 * np.pi)


def test_receptance_shows_the_baseplate_resonance_at_the_two_mass_frequency():
    """The limit in which rail seat, baseplate and sleeper reduce to two masses: three
    sleepers 0.6 m apart on a trackbed of 1e12 N/m (the sleepers stand still: the
    sleeper-on-trackbed mode is near 13 kHz) and rails 10^4 times stiffer than 60E1 (E
    and G; their first free-free bending mode, near 36 kHz, keeps them rigid), both
    loaded at the middle sleeper, so that each rail only bounces (its pitch is not
    excited). Per rail: its whole mass M (rho A over the 1.8 m of rail) on the three
    rail pads, K1 = 3 k1, on the three baseplates, 3 m, on their pads, K2 = 3 k2, on
    the ground: two_mass_receptance. Its upper natural frequency is the baseplate
    resonance (k1 = 600, k2 = 180 kN/mm, m = 12 kg: 1409.5 Hz, above the plate held
    by a still rail, sqrt((k1 + k2)/m) / 2 pi = 1283 Hz, where H has its
    antiresonance). The model's two receptance peaks are the closed form's within
    0.1 %, the upper one within 0.5 % of the undamped frequency; |H| agrees within 3 %
    (the rails' residual bending, (f / 36 kHz)^2, and the trackbed, k2 / 1e12); the
    direct fixing of the same track has no peak near it."""
    k1, k2, m, eta, f_ref = 600e6, 180e6, 12.0, 0.02, 1000.0
    rigid = {"type": "60E1", "e": 2.1e15, "g": 8.1e14}
    base = {"track.sleepers.count": 3, "track.rail": rigid, "track.pads": pad(k1, eta, f_ref),
            "track.trackbed.both": {"stiffness": 1e12, "damping": {"viscous": 0.0}},
            "vehicle.start": 0.6, "solver.distance": 0.1}
    tr = track_of(**base, **{"track.baseplates": {"mass": m, "pad": pad(k2, eta, f_ref)}})
    rail_mass = tr.sections.mass[0, 0] * (tr.nodes_x[-1] - tr.nodes_x[0])
    assert rail_mass == pytest.approx(60.21 * 1.8, rel=1e-3)
    f = np.arange(50.0, 3000.0, 1.0)
    h = receptance(tr, 0.6, f, (0, 1))
    closed = two_mass_receptance(f, rail_mass, 3 * k1, 3 * k2, 3 * m, eta, f_ref)
    assert np.max(np.abs(h - closed) / np.abs(closed)) < 0.03
    got, want = peaks(f, np.abs(h)), peaks(f, np.abs(closed))
    assert len(got) == len(want) == 2
    for a, b in zip(got, want):
        assert a.frequency == pytest.approx(b.frequency, rel=1e-3)
    f_plate = two_mass_frequencies(rail_mass, 3 * k1, 3 * k2, 3 * m)[1]
    assert f_plate == pytest.approx(1409.5, abs=0.5)
    assert got[1].frequency == pytest.approx(f_plate, rel=5e-3)
    assert fixing.plate_frequency(k1, tr.baseplates)[0] == pytest.approx(np.sqrt((k1 + k2) / m) / (2 * np.pi))
    direct = peaks(f, np.abs(receptance(track_of(**base), 0.6, f, (0, 1))))
    assert all(abs(p.frequency - f_plate) > 200 for p in direct)


def lateral_track(plates: dict | None, pads: dict):
    """The 3-D track model (vertical and lateral planes) of plain_line with ``plates``."""
    doc = plain_line(**{"track.sleepers.count": 12, "track.pads": pads,
                        "track.trackbed.lateral": {"stiffness": 40e6, "damping": 10e3}})
    if plates is not None:
        doc["track"]["baseplates"] = plates
    sc = Scenario.model_validate(doc)
    return build_track(sc.track, 4, checker.Checker(None), lateral=True)[0]


def test_3d_indirect_fixing_is_the_pads_in_series_statically_and_has_the_baseplate_dofs():
    """The 3-D model: each baseplate owns z, y and roll (mass m, m and m w^2/12); under
    a vertical and a lateral unit load on the rail, its static deflections equal those
    of the direct fixing whose vertical and lateral pads are the two in series (the
    baseplate's roll is loaded by neither)."""
    k1, k2, l1, l2 = 400e6, 250e6, 80e6, 60e6
    plates = {"mass": 12.0, "width": 0.4, "pad": {**pad(k2), "lateral_stiffness": l2, "lateral_damping": 5e3}}
    ind = lateral_track(plates, {**pad(k1), "lateral_stiffness": l1})
    dr = lateral_track(None, {**pad(fixing.series(k1, k2)), "lateral_stiffness": fixing.series(l1, l2)})
    assert np.all(ind.baseplate_dof >= 0) and ind.baseplate_dof.shape == (24, 3)
    assert ind.ndof == dr.ndof + 3 * 24
    mass = ind.mass.diagonal()[ind.baseplate_dof]
    np.testing.assert_allclose(mass, np.tile([12.0, 12.0, 12.0 * 0.4**2 / 12], (24, 1)))
    for tr_ in (ind, dr):
        assert np.all(np.linalg.eigvalsh(tr_.stiffness.toarray()) > 0)
    for dof in ("z", "y"):
        loads = []
        for tr_ in (ind, dr):
            e = tr_.locate(3.3)[0]
            n = np.zeros(tr_.ndof)
            n[tr_.rail_dof[0, e, 0 if dof == "z" else 1]] = 1.0
            u = spla.spsolve(sp.csc_matrix(tr_.stiffness), n)
            loads.append(u[tr_.rail_dof[0, :, 0 if dof == "z" else 1]])
        np.testing.assert_allclose(loads[0], loads[1], rtol=1e-9, atol=1e-9 * np.max(np.abs(loads[1])))


def test_baseplates_on_some_sleepers_and_rails_only():
    """``sleepers`` and ``rails`` choose the seats; the others keep the direct fixing, and
    the run file holds the baseplate-pad forces there as NaN, in N."""
    tr = track_of(**{"track.baseplates": {"mass": 12.0, "pad": pad(200e6), "sleepers": [4, 2], "rails": ["right"]}})
    np.testing.assert_array_equal(tr.baseplates.sleeper, [2, 4])
    np.testing.assert_array_equal(tr.baseplates.side, [1, 1])
    k = tr.fixing_stiffness
    assert k[2, 1] == pytest.approx(fixing.series(150e6, 200e6)) and k[2, 0] == 150e6 and k[3, 1] == 150e6
    # the rail pad of a direct seat still joins the rail to the sleeper's seat point
    idx, coef, kp, _ = tr.pad_rows()
    assert idx.shape[0] == 2 * 40 + 2 and kp[-1] == 200e6
    assert idx[2 * 2 + 1, 1] == tr.baseplate_dof[0, 0] and idx[2 * 2, 1] == tr.sleeper_dof[2, 0]


def test_baseplate_outputs_in_the_run_file(tmp_path):
    res = run(**{"track.baseplates": {"mass": 12.0, "pad": pad(200e6), "sleepers": [5, 6, 7]}})
    path = hdf5.write(res, tmp_path / "run.h5")
    with h5py.File(path) as f:
        top = f["summary/baseplate_pad_force_max"]
        hist = f["histories/baseplate_pad_force"]
        assert top.attrs["unit"] == "N" and hist.attrs["unit"] == "N"
        assert top.shape == (20, 2) and hist.shape == f["histories/pad_force"].shape
        assert np.isnan(top[4]).all() and np.isfinite(top[5:8]).all() and np.isnan(top[8:]).all()
        assert np.all(top[5:8] > 10e3)  # the wheel passes over them
    back = hdf5.read(path)
    seat = back.seat_force_max().reshape(-1, 2)
    np.testing.assert_array_equal(seat[5:8], back.baseplate_pad_force_max.reshape(-1, 2)[5:8])
    np.testing.assert_array_equal(seat[:5], back.pad_force_max.reshape(-1, 2)[:5])
    np.testing.assert_array_equal(back.baseplate_pad_force_max, res.baseplate_pad_force_max)
    np.testing.assert_array_equal(back.baseplate_pad_force, res.baseplate_pad_force)
    direct = hdf5.write(run(), tmp_path / "direct.h5")
    with h5py.File(direct) as f:
        assert "baseplate_pad_force_max" not in f["summary"] and "baseplate_pad_force" not in f["histories"]
    assert hdf5.read(direct).baseplate_pad_force is None


@pytest.mark.parametrize("plates, key, words", [
    ({"mass": 12.0, "pad": pad(2e8), "sleepers": [3, 40]}, "track.baseplates.sleepers", "sleeper 40 does not exist"),
    ({"mass": 12.0, "pad": pad(2e8), "sleepers": [3, 3]}, "track.baseplates", "sleeper 3 is listed twice"),
    ({"mass": [12.0] * 5, "pad": pad(2e8)}, "track.baseplates.mass.per_sleeper", "has 5 values but there are 40"),
    ({"mass": 0.0, "pad": pad(2e8)}, "track.baseplates.mass", "must be above 0 kg"),
    ({"mass": 12.0}, "track.baseplates.pad", "missing required key 'pad'"),
])
def test_bad_baseplates_are_refused_in_words(tmp_path, plates, key, words):
    import yaml

    doc = plain_line()
    doc["track"]["baseplates"] = plates
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc))
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2, res.output
    assert "bad.yaml" in res.output and key in res.output and words in res.output, res.output


def test_profile_contact_needs_the_baseplate_pads_lateral_stiffness():
    doc = plain_line(**{"track.pads": {**pad(4e8), "lateral_stiffness": 80e6},
                        "track.trackbed.lateral": {"stiffness": 40e6}})
    doc["track"]["baseplates"] = {"mass": 12.0, "pad": pad(2e8)}
    sc = Scenario.model_validate(doc)
    with pytest.raises(Exception, match="baseplate pads' lateral stiffness"):
        build_track(sc.track, 4, checker.Checker(None), lateral=True)


def test_baseplates_keep_the_matrices_banded():
    """The baseplates' DOFs are numbered between the rails' and the sleeper's at each
    sleeper: the half-bandwidth grows by the four baseplate DOFs of a sleeper (7 -> 11 in
    the vertical model), not with the track's length; a wheel's load vector is unchanged."""
    from vtirun.linalg.banded import bandwidth

    dr, ind = track_of(), track_of(**{"track.baseplates": {"mass": 12.0, "pad": pad(2e8)}})
    assert load_vector(ind, 6.15).sum() == pytest.approx(load_vector(dr, 6.15).sum())
    assert bandwidth(dr.stiffness, np.arange(dr.ndof)) == 7
    assert bandwidth(ind.stiffness, np.arange(ind.ndof)) == 11


def test_3d_massless_baseplates_are_the_pads_in_series_over_the_crossing():
    """The 3-D model (profile contact) over configs/parametric_crossing.yaml's crossing
    transfer (the leading wheelset's): baseplates of 1e-5 kg under every seat, rail pads and baseplate pads of
    twice its pads' stiffness (vertical 140 + 140, lateral 800 + 800 kN/mm, lateral
    dampers 480 + 480 kN*s/m, the same loss factor), are its direct fixing: the wheel's
    normal and lateral forces, P1 and P2, both pads' forces and the ballast forces agree
    to 1e-6 of their largest."""
    import yaml

    doc = yaml.safe_load((ROOT / "configs" / "parametric_crossing.yaml").read_text())
    doc["vehicle"]["start"], doc["solver"]["distance"] = "13 m", "4.5 m"
    doubled = {"lateral_stiffness": "800 kN/mm", "lateral_damping": "480 kN*s/m"}
    ind = changed(doc, **{"track.pads": {**doc["track"]["pads"], "vertical_stiffness": "140 kN/mm", **doubled},
                          "track.baseplates": {"mass": 1e-5, "pad": {"vertical_stiffness": "140 kN/mm",
                                                                     "damping": doc["track"]["pads"]["damping"],
                                                                     **doubled}}})
    results = []
    for d in (ind, doc):
        sc = Scenario.model_validate(d)
        prep = prepare(sc)
        results.append(postprocess(sc, prep, solve(prep.problem), ""))
    a, b = results
    assert b.p1.size == 1  # the leading wheelset transfers to the nose
    for got, want in ((a.contact_force, b.contact_force), (a.contact["lateral_force"], b.contact["lateral_force"]),
                      (a.p1, b.p1), (a.p2, b.p2), (a.pad_force, b.pad_force), (a.baseplate_pad_force, b.pad_force),
                      (a.ballast_force, b.ballast_force)):
        assert rel(got, want) < 1e-6


def test_receptance_command_names_the_baseplate_frequency():
    """`vtirun receptance` on the shipped indirect variant adds the baseplate's bounce on
    its pads, sqrt((600 + 180) kN/mm / 12 kg) / 2 pi = 1283 Hz; the direct file has no such row."""
    out = {}
    for name in ("plain_line_60E1", "plain_line_60E1_indirect"):
        res = runner.invoke(app, ["receptance", str(ROOT / "configs" / f"{name}.yaml"), "--at", "19.5",
                                  "--fmax", "400", "--format", "csv"])
        assert res.exit_code == 0, res.output
        out[name] = res.output
    assert "baseplate" not in out["plain_line_60E1"]
    rows = csv.reader(out["plain_line_60E1_indirect"].splitlines())
    row = next(r for r in rows if r and r[0].startswith("baseplate on its pads"))
    assert float(row[1]) == pytest.approx(np.sqrt(780e6 / 12.0) / (2 * np.pi), rel=1e-5)  # 6 digits printed


def test_summary_lists_the_rail_seats_with_baseplates(tmp_path):
    """`vtirun summary` (and `vtirun report`) add a "Rail seats" table to a run with
    baseplates (the rail-pad and baseplate-pad maxima in kN, blank at a direct seat); a
    direct run keeps its tables and gives the rail pads' on request."""
    res = run(**{"track.baseplates": {"mass": 12.0, "pad": pad(200e6), "sleepers": [6]}})
    path = hdf5.write(res, tmp_path / "run.h5")
    out = runner.invoke(app, ["summary", str(path), "--all", "--format", "text"])
    assert out.exit_code == 0, out.output
    assert "Rail seats" in out.output and "baseplate_pad [kN]" in out.output
    csv_out = runner.invoke(app, ["summary", str(path), "--table", "seats", "--all", "--format", "csv"])
    rows = list(csv.reader(csv_out.output.splitlines()))
    header, body = rows[0], rows[1:]
    assert header[-2:] == ["rail_pad [kN]", "baseplate_pad [kN]"] and len(body) == 40
    assert body[12][-1] != "" and float(body[12][-1]) == pytest.approx(res.baseplate_pad_force_max[12] / 1e3, rel=1e-5)
    assert body[11][-1] == "" and float(body[11][-2]) == pytest.approx(res.pad_force_max[11] / 1e3, rel=1e-5)
    report = runner.invoke(app, ["report", str(path), "-o", str(tmp_path / "report")])
    assert report.exit_code == 0 and "Rail seats" in (tmp_path / "report" / "index.html").read_text()
    direct = hdf5.write(run(), tmp_path / "direct.h5")
    assert "Rail seats" not in runner.invoke(app, ["summary", str(direct)]).output
    seats = runner.invoke(app, ["summary", str(direct), "--table", "seats", "--format", "csv"])
    assert seats.exit_code == 0 and "baseplate" not in seats.output and "rail_pad [kN]" in seats.output
