"""Issue 16 item 1: `vtirun optimise`. On a cheap vertical case (one wheelset over a dipped
joint, P1 with an interior minimum in the pad stiffness near 52 kN/mm, P2 falling towards
soft pads) the optimiser agrees with a dense sweep; its Pareto front is non-dominated and
covers the sweep's; a SIGKILLed optimisation resumes to the file of an uninterrupted one;
bad study files are refused with the file, the key and the problem (exit 2)."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.cli import app
from vtirun.io import hdf5, study
from vtirun.io.trials import read_trials
from vtirun.optimise import results
from vtirun.optimise.loop import trial_seed
from vtirun.optimise.metrics import METRICS, aggregate
from vtirun.sweep.execute import cases_of, load_sweep, run_sweep

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]

#: the dense sweep: 25 pad stiffnesses, log-spaced from 20 to 2000 kN/mm
LOW, HIGH, N_SWEEP = 20e6, 2000e6, 25
STEP = (HIGH / LOW) ** (1 / (N_SWEEP - 1))  # the ratio of neighbouring sweep values (1.21)


def base(distance: float = 2.0) -> dict:
    return plain_line(**{"solver.distance": distance, "track.sleepers.count": 24, "vehicle.start": 5.0,
                         "excitation": {"kind": "dipped_joint", "position": 6.0, "dip_angle": "10 mrad",
                                        "half_length": 0.5}})


PAD = {"path": "track.pads.vertical_stiffness", "name": "pad_k",
       "range": {"start": "20 kN/mm", "stop": "2000 kN/mm", "spacing": "log"}}


def write_study(folder: Path, **changes) -> Path:
    doc = {"name": "pad", "scenario": base(), "variables": [PAD], "objectives": [{"metric": "P1"}],
           "trials": 16, "batch": 4, "seed": 1, "sampler": {"kind": "tpe", "startup_trials": 6}, **changes}
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def dense(tmp_path_factory) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pad stiffness [N/m], P1 and P2 [N] and static rail deflection [m] of the dense sweep."""
    folder = tmp_path_factory.mktemp("dense")
    axis = {**PAD, "range": {**PAD["range"], "num": N_SWEEP}}
    path = folder / "sweep.yaml"
    path.write_text(yaml.safe_dump({"name": "dense", "scenario": base(), "axes": [axis]}, sort_keys=False))
    ls = load_sweep(path)
    run_sweep(ls, cases_of(ls), folder / "dense.h5", jobs=2)
    t, summaries = study.read_all(folder / "dense.h5")
    order = np.argsort(t.values["pad_k"])
    k = np.asarray(t.values["pad_k"])[order]
    ids = [t.ids[i] for i in order]
    p1 = np.array([METRICS["P1"].value(summaries[i], "", None) for i in ids])
    p2 = np.array([METRICS["P2"].value(summaries[i], "", None) for i in ids])
    z = np.array([METRICS["static_deflection"].value(summaries[i], hdf5.scenario_text(folder / "dense.h5", i), None)
                  for i in ids])
    return k, p1, p2, z


def test_best_pad_stiffness_agrees_with_a_dense_sweep(tmp_path, dense):
    k, p1, _, _ = dense
    best_k = k[np.argmin(p1)]
    assert LOW * STEP < best_k < HIGH / STEP  # an interior minimum: the test can fail
    res = runner.invoke(app, ["optimise", str(write_study(tmp_path)), "-o", str(tmp_path / "opt.h5"), "-j", "2"])
    assert res.exit_code == 0, res.output
    rows = read_trials(tmp_path / "opt.h5")
    assert sorted(r.number for r in rows) == list(range(16))
    from vtirun.optimise.spec import Study

    st = Study.model_validate(yaml.safe_load((tmp_path / "study.yaml").read_text()))
    (best,) = results.best(st, rows)
    # within the sweep's resolution: less than one sweep step from the sweep's best value
    assert abs(math.log(best.values["pad_k"] / best_k)) < math.log(STEP), (best.values, best_k)
    assert best.objectives["P1"] <= p1.min() * 1.001
    # the ready scenario is valid and is the best design
    out = tmp_path / "opt" / "best.yaml"
    assert runner.invoke(app, ["validate", str(out)]).exit_code == 0
    from vtirun.config import load

    assert load.load(out)[0].track.pads.vertical_stiffness == pytest.approx(best.values["pad_k"], rel=1e-12)
    # the study commands read the file
    table = runner.invoke(app, ["table", "trials", str(tmp_path / "opt.h5"), "--format", "csv"])
    assert table.exit_code == 0 and len(table.stdout.strip().splitlines()) == 17, table.output
    assert runner.invoke(app, ["table", "forces", str(tmp_path / "opt.h5"), "--by", "case"]).exit_code == 0
    assert runner.invoke(app, ["report", str(tmp_path / "opt.h5"), "-o", str(tmp_path / "rep")]).exit_code == 0
    assert "<h2>Trials</h2>" in (tmp_path / "rep" / "index.html").read_text()
    assert {p.name for p in (tmp_path / "opt").glob("*.png")} == {"history.png", "importance.png"}


def test_multi_objective_front_is_non_dominated_and_covers_the_sweeps(tmp_path, dense):
    k, p1, p2, _ = dense
    sweep_front = results.non_dominated(np.column_stack([p1, p2]))
    assert 2 <= sweep_front.sum() < N_SWEEP  # a real trade-off between P1 and P2
    path = write_study(tmp_path, objectives=[{"metric": "P1"}, {"metric": "P2"}], trials=24, batch=6)
    res = runner.invoke(app, ["optimise", str(path), "-o", str(tmp_path / "mo.h5"), "-j", "2"])
    assert res.exit_code == 0, res.output
    from vtirun.optimise.spec import Study

    st = Study.model_validate(yaml.safe_load(path.read_text()))
    rows = read_trials(tmp_path / "mo.h5")
    front = results.best(st, rows)
    cost = results.costs(st, rows)
    mine = results.costs(st, front)
    for f in mine:  # no trial dominates a front member
        assert not np.any(np.all(cost <= f, axis=1) & np.any(cost < f, axis=1))
    # covers the sweep's front: every sweep-front point is matched within 1% in both objectives
    for s in np.column_stack([p1, p2])[sweep_front]:
        assert np.any(np.all(mine <= s * 1.01, axis=1)), (s, mine)
    assert (tmp_path / "mo" / "pareto.png").is_file()
    assert len(list((tmp_path / "mo").glob("pareto_*_trial_*.yaml"))) == len(front)


def test_a_static_deflection_limit_moves_the_best_to_its_boundary(tmp_path, dense):
    """Minimise P1 with the static rail deflection at most 1.2 mm: the unconstrained best
    (about 52 kN/mm, 1.3 mm) is infeasible, and the optimiser's best agrees with the dense
    sweep's best feasible pad stiffness within one sweep step."""
    k, p1, _, z = dense
    assert np.all(np.diff(z) < 0)  # stiffer pads deflect less
    limit = 1.2e-3
    assert z[np.argmin(p1)] > limit  # the constraint binds: the test can fail
    feasible = z <= limit
    best_k = k[feasible][np.argmin(p1[feasible])]
    path = write_study(tmp_path, constraints=[{"metric": "static_deflection", "max": "1.2 mm"}])
    res = runner.invoke(app, ["optimise", str(path), "-o", str(tmp_path / "c.h5"), "-j", "2"])
    assert res.exit_code == 0, res.output
    from vtirun.optimise.spec import Study

    st = Study.model_validate(yaml.safe_load(path.read_text()))
    rows = read_trials(tmp_path / "c.h5")
    (best,) = results.best(st, rows)
    assert best.feasible and best.constraints["static_deflection"] <= limit
    assert abs(math.log(best.values["pad_k"] / best_k)) < math.log(STEP), (best.values, best_k)
    assert any(not r.feasible for r in rows)


def _trial_count(path: Path) -> int:
    try:
        return len(read_trials(path))
    except Exception:  # noqa: BLE001 - not yet created, or mid-creation
        return 0


def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path):
    """Kill the whole process group after some trials are committed; the same command
    resumes: no trial lost or repeated, no case run twice, and the file equals an
    uninterrupted run's (that one with -j 1, the resumed one with -j 2)."""
    path = write_study(tmp_path, scenario=base(distance=4.0), trials=12, batch=2)
    out = tmp_path / "k.h5"
    cmd = [sys.executable, "-m", "vtirun.cli", "optimise", str(path), "-o", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    deadline = time.monotonic() + 300
    while _trial_count(out) < 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stdout.read().decode()[-2000:] if proc.stdout else ""
    before = len(read_trials(out))
    cases_before = len(study.read_cases(out).done())
    assert 3 <= before < 12
    res = subprocess.run(cmd + ["-j", "2"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    rows = read_trials(out)
    assert sorted(r.number for r in rows) == list(range(12))  # none lost, none repeated
    ran = int(res.stdout.split(" cases run")[0].rsplit(" ", 1)[-1])
    assert ran + cases_before == len(study.read_cases(out).ids)  # no case run twice
    whole = subprocess.run(cmd[:-1] + [str(tmp_path / "u.h5"), "-j", "1"], cwd=ROOT, capture_output=True, text=True,
                           timeout=600)
    assert whole.returncode == 0, whole.stderr[-2000:]
    same = runner.invoke(app, ["compare", str(out), str(tmp_path / "u.h5"), "--rtol", "0"])
    assert same.exit_code == 0, same.output[-3000:]
    trials = runner.invoke(app, ["compare", str(out), str(tmp_path / "u.h5"), "--rtol", "0", "--only", "trials"])
    assert trials.exit_code == 0 and "0 outside tolerance" in trials.output, trials.output[-3000:]
    assert int(trials.output.split(" datasets compared")[0]) >= 9  # the trial table's columns
    assert (tmp_path / "k" / "best.yaml").read_text() == (tmp_path / "u" / "best.yaml").read_text()


@pytest.mark.parametrize("changes, where, message", [
    ({"objectives": [{"metric": "P3"}]}, "objectives[0].metric", "unknown metric 'P3' (did you mean 'P"),
    ({"objectives": [{"metric": "settlement"}]}, "objectives[0].metric", "needs a law"),
    ({"variables": [{**PAD, "path": "track.pads.stiffnes"}]}, "variables[0].path", "does not exist"),
    ({"variables": [{**PAD, "range": {"start": "2 kN/mm", "stop": "1 kN/mm"}}]}, "variables[0].range",
     "start must be below stop"),
    ({"variables": [{**PAD, "range": {"start": "0 kN/mm", "stop": "1 kN/mm", "spacing": "log"}}]},
     "variables[0].range", "log range needs start > 0"),
    ({"variables": [{**PAD, "range": {"start": "-10 kN/mm", "stop": "100 kN/mm"}}]}, "variables[0]",
     "at '-10 kN/mm' on case 'base': track.pads.vertical_stiffness"),
    ({"variables": [{**PAD, "rnage": PAD["range"]}]}, "variables[0]", "unknown key 'rnage'"),
    ({"variables": [{"path": "vehicle.speed", "range": {"start": "10 kN", "stop": "20 kN"}}]}, "variables[0]",
     "m/s"),
    ({"cases": [{"name": "fast", "set": {"vehicle.sped": 30}}]}, "cases[0].set.vehicle.sped", "does not exist"),
    ({"cases": [{"name": "soft", "set": {"track.pads.vertical_stiffness": 1e8}}]},
     "cases[0].set.track.pads.vertical_stiffness", "the path of the design variable 'pad_k'"),
    ({"constraints": [{"metric": "max_force"}]}, "constraints[0]", "give max, min or both"),
    ({"constraints": [{"metric": "max_force", "max": "3 m"}]}, "constraints[0].max", "N"),
    ({"constraints": [{"expr": "pad_k / nothing", "max": 2}]}, "constraints[0].expr", "cannot evaluate"),
    ({"objectives": [{"metric": "P1"}, {"metric": "P2"}], "sampler": {"kind": "cmaes"}}, "sampler.kind",
     "cmaes optimises one objective"),
    ({"trials": 0}, "trials", "at least 1"),
    ({"objectives": [{"metric": "P1"}, {"metric": "P1"}]}, "objectives[1]", "'P1' is used twice"),
], ids=["unknown metric", "settlement without law", "missing path", "reversed bounds", "log from zero",
        "invalid corner", "misspelt key", "wrong unit", "case path", "case sets a variable", "constraint without bound",
        "constraint unit", "bad expression", "cmaes multi-objective", "no trials", "name twice"])
def test_bad_study_files_are_refused_before_running(tmp_path, changes, where, message):
    path = write_study(tmp_path, **changes)
    res = runner.invoke(app, ["optimise", str(path), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 2, res.output
    assert "study.yaml:" in res.output and where in res.output and message in res.output, res.output
    assert len(res.output.strip().splitlines()) == 1, res.output
    assert not (tmp_path / "o.h5").exists()


def test_table_trials_refuses_a_sweep_file(tmp_path, dense):
    ls_path = tmp_path / "s.yaml"
    ls_path.write_text(yaml.safe_dump({"name": "s", "scenario": base(), "axes": [
        {"path": "vehicle.speed", "values": [20]}]}))
    ls = load_sweep(ls_path)
    run_sweep(ls, cases_of(ls), tmp_path / "s.h5")
    res = runner.invoke(app, ["table", "trials", str(tmp_path / "s.h5")])
    assert res.exit_code == 2 and "not an optimisation's" in res.output, res.output


def test_check_prints_the_design_space(tmp_path):
    res = runner.invoke(app, ["optimise", str(write_study(tmp_path)), "--check"])
    assert res.exit_code == 0, res.output
    assert "variable pad_k (track.pads.vertical_stiffness): 20 kN/mm to 2000 kN/mm, log" in res.output


def test_shipped_example_checks():
    res = runner.invoke(app, ["optimise", str(ROOT / "configs" / "optimise_pad_trackbed.yaml"), "--check"])
    assert res.exit_code == 0, res.output


def test_non_dominated_aggregate_and_seeds():
    cost = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [2.5, 2.5], [1.0, 3.0]])
    assert results.non_dominated(cost).tolist() == [True, True, True, False, True]
    assert aggregate([1.0, 3.0], [1.0, 3.0], "mean") == pytest.approx(2.5)
    assert aggregate([1.0, 3.0], [1.0, 3.0], "max") == 3.0
    assert math.isnan(aggregate([1.0, math.nan], [1.0, 1.0], "max"))
    assert trial_seed(1, 5) == trial_seed(1, 5) != trial_seed(1, 6) != trial_seed(2, 5)


@pytest.mark.parametrize("kind", ["random", "cmaes", "nsga2", "tpe"])
def test_every_sampler_takes_mixed_variables(tmp_path, kind):
    """A log range, an integer range and a choice of whole blocks (with labels), under every
    sampler; the ready scenario carries the chosen block."""
    damping = {"path": "track.pads.damping", "name": "pad_damping", "values": [{"viscous": 30e3}, {"viscous": 60e3}],
               "labels": ["light", "heavy"]}
    count = {"path": "track.sleepers.count", "name": "sleepers", "range": {"start": 22, "stop": 26, "step": 2},
             "integer": True}
    path = write_study(tmp_path, variables=[PAD, count, damping], trials=4, batch=2,
                       sampler={"kind": kind, "startup_trials": 2, "population": 2})
    res = runner.invoke(app, ["optimise", str(path), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 0, res.output
    rows = read_trials(tmp_path / "o.h5")
    assert [r.state for r in rows] == ["complete"] * 4
    assert {r.params["pad_damping"] for r in rows} <= {"light", "heavy"}
    assert {r.values["sleepers"] for r in rows} <= {22.0, 24.0, 26.0}
    best = yaml.safe_load((tmp_path / "o" / "best.yaml").read_text())
    assert best["track"]["pads"]["damping"] in damping["values"] and best["track"]["sleepers"]["count"] in (22, 24, 26)


def test_failed_designs_are_recorded_and_skipped(tmp_path):
    """A design whose run fails (a time step too coarse for the contact) is a failed trial,
    told as such, and the best is among the others; with every trial failed, exit 1."""
    step = {"path": "solver.time_step", "name": "dt", "values": ["2e-5 s", "1e-3 s"]}
    path = write_study(tmp_path, variables=[PAD, step], trials=6, batch=3, sampler={"kind": "random"})
    res = runner.invoke(app, ["optimise", str(path), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 0, res.output
    rows = read_trials(tmp_path / "o.h5")
    failed = [r for r in rows if r.state == "failed"]
    assert failed and all("too coarse" in r.error and r.params["dt"] == "1e-3 s" for r in failed)
    assert "failed: " in res.output and "best trial" in res.output
    best = yaml.safe_load((tmp_path / "o" / "best.yaml").read_text())
    assert best["solver"]["time_step"] == "2e-5 s"
    only_bad = write_study(tmp_path, variables=[PAD, {**step, "values": ["1e-3 s"]}], trials=2, batch=2)
    res = runner.invoke(app, ["optimise", str(only_bad), "-o", str(tmp_path / "bad.h5")])
    assert res.exit_code == 1 and "no trial is complete and feasible" in res.output, res.output


@pytest.mark.slow
def test_shipped_example_runs_with_two_jobs(tmp_path):
    """configs/optimise_pad_trackbed.yaml end to end (32 runs, about a minute on two cores):
    a Pareto front of feasible designs, each written as a valid scenario."""
    res = runner.invoke(app, ["optimise", str(ROOT / "configs" / "optimise_pad_trackbed.yaml"), "-o",
                              str(tmp_path / "ex.h5"), "-j", "2"])
    assert res.exit_code == 0, res.output
    front = sorted((tmp_path / "ex").glob("pareto_*.yaml"))
    assert len(front) >= 2
    assert all(runner.invoke(app, ["validate", str(p)]).exit_code == 0 for p in front)


def test_more_trials_reuse_the_first(tmp_path):
    """Raising trials and running again: the first trials' designs come back (same seed and
    batch), are found in the file, and only the new trials run."""
    out = tmp_path / "o.h5"
    small = write_study(tmp_path, trials=4, batch=2, sampler={"kind": "random"})
    assert runner.invoke(app, ["optimise", str(small), "-o", str(out)]).exit_code == 0
    first = {r.number: r.sample for r in read_trials(out)}
    more = write_study(tmp_path, trials=6, batch=2, sampler={"kind": "random"})
    res = runner.invoke(app, ["optimise", str(more), "-o", str(out)])
    assert res.exit_code == 0 and "6 trials; 2 cases run, 4 found in the file" in res.output, res.output
    rows = read_trials(out)
    assert sorted(r.number for r in rows) == list(range(6))
    assert all(first[r.number] == r.sample for r in rows if r.number in first)
