"""Issue 15 item 2, multi-rate time stepping: a coarse step away from the excitations.

The reference is the fine-step run of the same scenario (solver.coarse_time_step:
none): P1, P2 and the sleeper-end envelopes of the default (auto) run are within 1 %
of it on every shipped scenario that runs a time simulation."""

from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import plain_line
from pydantic import ValidationError

from vtirun.build import multirate as build_mr
from vtirun.build import prepare
from vtirun.config import load
from vtirun.config.schema import FineZone, Scenario, Solver
from vtirun.errors import ScenarioError
from vtirun.io import hdf5
from vtirun.post.impact import lowpass, lowpass_at
from vtirun.runner import run
from vtirun.solver import multirate

CONFIG_DIR = Path(__file__).resolve().parents[1] / "configs"
SHARED = CONFIG_DIR.parents[1] / "shared"
#: the scenario files of single runs (the sweeps vary these; bearer_* is a static study)
CONFIGS = sorted(p for p in CONFIG_DIR.glob("*.yaml")
                 if not p.stem.endswith("_sweep") and not p.stem.startswith(("bearer_", "optimise_")))
#: the profile-contact runs on the measured crossing slices build their tables in ~30 s
#: a pair from a cold cache: slow (parametric_crossing, 19 s cold, keeps 3-D in the default run)
SLOW = {"uk_crossing_facing", "uk_crossing_trailing", "uk_crossing_thesis", "table_5_3_crossing", "table_5_4_crossing"}
ENVELOPES = ("max_displacement", "max_ballast_force")


def _run(path: Path, coarse, **solver):
    sc, source = load.load(path)
    sc = sc.model_copy(update={"solver": sc.solver.model_copy(update={"coarse_time_step": coarse, **solver})})
    prep = prepare(sc, source)
    return prep, run(sc, prep, "")


def _params(paths):
    return [pytest.param(p, id=p.stem, marks=[pytest.mark.slow] if p.stem in SLOW else []) for p in paths]


@pytest.mark.parametrize("path", _params(CONFIGS))
def test_multirate_within_one_percent_of_the_fine_step(path):
    if "shared/data" in path.read_text() and not (SHARED / "data" / "uk_crossing").is_dir():
        pytest.skip(f"{path.name} needs the reference data at {SHARED / 'data'}")
    _, fine = _run(path, "none")
    prep, auto = _run(path, "auto")
    assert np.all(np.isfinite(auto.contact_force))
    np.testing.assert_allclose(auto.p1, fine.p1, rtol=0.01)
    np.testing.assert_allclose(auto.p2, fine.p2, rtol=0.01)
    ends = fine.loaded_ends()
    for name in ENVELOPES:
        a, b = auto.envelopes[name], fine.envelopes[name]
        assert np.all(np.abs(a[ends] - b[ends]) <= 0.01 * np.abs(b[ends])), name
        assert np.max(np.abs(a - b)) <= 0.01 * np.max(np.abs(b)), name
    if prep.problem.multirate is not None and multirate.has_coarse(prep.problem):
        assert auto.time.size < fine.time.size  # it did take coarse steps
        # the times are the fine run's where the multi-rate run has them
        assert np.all(np.isin(np.rint(auto.time / 2e-5), np.rint(fine.time / 2e-5)))


def test_segments_are_aligned_and_fine_over_the_zones():
    dt, align, m = 1e-3, 10, 5
    segs = multirate.segments(95, m, np.array([[0.031, 0.042]]), dt, align)
    assert segs == [(0, 30, 5), (30, 50, 1), (50, 90, 5), (90, 95, 1)]  # the partial last block fine
    assert multirate.segments(100, m, np.zeros((0, 2)), dt, align) == [(0, 100, 5)]
    assert multirate.segments(100, m, np.array([[-1.0, 2.0]]), dt, align) == [(0, 100, 1)]
    assert multirate.alignment(8, 10) == 40


def test_fine_zones_per_wheel_with_margins():
    t = build_mr.fine_times(np.array([[10.0, 11.0]]), np.array([0.0, -2.0]), 10.0, (0.1, 0.2))
    np.testing.assert_allclose(t, [[0.9, 1.3], [1.1, 1.5]])


def test_rough_zones_find_a_short_bump_not_a_long_wave():
    x = np.linspace(0.0, 50.0, 5001)
    long_wave = 1e-3 * np.sin(2 * np.pi * x / 20.0)  # misses by (dx / 2)^2 / 2 * eta'' ~ 1e-8 m
    assert build_mr.rough_zones(x, long_wave, 0.005, 1e-6) == []
    bump = long_wave + 2e-4 * np.exp(-(((x - 30.0) / 0.02) ** 2))
    zones = build_mr.rough_zones(x, bump, 0.005, 1e-6)
    assert len(zones) == 1 and zones[0][0] < 30.0 < zones[0][1] and zones[0][1] - zones[0][0] < 0.2


def test_lowpass_at_uniform_is_lowpass_and_at_a_coarse_stretch_close_to_it():
    dt = 1e-4
    t = np.arange(4001) * dt
    f = 1e5 + 2e4 * np.sin(2 * np.pi * 30 * t) + 5e3 * np.sin(2 * np.pi * 900 * t) * (t < 0.1)
    assert np.array_equal(lowpass_at(t, f, dt, 280.0), lowpass(f, dt, 280.0))
    keep = (t < 0.15) | (np.arange(t.size) % 8 == 0)  # coarse after 0.15 s, where f is smooth
    got, want = lowpass_at(t[keep], f[keep], dt, 280.0), lowpass(f, dt, 280.0)[keep]
    early = t[keep] < 0.13  # the filter's reach from the coarse stretch is a few ms
    np.testing.assert_allclose(got[early], want[early], rtol=0, atol=1.0)
    # the linear interpolation of the 30 Hz part over 0.8 ms misses by (w dt)^2 / 8 of it, 57 N
    np.testing.assert_allclose(got[~early], want[~early], rtol=0, atol=60.0)


def test_schema_names_the_key():
    with pytest.raises(ValidationError) as exc:
        Solver(time_step=2e-5, distance=1.0, coarse_time_step="3e-5 s")
    err = exc.value.errors()[0]
    assert err["loc"] == ("coarse_time_step",) and "whole multiple of time_step" in err["msg"]
    with pytest.raises(ValidationError) as exc:
        Solver(time_step=2e-5, distance=1.0, coarse_time_step="1e-5 s")
    assert "shorter than time_step" in exc.value.errors()[0]["msg"]
    with pytest.raises(ValidationError) as exc:
        Solver(time_step=2e-5, distance=1.0, fine_zones=[{"start": "3 m", "end": "2 m"}])
    assert exc.value.errors()[0]["loc"] == ("fine_zones", 0)
    assert Solver(time_step=2e-5, distance=1.0, coarse_time_step="0.16 ms").coarse_time_step == pytest.approx(1.6e-4)


def test_a_coarse_step_for_a_load_that_excites_at_every_step_is_refused():
    for name, coarse in (("ch7_stationary_load", 2e-4), ("ch7_travelling_load", 1e-4)):
        with pytest.raises(ScenarioError) as exc:
            _run(CONFIG_DIR / f"{name}.yaml", coarse)
        assert "solver.coarse_time_step" in str(exc.value) and "no coarse step" in str(exc.value)


def test_an_explicit_zone_and_step_and_the_hdf5_time_axis(tmp_path):
    """A given coarse step and fine zone shape the plan; the run's non-uniform times and
    its histories' times go through the HDF5 file with their unit."""
    path = CONFIG_DIR / "plain_line_60E1.yaml"
    prep, res = _run(path, 1e-4, distance=6.0, fine_zones=[FineZone(start=9.0, end=9.5)])
    p = prep.problem
    assert p.multirate.factor == 5
    steps = np.diff(np.rint(res.time / p.newmark.dt))
    assert set(steps) == {1.0, 5.0}
    fine = res.wheel_x[1:, :][steps == 1]
    assert np.any((fine >= 9.0) & (fine <= 9.5)) and not np.any(fine < 8.0)
    # the histories keep every 10 fine steps: every 2 coarse ones, on the same grid
    assert np.allclose(np.diff(res.time_hist), 10 * p.newmark.dt)
    assert res.time_hist.size == res.end_z.shape[0]
    out = hdf5.write(res, tmp_path / "mr.h5")
    with h5py.File(out) as f:
        assert f["time"].attrs["unit"] == "s" and f["histories/time"].attrs["unit"] == "s"
    back = hdf5.read(out)
    assert np.array_equal(back.time, res.time) and np.array_equal(back.time_hist, res.time_hist)
    assert np.array_equal(back.contact_force, res.contact_force)


def test_voided_sleepers_carry_their_springs_across_step_sizes():
    """Voids in the middle of the run (nonlinear springs: their compliance columns per step
    size): the fine zone around them, coarse elsewhere; the springs' envelopes and events,
    with the first closure's time, as in the fine run."""
    res = {}
    for mode in ("none", "auto"):
        sc = Scenario.model_validate(plain_line(**{"track.trackbed.voids": [{"sleeper": 20, "gap": 1e-4},
                                                                            {"sleeper": 21, "gap": 5e-5}],
                                                   "solver.coarse_time_step": mode}))
        prep = prepare(sc)
        res[mode] = (prep, run(sc, prep, ""))
    (_, fine), (prep, auto) = res["none"], res["auto"]
    assert multirate.has_coarse(prep.problem)
    assert np.unique(prep.problem.multirate.fine, axis=0).shape[0] == 2  # the voids', for both wheels
    ends = fine.loaded_ends()
    for name in ENVELOPES:
        a, b = auto.envelopes[name][ends], fine.envelopes[name][ends]
        assert np.all(np.abs(a - b) <= 0.01 * np.abs(b)), name
    for name in ("lift_offs", "gap_closures"):
        assert np.array_equal(auto.supports[name], fine.supports[name]), name
    assert np.nansum(fine.supports["gap_closures"]) > 0
    np.testing.assert_allclose(auto.supports["first_closure_time"], fine.supports["first_closure_time"],
                               atol=2e-4, equal_nan=True)


def test_auto_takes_the_fine_step_on_a_tensionless_trackbed_and_with_conditionally_stable_newmark():
    for changes in ({"track.trackbed.tensionless": True},
                    {"solver.gamma": 0.5, "solver.beta": 0.1, "solver.allow_conditionally_stable": True}):
        assert prepare(Scenario.model_validate(plain_line(**changes))).problem.multirate is None
    assert prepare(Scenario.model_validate(plain_line())).problem.multirate is not None
