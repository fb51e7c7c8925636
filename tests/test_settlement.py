"""Settlement from VTI runs: trends of Chapter 7, the long-term loop, tables and bad input."""

import numpy as np
import pytest
import yaml
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.build import prepare
from vtirun.cli import app
from vtirun.config.schema import Law, Scenario
from vtirun.post.settlement_table import rates
from vtirun.runner import simulate
from vtirun.settle import settle
from vtirun.settlement.rates import resolve
from vtirun.settlement.traffic import combine

runner = CliRunner()
MIDDLE = slice(2 * 14, 2 * 26)  # sleeper ends well inside the 40-sleeper track


def run(stiffness=70e6, axle=200e3, **changes):
    sc = plain_line(**{"track.trackbed.both.stiffness": stiffness, "vehicle.axle_load": axle,
                       "vehicle.start": 5.0, "solver.distance": 6.0, **changes})
    return simulate(Scenario.model_validate(sc)).summary()


def rate(summary, name):
    use = resolve([Law(name=name)])[0]
    return rates(summary, use, None)["per_1e6_passes"][summary.loaded_ends()].mean()


@pytest.fixture(scope="module")
def by_stiffness():
    return [run(k) for k in (30e6, 70e6, 150e6)]


def test_trends_with_trackbed_stiffness(by_stiffness):
    """§7.1 and Table 7.3: stiffer trackbed -> less displacement and energy, more force;
    Guérin's and the energy law's rates fall, Sato's rises (§7.3)."""
    mid = [{k: v[s.loaded_ends()] for k, v in s.envelopes.items()} for s in by_stiffness]
    disp = [e["max_displacement"].mean() for e in mid]
    energy = [e["max_ballast_energy"].mean() for e in mid]
    force = [e["max_ballast_force"].mean() for e in mid]
    assert disp[0] > disp[1] > disp[2] and energy[0] > energy[1] > energy[2] and force[0] < force[1] < force[2]
    for law, falls in (("guerin", True), ("energy_total", True), ("sato_force", False)):
        r = [rate(s, law) for s in by_stiffness]
        assert (r[0] > r[1] > r[2]) if falls else (r[0] < r[1] < r[2]), (law, r)


def test_trends_with_load(by_stiffness):
    heavy = run(70e6, 300e3)
    base = by_stiffness[1]
    for key in ("max_displacement", "max_ballast_force", "max_ballast_energy"):
        assert heavy.envelopes[key][heavy.loaded_ends()].mean() > base.envelopes[key][base.loaded_ends()].mean()
    for law in ("guerin", "energy_total", "sato_force", "energy_total_dynamic"):
        assert rate(heavy, law) > rate(base, law)


def settle_case(tmp_path, stiffness, **long_term):
    sc = plain_line(**{"track.trackbed.both.stiffness": stiffness, "vehicle.speed": 30.0, "vehicle.start": 5.0,
                       "solver.distance": 12.0})
    sc["settlement"] = {"laws": [{"name": "energy_total_dynamic"}],
                        "traffic": [{"trains_per_day": 100, "axles_per_train": 20}],
                        "long_term": {"target_days": 200, "first_block_mgt": 1.0, "max_increment": "0.3 mm",
                                      **long_term}}
    scen = Scenario.model_validate(sc)
    return settle(scen, prepare(scen), yaml.safe_dump(sc))


SOFT = {"table": {"x": [10.2, 10.8, 12.0, 12.6], "value": [70e6, 25e6, 25e6, 70e6]}}


def test_uniform_track_settles_uniformly(tmp_path):
    res = settle_case(tmp_path, 70e6)
    s = res.blocks[-1].settlement[MIDDLE]
    assert s.min() > 0 and np.ptp(s) / s.mean() < 0.02


@pytest.fixture(scope="module")
def soft_spot(tmp_path_factory):
    return settle_case(tmp_path_factory.mktemp("soft"), SOFT)


def test_soft_spot_settles_faster_and_feeds_back(soft_spot):
    s = soft_spot.blocks[-1].settlement
    x = np.repeat(soft_spot.sleeper_x, 2)
    soft = (x > 10.7) & (x < 12.1)
    assert s[soft].mean() > 1.5 * s[MIDDLE][~soft[MIDDLE]].mean()
    # the run's largest force is not over the 0.09 mm dip (it changed by 1 N in 107 kN over
    # the loop), so the dip's feedback shows in the settled profile, not in that maximum
    assert soft_spot.profiles[-1].max() > soft_spot.profiles[0].max()


def test_halving_the_block_changes_little(soft_spot, tmp_path):
    fine = settle_case(tmp_path, SOFT, first_block_mgt=0.5, max_increment="0.15 mm")
    a, b = soft_spot.blocks[-1].settlement, fine.blocks[-1].settlement
    assert len(fine.blocks) > len(soft_spot.blocks)
    assert np.max(np.abs(a - b)) / np.max(b) < 0.02


def test_tamping_resets_to_the_residual(tmp_path):
    res = settle_case(tmp_path, SOFT, tamping={"trigger": "0.05 mm", "residual": 0.25})
    tamped = [b for b in res.blocks if b.tamped]
    assert tamped and all(b.settlement.max() < 0.05e-3 for b in tamped)
    before = [res.blocks[i - 1].settlement + b.increment for i, b in enumerate(res.blocks) if b.tamped and i]
    assert all(np.allclose(b.settlement, 0.25 * s) for b, s in zip(tamped[-len(before):], before))


def test_traffic_passes_and_tonnage():
    class Item:
        def __init__(self, **kw):
            self.trains_per_day, self.axles_per_train = kw.get("t"), kw.get("a")
            self.mgt_per_year, self.axle_load = kw.get("m"), kw.get("p")
    tr = combine([Item(t=100, a=20), Item(m=36.525, p=9.80665 * 20e3)], 9.80665 * 20e3)
    # 2000 passes of 20 t a day, plus 36.525 MGT/yr = 1e5 t/day = 5000 passes of 20 t
    assert tr.passes_per_day == pytest.approx(7000)
    assert tr.passes_per_mgt == pytest.approx(1e9 / 20e3)


def write_settle_scenario(tmp_path, **settlement):
    sc = plain_line(**{"solver.distance": 4.0})
    sc["settlement"] = {"laws": [{"name": "guerin"}], "traffic": [{"trains_per_day": 10, "axles_per_train": 8}],
                        "long_term": {"target_mgt": 5, "first_block_mgt": 1}, **settlement}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(sc))
    return path


@pytest.mark.parametrize("settlement, key, message", [
    ({"laws": [{"name": "guerrin"}]}, "settlement.laws[0].name", "did you mean 'guerin'"),
    ({"laws": [{"name": "guerin", "coefficients": {"const1": -1.0}}]}, "settlement.laws[0].coefficients",
     "must be positive"),
    ({"traffic": [{"trains_per_day": 0, "axles_per_train": 8}]}, "settlement.traffic", "zero axle passes"),
    ({"long_term": {"target_mgt": 0.5, "first_block_mgt": 1}}, "settlement.long_term", "below the first block"),
], ids=["unknown law", "wrong sign", "zero passes", "target below first block"])
def test_bad_settlement_input(tmp_path, settlement, key, message):
    path = write_settle_scenario(tmp_path, **settlement)
    res = runner.invoke(app, ["settle", str(path), "-o", str(tmp_path / "out.h5")])
    assert res.exit_code == 2 and "s.yaml:" in res.output and key in res.output and message in res.output, \
        res.output
    assert not (tmp_path / "out.h5").exists()


def test_settle_and_table_cli(tmp_path):
    path = write_settle_scenario(tmp_path)
    out = tmp_path / "settle.h5"
    res = runner.invoke(app, ["settle", str(path), "-o", str(out)])
    assert res.exit_code == 0, res.output
    table = runner.invoke(app, ["table", "settlement", str(out), "--table", "rates", "--format", "csv"])
    assert table.exit_code == 0, table.output
    header = table.output.splitlines()[0]
    assert "guerin per 100 days [mm]" in header and "F_b_max/F_b_stat" in header
    rows = table.output.strip().splitlines()[1:]
    values = [r.split(",")[-2] for r in rows]
    assert len(rows) == 80 and all(float(v) >= 0 for v in values if v)
    # the ends outside the loaded span are blank, and there are some of each
    assert 0 < sum(1 for v in values if v) < 80


def test_cap_holds_for_laws_not_linear_in_passes():
    from vtirun.settlement.loop import LoopSettings, run_loop

    def vti(settlement):
        return (lambda n, dn: np.full(4, 1e-3 * ((n + dn) ** 0.17 - n ** 0.17))), {}

    blocks = run_loop(LoopSettings(target_passes=1e7, first_passes=1e5, max_increment=0.5e-3), 4, vti)
    assert all(b.increment.max() <= 0.5e-3 * (1 + 1e-9) for b in blocks)
    assert sum(b.d_passes for b in blocks) == pytest.approx(1e7)


def test_settled_track_follows_its_supports():
    """Uniform settlement: the rail drops by it and the spring forces do not change;
    one settled sleeper: its spring is partly unloaded, the rail dips over it."""
    from vtirun.linalg import banded
    from vtirun.settle import settled_state

    tr = prepare(Scenario.model_validate(plain_line())).problem.track
    fac = banded.factorize(tr.stiffness)
    n_e = 2 * tr.sleeper_x.size
    prof, d_force = settled_state(tr, fac, np.full(n_e, 1e-3))
    assert prof[:, 40:120] == pytest.approx(1e-3, rel=1e-6)
    assert np.abs(d_force[MIDDLE]).max() < 1e-6 * 70e6 * 1e-3
    one = np.zeros(n_e)
    one[40:42] = 1e-3  # sleeper 20, both ends
    prof, d_force = settled_state(tr, fac, one)
    node = tr.sleeper_node[20]
    assert 0 < prof[0, node] < 1e-3 and prof[0, node] == prof[:, :].max()
    assert np.all(d_force[40:42] < 0) and np.all(d_force[38:40] > 0)


def test_a_law_without_passes_cannot_drive_the_loop(tmp_path):
    path = write_settle_scenario(tmp_path, laws=[{"name": "sato_growth", "coefficients": {
        "a": 1.0, "tonnage_rate": 1.0, "speed": 20.0}}])
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and "cannot drive the long-term loop" in res.output


def test_settlement_table_skips_laws_it_cannot_evaluate(tmp_path):
    from conftest import ROOT
    out = tmp_path / "c7.h5"
    text = (ROOT / "configs" / "ch7_stationary_load.yaml").read_text().replace("duration: 0.5 s", "duration: 0.05 s")
    (tmp_path / "c7.yaml").write_text(text)
    assert runner.invoke(app, ["simulate", str(tmp_path / "c7.yaml"), "-o", str(out), "-q"]).exit_code == 0
    res = runner.invoke(app, ["table", "settlement", str(out)])
    assert res.exit_code == 0 and "not evaluated: frohling" in res.output and "guerin per 1e6" in res.output


def test_settlement_refused_when_the_run_passes_no_sleeper_fully(tmp_path):
    path = write_settle_scenario(tmp_path)
    sc = yaml.safe_load(path.read_text())
    sc["solver"]["distance"] = 2.0
    path.write_text(yaml.safe_dump(sc))
    res = runner.invoke(app, ["settle", str(path), "-o", str(tmp_path / "settle.h5")])
    assert res.exit_code == 2 and "solver.distance" in res.output and "passes no sleeper fully" in res.output
    assert not (tmp_path / "settle.h5").exists()


def test_settle_warns_where_the_settled_track_unloads_a_force_ratio_law():
    """A settled track that takes an end's static ballast force toward 0 makes a law
    dividing by it (F_max / F_stat)^5 extrapolate without bound: warned, once per end,
    naming the sleeper and side; a law without the force ratio is not warned."""
    import warnings as w

    from vtirun.settle import _warn_unloaded
    from vtirun.settlement import rates
    from vtirun.settlement.laws import ValidityWarning

    class Spec:
        def __init__(self, name):
            self.name, self.coefficients, self.power_product = name, {}, None

    ratio_law = rates.resolve([Spec("energy_total_dynamic")])[0]
    plain_law = rates.resolve([Spec("guerin")])[0]
    x = np.array([0.0, 0.6, 1.2])
    keep = np.ones((3, 2), bool)
    fresh_static = np.full((3, 2), 20e3)
    settled = fresh_static.copy()
    settled[1, 1] = 3e3                             # 15 % left at sleeper 1, second column
    warned: set[int] = set()
    with w.catch_warnings(record=True) as caught:
        w.simplefilter("always")
        _warn_unloaded(ratio_law, x, keep, fresh_static, fresh_static, warned, ("cess", "6ft"))
        _warn_unloaded(ratio_law, x, keep, settled, fresh_static, warned, ("cess", "6ft"))
        _warn_unloaded(ratio_law, x, keep, settled, fresh_static, warned, ("cess", "6ft"))   # said once
        _warn_unloaded(plain_law, x, keep, settled, fresh_static, set(), ("cess", "6ft"))
    said = [str(c.message) for c in caught if issubclass(c.category, ValidityWarning)]
    assert len(said) == 1, said
    assert "sleeper 1 (6ft end, x = 0.60 m) 15%" in said[0]


def test_static_force_fresh_keeps_the_force_ratio_of_the_as_built_track(tmp_path):
    """settlement.long_term.static_force: fresh divides by the fresh track's static
    ballast force in every block: on a soft spot whose neighbours take load, the
    blocks then settle the soft ends less than with the settled track's own force
    (its falling F_stat raises (F_max / F_stat)^5 there), and the first block, on the
    fresh track, is the same either way."""
    a = settle_case(tmp_path, SOFT)
    b = settle_case(tmp_path, SOFT, static_force="fresh")
    np.testing.assert_allclose(b.blocks[0].settlement, a.blocks[0].settlement, rtol=1e-12)
    x = np.repeat(a.sleeper_x, 2)
    soft = (x > 10.7) & (x < 12.1)
    assert b.blocks[-1].settlement[soft].max() < a.blocks[-1].settlement[soft].max()
