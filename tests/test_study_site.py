"""Issue 13 items 1-2: the thesis's study site against its measurements (Table 6.7,
geophones) and its model's results (Table 8.1); the USP layer; the measured
calibration example. The thesis's figures are typed in here from its text; where
../shared holds the thesis, the shipped measurement file is checked against it."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from vtirun.build import prepare
from vtirun.calibrate import trackbed as tb
from vtirun.calibrate.run import calibrated_yaml, trackbed_model
from vtirun.config import load
from vtirun.io.measured import read_per_end
from vtirun.post.sleeper_points import across, spring_offsets
from vtirun.runner import run

ROOT = Path(__file__).resolve().parents[1]
CFG = ROOT / "configs"
THESIS = ROOT.parent / "shared" / "seed" / "000_457d34ffc0d55baf.txt"
SLEEPERS = np.arange(21, 27)                                      # thesis bearers 2-7
T67_CESS = np.array([1.232, 1.287, 1.756, 2.128, 1.210, 1.819])   # Table 6.7, measured [mm]
T68_CESS = np.array([23.1, 21.1, 18.2, 20.4, 44.8, 9.8])          # Table 6.8 [kN/mm]
T81_P1, T81_P2 = 147.6e3, 101.8e3                                 # Table 8.1, variable stiffness [N]
T81_6FT_CHANGE = np.array([17.4, 47.5, -10.6, 26.2])              # Table 8.1: variable vs constant, b4-7 [%]
T81_6FT = np.array([1.62, 1.46, 0.76, 0.77])                      # Table 8.1: 6ft, variable stiffness, b4-7 [mm]
LONG = np.arange(19, 28)                                          # the long bearers (thesis bearers 0-8)


def _scenario(name: str, edit=None):
    d = yaml.safe_load((CFG / name).read_text())
    d.pop("settlement", None)
    d["vehicle"]["start"], d["solver"]["distance"] = "9 m", "15 m"  # the wheels start 5.9 m before bearer 2
    if edit:
        edit(d)
    return load.loads(yaml.safe_dump(d, sort_keys=False), str(CFG / name))


def _run(name: str, edit=None):
    sc, src = _scenario(name, edit)
    prep = prepare(sc, src)
    return run(sc, prep, ""), prep


def _peak_at(r, prep, y: float) -> np.ndarray:
    """Peak downward displacement [m] of sleepers 21-26 at lateral y (right +) after the lead-in."""
    s = prep.problem.track.supports
    offset = spring_offsets(s.y, s.end, r.sleeper_x.size)
    z = across(r.end_z.reshape(r.end_z.shape[0], -1, 2), offset, y)[:, SLEEPERS]
    return z[r.time_hist >= r.lead_in_time].max(axis=0)


@pytest.fixture(scope="module")
def thesis_run():
    return _run("study_site_thesis.yaml")


def test_usp_is_a_spring_in_series_and_the_damping_is_of_the_total():
    """k = k_b k_u / (k_b + k_u); a loss factor applies to that total (Table 6.9)."""
    def usp(d):
        d["track"]["trackbed"]["usp"] = "53.5 kN/mm"
    sc, src = _scenario("study_site_calibration.yaml", usp)
    tr = prepare(sc, src).problem.track
    k_total = 22.9e6 * 53.5e6 / (22.9e6 + 53.5e6)
    np.testing.assert_allclose(tr.bed_k, k_total, rtol=1e-12)
    np.testing.assert_allclose(tr.bed_c, 1.0 * k_total / (2 * np.pi * 60.0), rtol=1e-12)


def test_the_measured_file_is_table_6_7():
    """The shipped measurement is Table 6.7's dz of bearers 2-7, in mm, at the cess ends."""
    rows = read_per_end(CFG / "study_site_table_6_7.csv", "displacement", 1e-3, 45, allow_zero=False)
    assert list(rows.sleeper) == list(SLEEPERS) and set(rows.side) == {0}
    np.testing.assert_allclose(rows.value * 1e3, T67_CESS, rtol=1e-12)
    if not THESIS.exists():
        pytest.skip(f"the thesis's text is not here ({THESIS}): checked against the figures typed in above")
    text = THESIS.read_text()
    table = text[text.index("Bearer\tΔz [m]"):text.index("Table 6.7:")]
    dz = {int(m[1]): float(m[2]) for m in re.finditer(r"^(\d)\t([\d.]+)\t", table, re.M)}
    np.testing.assert_allclose([dz[b] for b in range(2, 8)], T67_CESS, rtol=0)


def test_cess_displacement_at_the_bearer_end_within_10pct_of_the_geophones(thesis_run):
    """Table 6.8's trackbed, read where the geophones are (near the cess end; the
    thesis's model is within 1-10%, Table 6.8 ΔDispl)."""
    r, prep = thesis_run
    cess = _peak_at(r, prep, -2.75 / 2) * 1e3  # the cess is the left rail here
    np.testing.assert_array_less(np.abs(cess / T67_CESS - 1), 0.10)


def test_p1_p2_within_15pct_of_table_8_1(thesis_run):
    r, _ = thesis_run
    assert abs(np.nanmax(r.p1) / T81_P1 - 1) < 0.15
    assert abs(np.nanmax(r.p2) / T81_P2 - 1) < 0.15


def test_variable_trackbed_changes_the_6ft_displacement_with_table_8_1s_signs(thesis_run):
    """Table 8.1: variable (Table 6.8) against constant trackbed, 6ft end of bearers 4-7."""
    def constant(d):
        for side in ("cess", "six_foot"):
            d["track"]["trackbed"][side]["stiffness"] = "22.9 kN/mm"
    r, _ = thesis_run
    rc, _ = _run("study_site_thesis.yaml", constant)
    six = r.envelopes["max_displacement"].reshape(-1, 2)[SLEEPERS[2:], 1]
    six_c = rc.envelopes["max_displacement"].reshape(-1, 2)[SLEEPERS[2:], 1]
    assert np.array_equal(np.sign(six / six_c - 1), np.sign(T81_6FT_CHANGE))


def test_calibrating_the_cess_from_the_uniform_start_against_table_6_7():
    """§6.3.1's method from the uniform 22.9 kN/mm start ends below 7%; the calibrated
    cess stiffness has Table 6.8's pattern: softest at bearer 7, stiffest at 6, and
    within a factor 2 of it at every bearer."""
    sc, src = _scenario("study_site_thesis_calibration.yaml")
    model = trackbed_model(sc, src)
    rows = read_per_end(CFG / "study_site_table_6_7.csv", "displacement", 1e-3, model.x.size // 2, allow_zero=False)
    idx = model.end_index(rows.sleeper, rows.side)
    res = tb.thesis_method(model.simulate, idx, rows.value, model.k0, model.x)
    assert res.objective < 0.07
    k = res.stiffness[idx] / 1e6
    assert np.argmin(k) == np.argmin(T68_CESS) and np.argmax(k) == np.argmax(T68_CESS)
    np.testing.assert_array_less(np.abs(np.log(k / T68_CESS)), np.log(2))


def test_calibration_keeps_the_usp_voids_and_lateral_trackbed():
    """The unknowns are the ballast's stiffness under the USP; what else the trackbed
    holds (USP, voids, tensionless, lateral springs) stays in the simulations and in the
    calibrated file (it used to be dropped: a silent change of the model)."""
    def extra(d):
        d["track"]["trackbed"]["voids"] = [{"sleeper": 22, "side": "cess", "gap": "0.5 mm"}]
        d["track"]["trackbed"]["tensionless"] = True
    sc, src = _scenario("study_site_thesis_calibration.yaml", extra)
    model = trackbed_model(sc, src)
    np.testing.assert_allclose(model.k0, 22.9e6)  # the ballast, not the 16.0 kN/mm total
    again = model.with_stiffness(model.k0)
    assert again.track.trackbed.model_dump(exclude={"both", "cess", "six_foot"}) == \
        sc.track.trackbed.model_dump(exclude={"both", "cess", "six_foot"})
    a, b = prepare(sc, src).problem.track, prepare(again, src).problem.track
    np.testing.assert_allclose(b.bed_k, a.bed_k, rtol=1e-12)
    np.testing.assert_array_equal(b.supports.gap, a.supports.gap)
    assert a.supports.gap.max() == 0.5e-3
    text = calibrated_yaml(src.data, model, model.k0 * 1.1, "test")
    tb_out = yaml.safe_load(text)["track"]["trackbed"]
    assert tb_out["usp"] == "53.5 kN/mm" and tb_out["voids"][0]["sleeper"] == 22 and tb_out["tensionless"] is True


def test_table_8_1s_6ft_needs_the_6ft_end_carried_vertically(thesis_run):
    """Table 8.1's 6ft peaks at bearers 5-7 (1.46 0.76 0.77 mm) lie below the measured cess
    (2.13 1.21 1.82 mm) although Table 6.8 makes the 6ft the softer end at bearer 5 (6.4
    against 20.4 kN/mm): the thesis's Chapter 8 model carries the long bearers' 6ft end
    vertically. The shipped rigid bearers with the adjacent roll only (A3, which meets the
    cess) put the 6ft rail seat 39-80% above Table 8.1 there; §6.5's semi-flexible bearers
    ("variable 1") with the adjacent track's vertical and roll stiffness, read at the 6ft
    rail seat (node 4, Fig. 6.23), within 20%. Bearer 4 stays 16-24% low in every such
    reading, the open part of the item (notes/issue-13-sixft.md)."""
    r, prep = thesis_run
    rigid = _peak_at(r, prep, 0.75)[2:] * 1e3

    k = prep.problem.track.bed_k  # (n, 2) the ends' totals, USP in series
    def semi(d):
        sl = d["track"]["sleepers"]
        sl["model"], sl["pattern"] = "semi-flexible", "variable 1"
        v = np.where(np.isin(np.arange(k.shape[0]), LONG), k.sum(axis=1), 0.0)
        sl["adjacent_track"]["vertical_stiffness"] = [float(x) for x in v]
    rs, _ = _run("study_site_thesis.yaml", semi)
    bb = rs.bearers
    seat = np.array([bb["max_deflection"][(bb["node_sleeper"] == s_) & np.isclose(bb["node_y"], 0.75)][0]
                     for s_ in SLEEPERS[2:]]) * 1e3
    assert np.all(rigid[1:] / T81_6FT[1:] > 1.3)
    np.testing.assert_array_less(np.abs(seat[1:] / T81_6FT[1:] - 1), 0.20)
