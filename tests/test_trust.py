"""No silent wrong answers (issue 12): diverged runs, the start on rough track, the loaded
span of settlement tables, prescribed-load studies, and sweep workers that outlive a kill."""

import os
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest
import yaml
from conftest import ROOT, plain_line
from typer.testing import CliRunner

from vtirun.cli import app
from vtirun.config.schema import Law, Scenario
from vtirun.io import study
from vtirun.post.run_tables import sleeper_table, wheel_table
from vtirun.post.settlement_table import run_table, study_table
from vtirun.runner import simulate
from vtirun.settlement.laws import ValidityWarning
from vtirun.settlement.rates import resolve
from vtirun.solver.coupled import Diverged

runner = CliRunner()


def write(tmp_path, doc, name="s.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


# --- a diverged run is an error, not a file -------------------------------------------

UNSTABLE = {"solver.gamma": 0.5, "solver.beta": 0.001, "solver.distance": 0.5}


def test_conditionally_stable_newmark_refused_unless_asked(tmp_path):
    res = runner.invoke(app, ["validate", str(write(tmp_path, plain_line(**UNSTABLE)))])
    assert res.exit_code == 2, res.output
    assert "solver" in res.output and "conditionally stable" in res.output and "allow_conditionally_stable" in res.output


def test_diverged_run_exits_1_naming_time_wheel_and_cause(tmp_path):
    doc = plain_line(**UNSTABLE, **{"solver.allow_conditionally_stable": True})
    out = tmp_path / "run.h5"
    res = runner.invoke(app, ["simulate", str(write(tmp_path, doc)), "-o", str(out), "-q"])
    assert res.exit_code == 1, res.output
    assert "diverged at t =" in res.output and ("wheel 0" in res.output or "track state" in res.output)
    assert "conditionally stable" in res.output
    assert "Traceback" not in res.output
    assert not out.exists() and not list(tmp_path.glob(".run.h5*"))


def test_diverged_case_is_recorded_as_failed_in_a_sweep(tmp_path):
    base = plain_line(**{"solver.distance": 0.3, "solver.allow_conditionally_stable": True})
    doc = {"name": "t", "scenario": base, "axes": [{"path": "solver.beta", "values": [0.25, 0.001]}]}
    out = tmp_path / "study.h5"
    res = runner.invoke(app, ["sweep", str(write(tmp_path, doc, "sweep.yaml")), "-o", str(out)])
    assert res.exit_code == 1, res.output
    t = study.read_cases(out)
    status = dict(zip(t.params["solver.beta"], t.status))
    assert status == {"0.25": "ok", "0.001": "failed"}
    assert any("Diverged" in e and "diverged at t =" in e for e in t.error if e)


def test_a_nan_anywhere_stops_the_kernel():
    """The independent check: a NaN put into the state by hand (not by the scheme) stops
    the loop at the next step, with the step in the error."""
    from vtirun.build import prepare
    from vtirun.solver import coupled

    prep = prepare(Scenario.model_validate(plain_line(**{"solver.distance": 0.2})))
    p = prep.problem
    bad = lambda rail, x: np.where(x > p.start_x + 0.1, np.nan, 0.0)  # noqa: E731
    from dataclasses import replace
    with pytest.raises(Diverged, match=r"diverged at t = 0\.005"):
        coupled.solve(replace(p, irregularity=bad))


# --- a rough track starts clean -------------------------------------------------------

def rough_track(tmp_path, seed=7):
    """Short-wave random roughness (wavelengths 0.08-1 m, flat amplitude spectrum, rms
    about 0.1 mm) as a measured irregularity file, the same on both rails."""
    rng = np.random.default_rng(seed)
    x = np.arange(0.0, 30.0, 0.005)
    lam = np.geomspace(0.08, 1.0, 80)
    z = (0.012e-3 * np.sin(2 * np.pi * x[None] / lam[:, None] + rng.uniform(0, 2 * np.pi, lam.size)[:, None])).sum(0)
    path = tmp_path / "rough.csv"
    path.write_text("x,z\n" + "\n".join(f"{a:.4f},{b:.6e}" for a, b in zip(x, z)))
    return path


def bogie_on(irregularity_file, **changes):
    return plain_line(**{
        "vehicle.speed": 30.0, "vehicle.start": 2.0, "solver.distance": 20.0, "vehicle.axle_load": 180e3,
        "track.trackbed.both.damping": {"viscous": 10e3}, "track.pads.damping": {"viscous": 5e3},
        "vehicle.wheelsets": [{"x": 1.25, "mass": 1800.0}, {"x": -1.25, "mass": 1800.0}],
        "vehicle.bogies": [{"x": 0.0, "mass": 2600.0, "wheelsets": [0, 1],
                            "primary": {"stiffness": 1.2e6, "damping": 10e3}}],
        "excitation": {"kind": "measured", "file": str(irregularity_file), "columns": {"left": "z", "right": "z"}},
        **changes})


@pytest.fixture(scope="module")
def rough_run(tmp_path_factory):
    path = rough_track(tmp_path_factory.mktemp("rough"))
    return simulate(Scenario.model_validate(bogie_on(path))), path


def test_rough_track_has_no_start_transient(rough_run):
    r, _ = rough_run
    assert r.lead_in == pytest.approx(3.0) and r.lead_in_time == pytest.approx(0.1, abs=1e-4)
    t, f = r.time, r.contact_force
    first = (t >= r.lead_in_time) & (t < r.lead_in_time + 0.05)
    rest = t >= r.lead_in_time + 0.05
    ratio = f[first].std(axis=0) / f[rest].std(axis=0)
    assert np.all(np.abs(ratio - 1) < 0.2), ratio


def test_the_wheels_start_on_smooth_rail_and_meet_the_full_irregularity(rough_run, tmp_path):
    r, path = rough_run
    eta = r.irregularity
    travelled = r.wheel_x - r.wheel_x[0]
    assert np.all(eta[0] == 0.0)
    from vtirun.model.excitation import Irregularity, measured
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    full = Irregularity((measured(0, data[:, 0], data[:, 1]),))
    after = travelled[:, 0] >= r.lead_in
    np.testing.assert_allclose(eta[after, 0], full(np.zeros(after.sum(), int), r.wheel_x[after, 0]), atol=1e-12)
    # the first steps are those of the smooth track: no slope, so no start velocity from it
    smooth = simulate(Scenario.model_validate(bogie_on(path, **{"excitation": {"kind": "smooth"},
                                                                 "solver.distance": 0.3,
                                                                 # the rough run's fine steps (its rail is rough throughout)
                                                                 "solver.coarse_time_step": "none"})))
    # (a start velocity from the roughness's slope, ~0.1 m/s, would move the forces by kN in a step)
    np.testing.assert_allclose(r.contact_force[:5], smooth.contact_force[:5], atol=0.5)


def test_summaries_exclude_the_lead_in(rough_run):
    r, _ = rough_run
    after = r.time >= r.lead_in_time
    np.testing.assert_array_equal(r.max_raw, r.contact_force[after].max(axis=0))
    assert "lead-in" in wheel_table(r).title and "lead-in" in sleeper_table(r).title


def test_explicit_lead_in_reaching_an_event_is_refused(tmp_path):
    doc = plain_line(**{"excitation": {"kind": "dipped_joint", "position": 7.0, "dip_angle": 0.01,
                                       "half_length": 0.5}, "solver.lead_in": 2.0})
    res = runner.invoke(app, ["validate", str(write(tmp_path, doc))])
    assert res.exit_code == 2 and "solver.lead_in" in res.output, res.output


# --- settlement only over the loaded span ---------------------------------------------

def freight(k):
    """A 30 m plain line of 0.65 m sleepers run by two wheelsets 2.5 m apart over 8-16 m."""
    return Scenario.model_validate(plain_line(**{
        "track.sleepers": {"spacing": 0.65, "count": 46, "mass": 285.0, "length": 2.5},
        "track.trackbed.both.stiffness": k, "vehicle.start": 8.0, "solver.distance": 8.0,
        "vehicle.wheelsets": [{"x": 0.0, "mass": 1500.0}, {"x": -2.5, "mass": 1500.0}]}))


@pytest.fixture(scope="module")
def freight_runs():
    return {k: simulate(freight(k)).summary() for k in (40e6, 120e6)}


LAWS = ("guerin", "sato_force", "frohling", "energy_total", "energy_total_dynamic", "energy_dissipated")


def test_settlement_is_evaluated_only_on_the_loaded_span(freight_runs):
    s = freight_runs[40e6]
    lo, hi = s.loaded_span
    # every wheelset passes fully: the rear one from 5.5 m, the front one to 16 m
    assert 8.0 < lo < hi < 13.5
    x = np.repeat(s.sleeper_x, 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        t = run_table(s, resolve([Law(name=n) for n in LAWS]), None)
    for name in LAWS:
        v = t.columns[f"{name} per 1e6 passes"]
        assert np.all(np.isnan(v[(x < lo) | (x > hi)])) and np.all(np.isfinite(v[(x >= lo) & (x <= hi)])), name
    ratio = t.columns["F_b_max/F_b_stat"]
    assert np.all(np.isnan(ratio[x > 20])) and np.all((ratio[(x >= lo) & (x <= hi)] > 0.9)
                                                      & (ratio[(x >= lo) & (x <= hi)] < 1.2))
    assert f"x = {lo:.2f} to {hi:.2f} m" in t.title


def test_study_statistics_are_those_of_the_loaded_span(freight_runs):
    ids = ["a", "b"]
    summaries = dict(zip(ids, freight_runs.values()))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        t = study_table(ids, ["ok", "ok"], {"trackbed_k": ["40 kN/mm", "120 kN/mm"]}, summaries,
                        resolve([Law(name=n) for n in LAWS]), None)
    for name in LAWS:
        mean, std, top = (t.columns[f"{name} {k}"] for k in ("mean", "std", "max"))
        # a uniform track settles nearly uniformly along the span: no outlier from an unloaded end
        assert np.all(np.isfinite(mean)) and np.all(std <= 0.1 * np.abs(mean)) and np.all(top <= 1.2 * np.abs(mean)), \
            (name, mean, std, top)
    # a stiffer trackbed moves less and settles less by Guérin
    g = t.columns["guerin mean"]
    assert g[0] > g[1] > 0
    np.testing.assert_allclose(t.columns["span_from"], [s.loaded_span[0] for s in freight_runs.values()])


def test_frohling_warning_names_the_true_reason():
    from vtirun.settlement.laws import frohling
    with pytest.warns(ValidityWarning, match=r"load ratio P_dyn/P_sta = 58.3 at K_s = 60 kN/mm"):
        frohling(np.array([60e6, 60e6]), np.array([58.3, 1.0]), np.array([1.0, 1.0]), 1e6)
    with pytest.warns(ValidityWarning, match=r"trackbed stiffness 140 kN/mm is above 132.6"):
        frohling(np.array([140e6]), np.array([1.0]), np.array([1.0]), 1e6)


def test_prescribed_load_study_settlement_table(tmp_path):
    base = yaml.safe_load((ROOT / "configs" / "ch7_stationary_load.yaml").read_text())
    base["solver"]["duration"] = "0.05 s"
    doc = {"name": "c7", "scenario": base,
           "axes": [{"path": "track.trackbed.both.stiffness", "name": "trackbed_k", "values": ["40 kN/mm", "80 kN/mm"]}]}
    out = tmp_path / "study.h5"
    assert runner.invoke(app, ["sweep", str(write(tmp_path, doc, "sweep.yaml")), "-o", str(out)]).exit_code == 0
    res = runner.invoke(app, ["table", "settlement", str(out)])
    assert res.exit_code == 0, res.output
    assert "frohling not evaluated" in res.output and "static_ballast_force" in res.output
    assert "guerin mean" in res.output and "Traceback" not in res.output


# --- sweep workers end with their parent ----------------------------------------------

def _session_pids(sid: int) -> set[int]:
    pids = set()
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat", "rb") as fh:
                    fields = fh.read().rsplit(b")", 1)[1].split()
                if int(fields[3]) == sid and fields[0] != b"Z":
                    pids.add(int(d))
            except (OSError, IndexError, ValueError):
                pass
    return pids


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc to find the worker processes")
def test_workers_exit_when_the_sweep_is_killed(tmp_path):
    axes = [{"path": "track.pads.vertical_stiffness", "values": [f"{60 + 10 * k} kN/mm" for k in range(8)]}]
    base = plain_line(**{"solver.distance": 6.0, "track.sleepers.count": 24, "vehicle.start": 2.0})
    path = write(tmp_path, {"name": "t", "scenario": base, "axes": axes}, "sweep.yaml")
    out = tmp_path / "s.h5"
    proc = subprocess.Popen([sys.executable, "-m", "vtirun.cli", "sweep", str(path), "-o", str(out), "-j", "2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.time() + 180
        workers: set[int] = set()
        while time.time() < deadline and len(workers) < 2:  # the pool is up and running cases
            workers = _session_pids(proc.pid) - {proc.pid}
            time.sleep(0.2)
        assert workers, "the sweep started no worker"
        time.sleep(1.0)
        proc.kill()
        proc.wait(timeout=30)
        deadline = time.time() + 30
        while time.time() < deadline and _session_pids(proc.pid):
            time.sleep(0.2)
        assert not _session_pids(proc.pid), "worker processes outlived the killed sweep"
    finally:
        for pid in _session_pids(proc.pid):
            os.kill(pid, signal.SIGKILL)
