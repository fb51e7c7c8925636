"""Prescribed loads (thesis Chapter 7): quasi-static limit and the frequency trends of Table 7.3."""

import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import ROOT

from vtirun.build import prepare
from vtirun.config import load
from vtirun.model.receptance import load_vector
from vtirun.post.solution import postprocess
from vtirun.solver.coupled import solve


def stationary(frequency, amplitude=100e3):
    sc, source = load.load(ROOT / "configs" / "ch7_stationary_load.yaml")
    sc = sc.model_copy(update={
        "load": sc.load.model_copy(update={"frequency": frequency, "amplitude": amplitude}),
        "solver": sc.solver.model_copy(update={"duration": 1.25 / frequency})})
    prep = prepare(sc, source)
    return prep, postprocess(sc, prep, solve(prep.problem), "")


def test_slow_load_gives_the_static_deflection():
    """At 0.5 Hz the peak sleeper displacement is the static one under the peak load."""
    prep, r = stationary(0.5)
    tr = prep.problem.track
    u = spla.spsolve(sp.csc_matrix(tr.stiffness), 100e3 * load_vector(tr, prep.problem.start_x))
    idx, coef = tr.sleeper_end_map()
    ends = (u[idx] * coef).sum(axis=1)
    loaded = ends > 0.2 * ends.max()  # away from the ends the load also lifts on its negative half
    assert loaded.sum() >= 4
    assert r.envelopes["max_displacement"][loaded] == pytest.approx(ends[loaded], rel=2e-3)


@pytest.fixture(scope="module")
def by_frequency():
    return [stationary(f)[1].envelopes for f in (1.0, 5.0, 15.0)]


def test_frequency_trends_of_table_7_3(by_frequency):
    """Load frequency: displacement and force barely change; velocity, acceleration
    and ballast power grow (quasi-static range, 1-15 Hz)."""
    mid = slice(18, 22)
    at = lambda key: [e[key][mid].max() for e in by_frequency]  # noqa: E731
    for key in ("max_displacement", "max_ballast_force", "max_ballast_energy"):
        v = at(key)
        assert max(v) / min(v) < 1.05, (key, v)
    for key, factor in (("max_velocity", 10), ("max_acceleration", 100), ("max_ballast_power", 10)):
        v = at(key)
        assert v[0] < v[1] < v[2] and v[2] > factor * v[0], (key, v)
