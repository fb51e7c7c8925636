"""A traffic mix: traffic items with vehicles of their own, one VTI run per vehicle type,
settlement combined by the law's rule (passes add for laws linear in N, equivalent
passes otherwise), in tables and in the long-term loop."""

import numpy as np
import pytest
import yaml
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.cli import app
from vtirun.config.schema import Law
from vtirun.io import hdf5
from vtirun.post.settlement_table import laws_and_traffic, rates
from vtirun.settlement.laws import LawInfo
from vtirun.settlement.mix import combined_settlement
from vtirun.settlement.rates import LawUse, resolve

runner = CliRunner()

#: the second vehicle type: a heavier single wheelset (a locomotive axle)
LOCO = {"speed": 20.0, "start": 6.0, "axle_load": 260e3, "wheelsets": [{"x": 0.0, "mass": 1700.0}]}


def _mix(tmp_path, traffic, name="mix.yaml"):
    sc = plain_line(**{"solver.time_step": 4e-5, "settlement": {"laws": [{"name": "guerin"}, {"name": "frohling"}],
                                                                 "traffic": traffic}})
    path = tmp_path / name
    path.write_text(yaml.safe_dump(sc))
    return path


def _simulate(path, *extra):
    out = path.with_suffix(".h5")
    res = runner.invoke(app, ["simulate", str(path), "-o", str(out), "-q", *extra])
    assert res.exit_code == 0, res.output
    return out


def _rates(out, law):
    s = hdf5.read_run_summary(out)
    uses, tr = laws_and_traffic(hdf5.scenario_text(out), str(out), s, [law], None, hdf5.read_traffic(out))
    return rates(s, uses[0], tr)


def test_linear_law_mix_equals_sum_of_single_vehicle_runs(tmp_path):
    """Acceptance: for Guérin's law (linear in N) the mix's settlement per 100 days and per
    MGT is the sum of the single-vehicle runs' with their own traffic, to 1e-9."""
    coach = {"trains_per_day": 50, "axles_per_train": 36}
    loco = {"trains_per_day": 50, "axles_per_train": 4, "vehicle": LOCO, "name": "loco"}
    mix = _rates(_simulate(_mix(tmp_path, [coach, loco])), "guerin")
    alone_coach = _rates(_simulate(_mix(tmp_path, [coach], "coach.yaml")), "guerin")
    loco_sc = plain_line(**{"solver.time_step": 4e-5, "vehicle": LOCO,
                            "settlement": {"laws": [{"name": "guerin"}],
                                           "traffic": [{"trains_per_day": 50, "axles_per_train": 4}]}})
    (tmp_path / "loco.yaml").write_text(yaml.safe_dump(loco_sc))
    alone_loco = _rates(_simulate(tmp_path / "loco.yaml"), "guerin")
    ok = np.isfinite(mix["per_100_days"])
    assert ok.sum() >= 12
    s100 = alone_coach["per_100_days"] + alone_loco["per_100_days"]
    np.testing.assert_allclose(mix["per_100_days"][ok], s100[ok], rtol=1e-9, atol=0)
    # one MGT of the mix: each type carries its share of the mix's passes in that tonnage
    assert np.all(mix["per_mgt"][ok] > 0) and np.all(mix["per_mgt"][ok] < s100[ok])
    # the heavier axle settles more per pass: the mix is not the coach alone
    assert np.all(mix["per_100_days"][ok] > 1.01 * alone_coach["per_100_days"][ok])


def _power_law(b: float) -> LawUse:
    """S = displacement [m] * N**b: non-linear in N, with a vehicle-dependent factor."""
    info = LawInfo("test_power", lambda displacement, passes, b: np.abs(displacement) * passes**b,
                   ("displacement", "passes"), defaults={"b": b}, linear_in_passes=False)
    return LawUse(info, "test_power", {})


def test_equivalent_passes_of_a_power_law_in_closed_form():
    """For S = f N**b the rule gives (sum f_i**(1/b) N_i)**b, whichever type is the reference."""
    f = [np.array([1e-3, 2e-3, 5e-4]), np.array([3e-3, 1e-3, 5e-4])]
    ends = [{"max_displacement": v, "max_ballast_force": v} for v in f]
    for b, passes in ((0.3, [1e6, 2e5]), (0.3, [2e5, 1e6]), (2.0, [10.0, 400.0])):
        got = combined_settlement(_power_law(b), ends, [1e5, 1e5], passes)
        want = sum(fi ** (1 / b) * n for fi, n in zip(f, passes)) ** b
        np.testing.assert_allclose(got, want, rtol=1e-9)


def test_a_law_of_passes_alone_adds_the_passes_and_linear_laws_add_settlement():
    ends = [{"max_displacement": np.array([1e-3, 2e-3]), "max_ballast_force": np.array([4e4, 5e4])},
            {"max_displacement": np.array([3e-3, 1e-3]), "max_ballast_force": np.array([6e4, 2e4])}]
    cedex = resolve([Law(name="cedex")])[0]
    np.testing.assert_allclose(combined_settlement(cedex, ends, [1e5, 2e5], [3e5, 7e5]),
                               combined_settlement(cedex, ends[:1], [1e5], [1e6]), rtol=1e-9)
    guerin = resolve([Law(name="guerin")])[0]
    np.testing.assert_allclose(combined_settlement(guerin, ends, [1e5, 2e5], [3e5, 7e5]),
                               combined_settlement(guerin, ends[:1], [1e5], [3e5])
                               + combined_settlement(guerin, ends[1:], [2e5], [7e5]), rtol=1e-12)


def test_a_growth_rate_law_cannot_combine_passes():
    use = resolve([Law(name="sato_growth", coefficients={"a": 1.0, "tonnage_rate": 1.0, "speed": 1.0})])[0]
    ends = {"max_ballast_force": np.ones(2), "max_acceleration": np.ones(2), "trackbed_stiffness": np.ones(2)}
    with pytest.raises(ValueError, match="cannot be combined"):
        combined_settlement(use, [ends, ends], [1.0, 1.0], [1.0, 2.0])


def test_vehicle_from_a_file_and_a_bad_one(tmp_path):
    """A vehicle file: a scenario's `vehicle:` block; a bad one names file, key and line (exit 2)."""
    (tmp_path / "loco_scenario.yaml").write_text(yaml.safe_dump(plain_line(vehicle=LOCO)))
    path = _mix(tmp_path, [{"trains_per_day": 50, "axles_per_train": 36},
                           {"trains_per_day": 50, "axles_per_train": 4, "vehicle": "loco_scenario.yaml"}])
    r = _rates(_simulate(path), "guerin")
    assert np.isfinite(r["per_100_days"]).sum() >= 12
    (tmp_path / "bad.yaml").write_text("speed: 20 m/s\nstart: 6 m\naxle_load: 20 t\nwheelsets: [{x: 0, mass: -1}]\n")
    bad = _mix(tmp_path, [{"trains_per_day": 5, "axles_per_train": 4, "vehicle": "bad.yaml"}], "bad_mix.yaml")
    res = runner.invoke(app, ["simulate", str(bad), "-o", str(tmp_path / "b.h5"), "-q"])
    assert res.exit_code == 2
    assert "bad.yaml:4: wheelsets[0].mass" in res.output
    gone = _mix(tmp_path, [{"trains_per_day": 5, "axles_per_train": 4, "vehicle": "nope.yaml"}], "gone.yaml")
    res = runner.invoke(app, ["simulate", str(gone), "-o", str(tmp_path / "g.h5"), "-q"])
    assert res.exit_code == 2 and "settlement.traffic[0].vehicle" in res.output and "does not exist" in res.output


def test_long_term_loop_with_a_mix(tmp_path):
    """`vtirun settle` runs every vehicle type each block; for a law linear in N its first
    block's increment is the sum of the types' (the mix's passes split by their shares)."""
    loco = {"trains_per_day": 50, "axles_per_train": 4, "vehicle": LOCO}
    sc = plain_line(**{"solver.time_step": 4e-5, "settlement": {
        "laws": [{"name": "guerin"}], "traffic": [{"trains_per_day": 50, "axles_per_train": 36}, loco],
        "long_term": {"target_days": 100, "first_block_mgt": 1, "max_increment": 1.0}}})
    path = tmp_path / "settle.yaml"
    path.write_text(yaml.safe_dump(sc))
    out = tmp_path / "settle.h5"
    res = runner.invoke(app, ["settle", str(path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    got = hdf5.datasets(out, ["blocks"])["blocks/settlement"][0].ravel()
    fresh = _rates(_simulate(_mix(tmp_path, sc["settlement"]["traffic"], "fresh.yaml")), "guerin")
    ok = np.isfinite(fresh["per_mgt"])
    np.testing.assert_allclose(got[ok], fresh["per_mgt"][ok], rtol=1e-9)
    # the other type on a worker while the modelled one runs here: the same blocks
    res = runner.invoke(app, ["settle", str(path), "-o", str(tmp_path / "settle2.h5"), "-j", "2"])
    assert res.exit_code == 0, res.output
    np.testing.assert_array_equal(hdf5.datasets(tmp_path / "settle2.h5", ["blocks"])["blocks/settlement"],
                                  hdf5.datasets(out, ["blocks"])["blocks/settlement"])
    # the last block's rates on the settled track combine the last runs of both types
    res = runner.invoke(app, ["table", "settlement", str(out), "--table", "rates"])
    assert res.exit_code == 0, res.output
    assert "of modelled 1800, vehicle 1 200" in res.output.replace("\n", " ")


def test_sweep_with_a_mix_each_case_its_own_vehicle_runs(tmp_path):
    """A sweep (random trackbed fields) over a traffic mix: each case runs its vehicle types
    and the study's settlement per case equals `vtirun simulate` of that case's scenario."""
    from vtirun.cli.common import laws_and_traffic as cli_laws
    from vtirun.cli.common import study_traffic
    from vtirun.io import study

    coach = {"trains_per_day": 50, "axles_per_train": 36}
    loco = {"trains_per_day": 50, "axles_per_train": 4, "vehicle": LOCO, "name": "loco"}
    base = _mix(tmp_path, [coach, loco], "base.yaml")
    sweep = {"name": "mix field", "base": "base.yaml", "axes": [{"path": "track.trackbed", "random_field": {
        "samples": 2, "cov": 0.3, "correlation_length": "2 m", "seed": 4}}]}
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(sweep))
    out = tmp_path / "study.h5"
    res = runner.invoke(app, ["sweep", str(tmp_path / "sweep.yaml"), "-o", str(out)])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["table", "settlement", "--percentiles", "5", "50", "95", str(out), "--law", "guerin"])
    assert res.exit_code == 0, res.output
    _, summaries = study.read_all(out)
    first = next(iter(summaries))
    uses, tr = cli_laws(out, summaries[first], ["guerin"], first)
    per_case = study_traffic(out, summaries, tr)
    for i, s in summaries.items():
        (tmp_path / f"{i}.yaml").write_text(hdf5.scenario_text(out, i))
        alone = _rates(_simulate(tmp_path / f"{i}.yaml"), "guerin")["per_100_days"]
        got = rates(s, uses[0], per_case[i])["per_100_days"]
        ok = np.isfinite(got)
        assert ok.sum() >= 12
        np.testing.assert_allclose(got[ok], alone[ok], rtol=1e-9)
    assert base.exists()


def test_a_vehicle_type_that_leaves_the_track_names_its_item(tmp_path):
    far = {**LOCO, "start": 30.0}
    path = _mix(tmp_path, [{"trains_per_day": 50, "axles_per_train": 36},
                           {"trains_per_day": 5, "axles_per_train": 4, "vehicle": far, "name": "far"}])
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2
    assert "with the vehicle of settlement.traffic[1] ('far')" in res.output and "last sleeper" in res.output
