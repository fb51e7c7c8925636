"""Every shipped scenario validates and runs (shortened), with the thesis's parameters."""

from pathlib import Path

import numpy as np
import pytest

from vtirun.build import prepare
from vtirun.config import load
from vtirun.post.solution import postprocess
from vtirun.solver.coupled import solve

CONFIG_DIR = Path(__file__).resolve().parents[1] / "configs"
CONFIGS = sorted(p for p in CONFIG_DIR.glob("*.yaml") if not p.stem.endswith("_sweep")
                 and not p.stem.startswith(("bearer_", "optimise_")))
SWEEPS = sorted(CONFIG_DIR.glob("*_sweep.yaml"))


def shortened(path, distance):
    sc, source = load.load(path)
    length = {"distance": distance} if sc.solver.distance is not None else {"duration": 0.05}
    sc = sc.model_copy(update={"solver": sc.solver.model_copy(update=length)})
    return sc, source


SHARED = CONFIG_DIR.parents[1] / "shared"


@pytest.mark.parametrize("path", CONFIGS, ids=[p.stem for p in CONFIGS])
def test_shipped_scenario_runs(path):
    if "shared/data" in path.read_text() and not (SHARED / "data").is_dir():
        pytest.skip(f"{path.name} needs the reference data at {SHARED / 'data'} (a fresh clone has no ../shared)")
    sc, source = shortened(path, 1.0)
    prep = prepare(sc, source)
    result = postprocess(sc, prep, solve(prep.problem), path.read_text())
    assert np.all(np.isfinite(result.contact_force))
    if sc.vehicle is not None:
        # the run starts in equilibrium: the first 5 ms fluctuate no more than the rest of
        # the run, where the sleeper passing sets the level (a drop would exceed it)
        dev = np.abs(result.contact_force / result.static_wheel_load - 1).max(axis=1)
        early = result.time < 5e-3  # by time: a multi-rate run's steps vary
        assert dev[early].max() <= 1.1 * dev[~early].max() + 0.005
    assert 1e-4 < result.envelopes["max_displacement"].max() < 5e-3  # sleepers move 0.1-5 mm


def test_study_site_trackbed_is_table_6_8():
    """Bearers 2-7 of the monitored zone are sleepers 22-27 of the scenario."""
    path = next(p for p in CONFIGS if p.stem == "study_site_crossing")
    sc, source = load.load(path)
    tr = prepare(sc, source).problem.track
    cess = [23.1, 21.1, 18.2, 20.4, 44.8, 9.8]
    six_ft = [28.1, 28.1, 13.8, 6.4, 26.6, 16.6]
    assert np.allclose(tr.bed_k[21:27, 0], np.array(cess) * 1e6)     # left rail = cess
    assert np.allclose(tr.bed_k[21:27, 1], np.array(six_ft) * 1e6)   # right rail = 6ft
    assert np.allclose(np.diff(tr.sleeper_x), 0.71)


def test_study_site_vehicle_is_table_6_9():
    path = next(p for p in CONFIGS if p.stem == "study_site_crossing")
    sc, source = load.load(path)
    vm = prepare(sc, source).problem.vehicle
    # half of the 34.3 t car body and of the bogie over each of the two axles, plus 1850 kg unsprung
    expected = (34300 / 4 + 2469 / 2 + 1850) * 9.80665
    assert np.allclose(vm.axle_loads, expected, rtol=1e-9)
    assert abs(expected / 110e3 - 1) < 0.05


def test_crossing_impact_is_on_the_crossing_rail():
    path = next(p for p in CONFIGS if p.stem == "study_site_crossing")
    sc, source = shortened(path, 12.0)
    prep = prepare(sc, source)
    r = postprocess(sc, prep, solve(prep.problem), "")
    right = r.wheel_rail == 1
    assert r.contact_force[:, right].max() > 1.5 * r.contact_force[:, ~right].max()
    assert np.all(r.p1 > r.p2) and np.all(r.p2 > r.static_wheel_load[r.impact_wheel])


@pytest.mark.parametrize("path", SWEEPS, ids=[p.stem for p in SWEEPS])
def test_shipped_sweeps_expand(path):
    from vtirun.sweep.execute import cases_of, load_sweep

    ls = load_sweep(path)
    cases = cases_of(ls)
    assert len(cases) == len({c.id for c in cases}) >= 2
