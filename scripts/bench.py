"""Benchmarks. `python scripts/bench.py [core|long|sweep|sweep-scale|frf|3d|tables|multirate|all]` (default core).

core: the plain-line case of the core-engine issue.

About 100 sleepers at 0.65 m, two rails, 4 elements per bay, vertical dynamics,
one bogie with 2 wheelsets, 40 m at 33 m/s with dt = 2e-5 s (about 60,000
steps). The last line is machine-readable:

    bench: dofs=N steps=N step_us=X floor_us=X floor_ratio=X wall_s=X peak_mb=X

step_us is the compiled step loop's time per step, floor_us one LAPACK banded solve
(dpbtrs, scipy's cython_lapack, called from compiled code in a loop, the copy of the
right-hand side it needs each time subtracted) with the run's factor of the same
effective stiffness; floor_ratio = step_us / floor_us. Both are measured in this run, in
turns (2,000 steps of the case, 2,000 solves, eight times) and the best turn of each
kept, so that the load of a shared machine weighs on both alike. Before it, the step
per stage (predict's history force, solve and vehicle part; locating the
wheels; the contact Newton; advancing; observing), timed with the processor's cycle
counter read between the stages of a compiled copy of the step loop (profilers do not
see inside compiled code).

long: item 3 of issue 15, 1,000 sleepers at 0.6 m, two rails, a four-axle coach (two
bogies, car body) at 140 km/h over a random vertical irregularity, 7,000 steps of
2.5e-4 s; last line

    bench_long: dofs=N steps=N wall_s=X loop_s=X outside_ratio=X

wall_s is one whole run as `simulate` does it (preparation, static start, factorisation,
step loop, post-processing, writing the result file) after a warm-up; loop_s the step
loop; outside_ratio = (wall_s - loop_s) / loop_s. The scenario checker refuses 2.5e-4 s
for this vehicle (fewer than 10 steps per period of the contact's ~1.8 kHz mode), so the
case is prepared at 5e-5 s and its time step then set to 2.5e-4 s: a speed benchmark on
the size of the open peer ROSE's demo, not a result to use.

sweep: 16 cases of that case (4 pad x 4 trackbed stiffnesses) run with -j 1 and
-j 2 into study files; last line

    bench_sweep: cases=N j1_s=X j2_s=X speedup=X study_mb=X

sweep-scale: 2,000 cases of a tiny scenario (24 sleepers, 0.2 m of travel; one pad stiffness
each) run with -j 1 into one study file, each commit timed; last line

    bench_sweep_scale: cases=N first100_s=X last100_s=X ratio=X study_mb=X

first100_s and last100_s are the commit time summed over the first and the last 100 cases;
ratio is last100_s / first100_s; study_mb is the completed study (after the sweep's final
rewrite). The lines before give the file's growth per case over the first and the last 100
commits, and one rewrite of the whole file (the commit of every case before issue 15).

frf: a receptance curve of 2,000 frequencies (1-2000 Hz) on the same track; last line

    bench_frf: dofs=N freqs=N wall_s=X

3d: the 3-D model on the UK 1:9.25 crossing slices (../shared/data; without them the
parametric crossing of configs/parametric_crossing.yaml) with the Mark IV bogie of Table
6.9, two wheelsets, 40 m at 33 m/s, dt = 2e-5 s; last line

    bench3d: dofs=N steps=N wall_s=X steps_per_s=X contact_us_per_step=X step_us=X vertical_step_us=X ratio=X peak_mb=X

step_us is the 3-D step; vertical_step_us the core case's vertical step (run after it, in
the same process); ratio = step_us / vertical_step_us (issue 13: at most 3).

tables: the contact-table builds and lookups the test suite used to time (timings belong
here, not in tests): S1002 on 60E1 over +-15 mm in 0.25 mm steps, the parametric 1:9.25
crossing's track table (147 positions, two-point), and compiled lookups at random positions
on it; last line

    bench_tables: contact_table_s=X track_table_s=X lookup_us=X

contact_us_per_step is the contact search (table lookup) and the creep forces of all
wheelsets for one step, timed in a compiled loop on the run's own arrays; wall_s
includes building the run's contact table (about 3 s; the warm-up run's table covers a
shorter path, so a new one is built unless an earlier bench left it in the cache).

multirate [scenario.yaml ...]: issue 15 item 2, the fine time step throughout
(solver.coarse_time_step: none) against multi-rate stepping (auto) on the core case (a
dipped joint at 30 m of the 40 m) or on each scenario file given; whole runs (prepare,
solve, post-process, not writing) in turns, the best of three each after a warm-up turn;
one line per case, the last of the core case's alone:

    bench_multirate: case=NAME fine_steps=N steps=N fine_s=X multirate_s=X ratio=X p1_dev=X p2_dev=X envelope_dev=X

ratio = fine_s / multirate_s; the *_dev are the largest relative deviations of the
multi-rate run's P1, P2 and sleeper-end envelopes (displacement, ballast force; ends of
the loaded span) from the fine run's.

Every other mode runs the fine step throughout (coarse_time_step: none): they time the step.

In core and 3d, wall_s is one whole `simulate` call (preparation, static start,
factorisation, step loop, post-processing; not writing) after a warm-up run that loads
the compiled step loop.
"""

from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba.extending import intrinsic

from vtirun.build import prepare
from vtirun.config.schema import Scenario
from vtirun.linalg import banded
from vtirun.post.solution import postprocess
from vtirun.solver import kernel
from vtirun.solver.coupled import solve
from vtirun.solver.structures import by_reference


def scenario(distance: float = 40.0) -> Scenario:
    return Scenario.model_validate({
        "name": "bench plain line",
        "track": {
            "rail": {"type": "60E1"},
            "sleepers": {"spacing": "0.65 m", "count": 100, "mass": "285 kg", "length": "2.5 m"},
            "pads": {"vertical_stiffness": "150 kN/mm", "damping": {"viscous": "30 kN*s/m"}},
            "trackbed": {"both": {"stiffness": "80 kN/mm", "damping": {"viscous": "60 kN*s/m"}}},
            "rail_damping": {"ratios": [0.01, 0.01], "frequencies": ["100 Hz", "2000 Hz"]},
        },
        "vehicle": {
            "speed": "33 m/s", "start": "10 m",
            "wheelsets": [{"x": "0 m", "mass": "1500 kg"}, {"x": "-2.5 m", "mass": "1500 kg"}],
            "bogies": [{"x": "-1.25 m", "mass": "2500 kg", "wheelsets": [0, 1],
                        "primary": {"stiffness": "1 kN/mm", "damping": "10 kN*s/m"}}],
            "car_body": {"mass": "16000 kg", "secondary": {"stiffness": "0.5 kN/mm", "damping": "10 kN*s/m"}},
        },
        "excitation": {"kind": "dipped_joint", "position": "30 m", "dip_angle": "10 mrad"},
        # the benchmarks of the step take it throughout (multirate compares the two)
        "solver": {"time_step": "2e-5 s", "distance": f"{distance} m", "coarse_time_step": "none"},
    })


def bench_sweep() -> str:
    import tempfile
    from pathlib import Path

    import yaml

    from vtirun.sweep.execute import cases_of, load_sweep, run_sweep

    with tempfile.TemporaryDirectory() as tmp:
        sweep = {"name": "bench sweep", "scenario": scenario().model_dump(mode="python", exclude_none=True),
                 "axes": [{"path": "track.pads.vertical_stiffness", "values": [60e6, 100e6, 150e6, 250e6]},
                          {"path": "track.trackbed.both.stiffness", "values": [30e6, 60e6, 90e6, 150e6]}]}
        path = Path(tmp) / "sweep.yaml"
        path.write_text(yaml.safe_dump(sweep))
        ls = load_sweep(path)
        cases = cases_of(ls)
        times = {}
        for jobs in (1, 2):
            t0 = time.perf_counter()
            report = run_sweep(ls, cases, Path(tmp) / f"j{jobs}.h5", jobs=jobs)
            times[jobs] = time.perf_counter() - t0
            assert not report.failed, report.failed
            print(f"-j {jobs}: {times[jobs]:.1f} s", flush=True)
        size_mb = (Path(tmp) / "j2.h5").stat().st_size / 2**20
    return (f"bench_sweep: cases={len(cases)} j1_s={times[1]:.1f} j2_s={times[2]:.1f} "
            f"speedup={times[1] / times[2]:.2f} study_mb={size_mb:.2f}")


def bench_sweep_scale(n_cases: int = 2000) -> str:
    import tempfile

    import yaml

    from vtirun.io import study
    from vtirun.sweep.execute import cases_of, load_sweep, run_sweep

    tiny = {"name": "tiny", "track": {"rail": {"type": "60E1"},
                                      "sleepers": {"spacing": 0.6, "count": 24, "mass": 300.0, "length": 2.5},
                                      "pads": {"vertical_stiffness": 150e6, "damping": {"viscous": 30e3}},
                                      "trackbed": {"both": {"stiffness": 70e6, "damping": {"viscous": 60e3}}}},
            "vehicle": {"speed": 20.0, "start": 5.0, "axle_load": 200e3, "wheelsets": [{"x": 0.0, "mass": 1500.0}]},
            "solver": {"time_step": 2e-5, "distance": 0.2}}
    add = study.Appender.add
    commits: list[tuple[float, int]] = []  # (s, file size after it [bytes])

    def timed(self, r):
        t0 = time.perf_counter()
        add(self, r)
        commits.append((time.perf_counter() - t0, self.path.stat().st_size))

    with tempfile.TemporaryDirectory() as tmp:
        sweep = {"name": "bench sweep scale", "scenario": tiny,
                 "axes": [{"path": "track.pads.vertical_stiffness",
                           "range": {"start": 60e6, "stop": 250e6, "num": n_cases}}]}
        path, out = Path(tmp) / "sweep.yaml", Path(tmp) / "study.h5"
        path.write_text(yaml.safe_dump(sweep))
        ls = load_sweep(path)
        cases = cases_of(ls)
        study.Appender.add = timed  # type: ignore[method-assign]
        try:
            t0 = time.perf_counter()
            report = run_sweep(ls, cases, out, jobs=1)
            wall = time.perf_counter() - t0
        finally:
            study.Appender.add = add  # type: ignore[method-assign]
        assert report.ran == n_cases and not report.failed, report.failed
        size_mb = out.stat().st_size / 2**20
        t0 = time.perf_counter()
        study.commit(out, ls.sweep.name, ls.text, ls.labels)
        rewrite = time.perf_counter() - t0
    s = np.array(commits)
    first, last = s[:100, 0].sum(), s[-100:, 0].sum()
    print(f"sweep of {n_cases} cases: {wall:.1f} s; a commit: {first * 10:.1f} ms (first 100), "
          f"{last * 10:.1f} ms (last 100), medians {np.median(s[:100, 0]) * 1e3:.1f} and "
          f"{np.median(s[-100:, 0]) * 1e3:.1f} ms (a loaded machine stalls some commits); "
          f"one rewrite of the whole study: {rewrite:.2f} s", flush=True)
    print(f"file growth per case: {(s[99, 1] - s[0, 1]) / 99 / 1024:.1f} kB (first 100), "
          f"{(s[-1, 1] - s[-101, 1]) / 100 / 1024:.1f} kB (last 100)", flush=True)
    return (f"bench_sweep_scale: cases={n_cases} first100_s={first:.3f} last100_s={last:.3f} "
            f"ratio={last / first:.2f} study_mb={size_mb:.1f}")


def bench_frf() -> str:
    from vtirun.model.receptance import receptance

    tr = prepare(scenario()).problem.track
    freqs = np.linspace(1.0, 2000.0, 2000)
    t0 = time.perf_counter()
    receptance(tr, 30.0, freqs, (0,))
    return f"bench_frf: dofs={tr.ndof} freqs={freqs.size} wall_s={time.perf_counter() - t0:.2f}"


def bench_multirate(paths: list[str], rounds: int = 3) -> list[str]:
    """Fine step throughout against multi-rate (coarse_time_step auto) on the core case,
    or on the scenario files ``paths``: whole runs (prepare, solve, post-process) in
    turns, the best of ``rounds`` each, after a warm-up of each."""
    import warnings

    from vtirun.config import load
    from vtirun.runner import run

    def case(mode, path):
        if path is None:
            sc, source, base = scenario(), None, None
        else:
            sc, source = load.load(Path(path))
            base = Path(path).parent
        return sc.model_copy(update={"solver": sc.solver.model_copy(update={"coarse_time_step": mode})}), source, base

    lines = []
    for path in paths or [None]:
        best, res = {"none": np.inf, "auto": np.inf}, {}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a scenario's own warnings, twice per turn
            for turn in range(rounds + 1):
                for mode in best:
                    sc, source, base = case(mode, path)
                    t0 = time.perf_counter()
                    prep = prepare(sc, source, base)
                    res[mode] = run(sc, prep, "")
                    if turn:  # the first turn warms up
                        best[mode] = min(best[mode], time.perf_counter() - t0)
        fine, mr = res["none"], res["auto"]
        dev = {k: float(np.max(np.abs(getattr(mr, k) - getattr(fine, k)) / np.abs(getattr(fine, k)), initial=0.0))
               for k in ("p1", "p2")}
        ends = fine.loaded_ends()
        env = max(float(np.max(np.abs(mr.envelopes[k][ends] - fine.envelopes[k][ends]) / np.abs(fine.envelopes[k][ends]),
                               initial=0.0)) for k in ("max_displacement", "max_ballast_force"))
        name = "core" if path is None else Path(path).stem
        lines.append(f"bench_multirate: case={name} fine_steps={fine.time.size - 1} steps={mr.time.size - 1} "
                     f"fine_s={best['none']:.3f} multirate_s={best['auto']:.3f} ratio={best['none'] / best['auto']:.2f} "
                     f"p1_dev={dev['p1']:.2e} p2_dev={dev['p2']:.2e} envelope_dev={env:.2e}")
        print(lines[-1], flush=True)
    return lines


def main() -> int:
    which = sys.argv[1] if len(sys.argv) > 1 else "core"
    if which not in ("core", "long", "sweep", "sweep-scale", "frf", "3d", "tables", "multirate", "all"):
        print("usage: bench.py [core|long|sweep|sweep-scale|frf|3d|tables|multirate [scenario.yaml ...]|all]")
        return 2
    if which == "multirate":
        bench_multirate(sys.argv[2:])
        return 0
    lines = []
    if which in ("core", "all"):
        lines.append(bench_core())
    if which in ("long", "all"):
        lines.append(bench_long())
    if which in ("3d", "all"):
        lines.append(bench_3d())
    if which in ("frf", "all"):
        lines.append(bench_frf())
    if which in ("sweep", "all"):
        lines.append(bench_sweep())
    if which in ("tables", "all"):
        lines.append(bench_tables())
    if which in ("sweep-scale", "all"):
        lines.append(bench_sweep_scale())
    for line in lines:
        print(line, flush=True)
    return 0


def scenario_3d(distance: float = 40.0) -> tuple[Scenario, Path]:

    import yaml

    configs = Path(__file__).resolve().parents[1] / "configs"
    uk = configs / "uk_crossing_facing.yaml"
    data = configs.parents[1] / "shared" / "data" / "uk_crossing"
    path = uk if data.is_dir() else configs / "parametric_crossing.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["name"] = f"bench 3-D ({path.name})"
    sl = doc["track"]["sleepers"]
    sl["count"] = 80
    sl["mass"] = sl["mass"] + [sl["mass"][-1]] * (80 - len(sl["mass"]))
    doc["solver"]["distance"] = f"{distance} m"
    doc["solver"]["coarse_time_step"] = "none"
    return Scenario.model_validate(doc), path


def contact_time(problem, steps: int = 20000) -> float:
    """Seconds per step of the contact search and creep forces of all wheelsets,
    in a compiled loop over the run's own arrays."""
    import numba

    from vtirun.solver.contact3d import profile, step_contact
    from vtirun.solver.structures import by_reference

    fac = banded.factorize(problem.newmark.effective(problem.track.mass, problem.track.damping,
                                                     problem.track.stiffness))
    ip = fac.iperm

    def pidx(idx):
        idx = np.asarray(idx)
        return np.where(idx >= 0, ip[np.maximum(idx, 0)], -1)

    c3 = profile(problem.contact3d, problem.track, problem.vehicle, pidx)
    vm = problem.vehicle
    x0 = problem.start_x + vm.wheel_x
    force = vm.axle_loads[vm.wheel_set] / 2.0
    uv, vv, u = np.zeros(vm.n_dof), np.zeros(vm.n_dof), np.zeros(problem.track.ndof)
    phi_v = np.ascontiguousarray(problem.track.shear_parameter)

    @numba.njit
    def loop(n, dx, x0, nodes_x, c3_arrays, force, uv, vv, u, phi_v):
        c3 = by_reference(c3_arrays)
        x = x0.copy()
        for i in range(n):
            for w in range(x.size):
                x[w] = x0[w] + dx * i
            step_contact(c3, x, force, uv, vv, u, nodes_x, phi_v, 33.0, 2e-5)

    arrays = (c3, force, uv, vv, u, phi_v)
    loop(10, 6.6e-4, x0, problem.track.nodes_x, *arrays)
    t0 = time.perf_counter()
    loop(steps, 6.6e-4, x0, problem.track.nodes_x, *arrays)
    return (time.perf_counter() - t0) / steps


def bench_tables() -> str:
    from vtirun.contact.geometry import ContactSearch
    from vtirun.contact.tables import contact_table
    from vtirun.contact.track_table import N_FIELDS, crossing_positions, lookup_many, track_contact_table
    from vtirun.profiles import TrackLayout, place_rails, rail_head, s1002
    from vtirun.profiles.parametric_crossing import CrossingDesign, parametric_crossing

    mm = 1e-3
    layout = TrackLayout(gauge=1.435, back_to_back=1.360, inclination="1:40")
    rails = place_rails(rail_head("60E1"), layout)
    search = ContactSearch(rails.left, rails.right, s1002(), layout, nominal_radius=0.46)
    contact_table(search, -15 * mm, 15 * mm, 0.25 * mm)  # warm-up
    t0 = time.perf_counter()
    contact_table(search, -15 * mm, 15 * mm, 0.25 * mm)
    t_contact = time.perf_counter() - t0
    upright = TrackLayout(inclination=None)
    crossing = parametric_crossing(CrossingDesign(wing_rise=0.0), spacing=0.02)
    x = crossing_positions(crossing, -1.0, 2.0, 0.05)
    t0 = time.perf_counter()
    table = track_contact_table(lambda v: crossing.rails_at(v, upright), x, s1002(), upright,
                                -10 * mm, 10 * mm, two_point=True)
    t_track = time.perf_counter() - t0

    rng = np.random.default_rng(3)
    n = 200_000
    xs, ys = np.sort(rng.uniform(-1.0, 2.0, n)), rng.uniform(-6 * mm, 6 * mm, n)
    out = np.empty((N_FIELDS, 2))
    args = (table.packed, table.x, table.y_start, table.y_step, table.nominal_radius)
    lookup_many(*args, xs[:5], ys[:5], 1e-3, out)  # loads the compiled loop
    t0 = time.perf_counter()
    lookup_many(*args, xs, ys, 1e-3, out)
    per_call = (time.perf_counter() - t0) / n
    print(f"contact table {t_contact:.3f} s, track table ({x.size} positions) {t_track:.2f} s, "
          f"lookup {per_call * 1e6:.2f} us", flush=True)
    return f"bench_tables: contact_table_s={t_contact:.3f} track_table_s={t_track:.2f} lookup_us={per_call * 1e6:.2f}"


def bench_3d() -> str:

    warm, path = scenario_3d(distance=0.5)
    t0 = time.perf_counter()
    prep = prepare(warm, None, path.parent)
    postprocess(warm, prep, solve(prep.problem), "")
    print(f"warm-up (compiles the step loop, builds the contact table): {time.perf_counter() - t0:.2f} s", flush=True)
    sc, _ = scenario_3d()
    t0 = time.perf_counter()
    prep = prepare(sc, None, path.parent)
    sol = solve(prep.problem)
    postprocess(sc, prep, sol, "")
    wall = time.perf_counter() - t0
    steps = prep.problem.n_steps
    per_contact = contact_time(prep.problem)
    loop = sol.timing["loop_s"] / (steps + 1)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"{path.name}: step {loop * 1e6:.1f} us, of which contact and creep {per_contact * 1e6:.2f} us "
          f"({per_contact / loop:.1%})", flush=True)
    # the core benchmark's vertical step in this run, for issue 13's bound (3-D step <= 3x it)
    core = scenario()
    prep_v = prepare(core)
    sol_v = solve(prep_v.problem)
    vertical = sol_v.timing["loop_s"] / (prep_v.problem.n_steps + 1)
    return (f"bench3d: dofs={prep.problem.track.ndof} steps={steps} wall_s={wall:.2f} "
            f"steps_per_s={steps / sol.timing['loop_s']:.0f} contact_us_per_step={per_contact * 1e6:.2f} "
            f"step_us={loop * 1e6:.1f} vertical_step_us={vertical * 1e6:.1f} ratio={loop / vertical:.2f} "
            f"peak_mb={peak:.0f}")


def bench_core() -> str:
    t0 = time.perf_counter()
    warm = scenario(distance=0.5)
    prep = prepare(warm)
    postprocess(warm, prep, solve(prep.problem), "")
    print(f"warm-up (loads or compiles the step loop): {time.perf_counter() - t0:.2f} s", flush=True)

    sc = scenario()
    t0 = time.perf_counter()
    prep = prepare(sc)
    sol = solve(prep.problem)
    result = postprocess(sc, prep, sol, "")
    wall = time.perf_counter() - t0
    steps = prep.problem.n_steps
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # the run's, before the timings' own copies
    step, floor = step_and_floor(prep.problem)
    stages = stage_times(prep.problem)
    print(f"static start {sol.timing['static_s']:.3f} s, setup {sol.timing['setup_s']:.3f} s, "
          f"step loop {sol.timing['loop_s']:.3f} s ({sol.timing['loop_s'] / steps * 1e6:.1f} us/step in the run), "
          f"bandwidth {int(sol.timing['bandwidth'])}", flush=True)
    print("step by stage (cycle counter, a compiled copy of the loop), and in floors:", flush=True)
    total = sum(stages.values())
    for name, t in stages.items():
        print(f"  {name:16s} {t * 1e6:7.2f} us  {t / total * step / floor:5.2f}", flush=True)
    print(f"P1 {result.p1.max() / 1e3:.1f} kN, P2 {result.p2.max() / 1e3:.1f} kN", flush=True)
    return (f"bench: dofs={prep.problem.track.ndof} steps={steps} step_us={step * 1e6:.1f} "
            f"floor_us={floor * 1e6:.1f} floor_ratio={step / floor:.2f} wall_s={wall:.3f} peak_mb={peak_mb:.0f}")


def step_and_floor(problem, rounds: int = 8, chunk: int = 2000) -> tuple[float, float]:
    """Seconds per step of the compiled step loop (kernel.run, ``chunk`` steps of the
    problem from its static start at a time) and per LAPACK dpbtrs solve of its
    effective stiffness (:func:`pbtrs_time`), measured in turns, ``rounds`` times each;
    the best of each: on a shared machine the least disturbed turn is the nearest to
    what the code costs, and both are measured the same way."""
    from vtirun.solver import coupled, supports

    p = problem
    nl = supports.nonlinear_springs(p.track)
    start = coupled._start_state(p, banded.factorize(p.track.stiffness), nl)
    fac = _effective_factor(p)
    args = coupled._run_structures(p, fac, nl, start)
    kernel.run(**args, step_start=0, step_stop=1)
    step = floor = np.inf
    first = 1
    for _ in range(rounds):
        stop = min(first + chunk, p.n_steps + 1)
        t0 = time.perf_counter()
        kernel.run(**args, step_start=first, step_stop=stop)
        step = min(step, (time.perf_counter() - t0) / (stop - first))
        first = stop if stop <= p.n_steps else 1
        floor = min(floor, pbtrs_time(fac, repeats=chunk, best_of=1))
    return step, floor


def _effective_factor(problem):
    nmk, tr = problem.newmark, problem.track
    return banded.factorize(nmk.effective(tr.mass, tr.damping, tr.stiffness))


def pbtrs_time(fac, repeats: int = 2000, best_of: int = 5) -> float:
    """Seconds per LAPACK dpbtrs solve with the factor ``fac`` (linalg.banded), called
    from compiled code; the best of ``best_of`` loops of ``repeats``, less the copy of
    the right-hand side each solve needs (timed alone in the same way)."""
    b = np.random.default_rng(0).normal(size=fac.n)
    x = np.empty_like(b)
    info = _pbtrs_loop(fac.ut, b, x, 1, True)
    if info != 0:
        raise RuntimeError(f"dpbtrs info {info}")
    ref = fac.solve(b[fac.iperm])[fac.perm]
    if not np.allclose(x, ref, rtol=1e-10, atol=1e-14 * np.max(np.abs(ref))):
        raise RuntimeError("dpbtrs and band_solve disagree: the factor's layout is not LAPACK's")
    best = {True: np.inf, False: np.inf}
    for _ in range(best_of):
        for solve_too in (True, False):
            t0 = time.perf_counter()
            _pbtrs_loop(fac.ut, b, x, repeats, solve_too)
            best[solve_too] = min(best[solve_too], (time.perf_counter() - t0) / repeats)
    return best[True] - best[False]


LONG_SLEEPERS, LONG_SPACING = 1000, 0.6
LONG_STEPS, LONG_DT, LONG_SPEED = 7000, 2.5e-4, 140.0 / 3.6
LONG_START = 250.0  # [m] the leading wheelset's start; the coach is 20 m long and travels 68 m


def random_irregularity(path: Path, x0: float, x1: float, seed: int = 15) -> None:
    """A random vertical irregularity of both rails from x0 to x1 [m] into the CSV
    ``path`` (x [m], left, right [mm]), every 50 mm: cosines of random phase with the
    amplitudes of the low-disturbance track PSD of ORE B176,
    S(Omega) = A Oc^2 / ((Omega^2 + Or^2)(Omega^2 + Oc^2)), over wavelengths 1-50 m."""
    a_v, o_c, o_r = 4.032e-7, 0.8246, 0.0206  # [m rad], [rad/m], [rad/m]
    rng = np.random.default_rng(seed)
    omega = np.linspace(2 * np.pi / 50.0, 2 * np.pi / 1.0, 400)
    psd = a_v * o_c**2 / ((omega**2 + o_r**2) * (omega**2 + o_c**2))
    amp = np.sqrt(2 * psd * (omega[1] - omega[0]))
    x = np.arange(x0, x1, 0.05)
    rails = [amp @ np.cos(np.outer(omega, x) + rng.uniform(0, 2 * np.pi, omega.size)[:, None]) for _ in range(2)]
    rows = "\n".join(f"{xi:.2f},{left * 1e3:.5f},{right * 1e3:.5f}" for xi, left, right in zip(x, *rails))
    path.write_text("x,left,right\n" + rows + "\n")


def scenario_long(irregularity: Path, steps: int = LONG_STEPS) -> Scenario:
    """The long case with ``steps`` steps, at the time step the checker accepts (see the
    module docstring; :func:`long_problem` sets 2.5e-4 s)."""
    primary = {"stiffness": "1.2 kN/mm", "damping": "20 kN*s/m"}
    return Scenario.model_validate({
        "name": "bench long",
        "track": {
            "rail": {"type": "60E1"},
            "sleepers": {"spacing": f"{LONG_SPACING} m", "count": LONG_SLEEPERS, "mass": "285 kg",
                         "length": "2.5 m"},
            "pads": {"vertical_stiffness": "150 kN/mm", "damping": {"viscous": "30 kN*s/m"}},
            "trackbed": {"both": {"stiffness": "80 kN/mm", "damping": {"viscous": "60 kN*s/m"}}},
            "rail_damping": {"ratios": [0.01, 0.01], "frequencies": ["100 Hz", "2000 Hz"]},
        },
        "vehicle": {
            "speed": f"{LONG_SPEED} m/s", "start": f"{LONG_START} m",
            "wheelsets": [{"x": f"{x} m", "mass": "1800 kg"} for x in (1.25, -1.25, -16.25, -18.75)],
            "bogies": [{"x": "0 m", "mass": "2600 kg", "wheelsets": [0, 1], "primary": primary},
                       {"x": "-17.5 m", "mass": "2600 kg", "wheelsets": [2, 3], "primary": primary}],
            "car_body": {"mass": "32000 kg", "secondary": {"stiffness": "0.4 kN/mm", "damping": "30 kN*s/m"}},
        },
        "excitation": {"kind": "measured", "file": str(irregularity), "columns": {"left": "left", "right": "right"},
                       "scale": 0.001},
        "solver": {"time_step": "5e-5 s", "duration": f"{steps * LONG_DT} s", "coarse_time_step": "none"},
    })


def long_problem(prep, steps: int = LONG_STEPS):
    """``prep`` (a Prepared) with the time step 2.5e-4 s and ``steps`` steps."""
    import dataclasses

    from vtirun.solver.newmark import Newmark

    return dataclasses.replace(prep, problem=dataclasses.replace(prep.problem, newmark=Newmark(LONG_DT),
                                                                   n_steps=steps))


def bench_long() -> str:
    import tempfile

    from vtirun.io import hdf5

    with tempfile.TemporaryDirectory() as tmp:
        irr = Path(tmp) / "irregularity.csv"
        random_irregularity(irr, LONG_START - 30.0, LONG_START + LONG_SPEED * LONG_STEPS * LONG_DT + 10.0)
        t0 = time.perf_counter()
        warm = scenario_long(irr, steps=20)
        prep = long_problem(prepare(warm, None, Path(tmp)), steps=20)
        hdf5.write(postprocess(warm, prep, solve(prep.problem), ""), Path(tmp) / "warm.h5")
        print(f"warm-up (loads or compiles the step loop): {time.perf_counter() - t0:.2f} s", flush=True)
        sc = scenario_long(irr)
        t0 = time.perf_counter()
        prep = long_problem(prepare(sc, None, Path(tmp)))
        t_prep = time.perf_counter() - t0
        sol = solve(prep.problem)
        t_solve = time.perf_counter() - t0 - t_prep
        result = postprocess(sc, prep, sol, "")
        t_post = time.perf_counter() - t0 - t_prep - t_solve
        hdf5.write(result, Path(tmp) / "long.h5")
        wall = time.perf_counter() - t0
    loop, p = sol.timing["loop_s"], prep.problem
    print(f"prepare {t_prep:.3f} s, static start {sol.timing['static_s']:.3f} s, setup {sol.timing['setup_s']:.3f} s, "
          f"step loop {loop:.3f} s ({loop / p.n_steps * 1e6:.0f} us/step), post-processing {t_post:.3f} s, "
          f"writing {wall - t_prep - t_solve - t_post:.3f} s", flush=True)
    return (f"bench_long: dofs={p.track.ndof} steps={p.n_steps} wall_s={wall:.2f} loop_s={loop:.2f} "
            f"outside_ratio={(wall - loop) / loop:.3f}")


def _dpbtrs():
    import ctypes

    from numba.extending import get_cython_function_address

    ptr = ctypes.c_void_p
    # dpbtrs(uplo, n, kd, nrhs, ab, ldab, b, ldb, info), every argument by reference
    return ctypes.CFUNCTYPE(None, *[ptr] * 9)(get_cython_function_address("scipy.linalg.cython_lapack", "dpbtrs"))


_DPBTRS = _dpbtrs()


@numba.njit
def _pbtrs_loop(ut, b, x, repeats, solve_too):
    """repeats times: x = b, then (solve_too) x = A^-1 x by dpbtrs on the upper band
    factor ut (n, u + 1), which is LAPACK's column-major (u + 1, n) band of U. Returns info."""
    n, ld = ut.shape
    ints = np.array([n, ld - 1, 1, ld, n, 0], np.int32)  # n, kd, nrhs, ldab, ldb, info
    uplo = np.array([85], np.uint8)  # "U"
    for _ in range(repeats):
        for i in range(n):
            x[i] = b[i]
        if solve_too:
            _DPBTRS(uplo.ctypes, ints[0:].ctypes, ints[1:].ctypes, ints[2:].ctypes, ut.ctypes, ints[3:].ctypes,
                    x.ctypes, ints[4:].ctypes, ints[5:].ctypes)
    return ints[5]


@intrinsic
def _cycles(typingctx):
    """The processor's cycle counter (llvm.readcyclecounter, rdtsc on x86), in compiled code."""
    from llvmlite import ir
    from numba.core import cgutils, types

    def codegen(context, builder, signature, args):
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(64), []),
                                            "llvm.readcyclecounter")
        return builder.call(fn, [])
    return types.int64(), codegen


STAGES = ("history force", "solve", "vehicle history", "locate wheels", "contact Newton", "advance", "observe")


@numba.njit
def _timed_steps(track, vehicle, wheels, ctl, sup, nl, c3, out, ws, step_start, step_stop, ticks):
    """kernel.run's loop for a vertical run, its stages (predict in its three parts) timed
    with the cycle counter into ticks (len(STAGES),)."""
    track, vehicle, wheels, ctl, sup = by_reference(track), by_reference(vehicle), by_reference(wheels), \
        by_reference(ctl), by_reference(sup)
    nl, c3, out, ws = by_reference(nl), by_reference(c3), by_reference(out), by_reference(ws)
    kernel._begin(track, vehicle, ctl, nl, ws)
    for step in range(step_start, step_stop):
        t0 = _cycles()
        kernel._history_terms(track, ctl.nm, ws)
        t1 = _cycles()
        kernel.band_solve(track.ut, track.urow, track.inv_diag, track.bw, ws.rhs, ws.p)
        t2 = _cycles()
        kernel._vehicle_history(vehicle, ctl.nm, c3, ws)
        t3 = _cycles()
        kernel.locate_wheels(step, track, wheels, ctl, ws)
        t4 = _cycles()
        na = kernel.contact_newton(step, track, vehicle, wheels, ctl, sup, nl, c3, out, ws)
        t5 = _cycles()
        kernel.advance(step, track, vehicle, wheels, ctl, nl, out, ws, na)
        t6 = _cycles()
        kernel.observe(step, track, vehicle, wheels, ctl, sup, nl, c3, out, ws, na)
        t7 = _cycles()
        for i, t in enumerate((t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t7 - t6)):
            ticks[i] += t


def stage_times(problem) -> dict[str, float]:
    """Seconds per step of each stage of STAGES over the problem's steps 1..n (a vertical
    run, from its static start), the cycle counter's rate taken from the same call."""
    from vtirun.solver import coupled, supports

    p = problem
    assert p.contact3d is None, "the stage profile is of the vertical step"
    nl = supports.nonlinear_springs(p.track)
    start = coupled._start_state(p, banded.factorize(p.track.stiffness), nl)
    args = coupled._run_structures(p, _effective_factor(p), nl, start)
    ticks = np.zeros(len(STAGES), np.int64)
    kernel.run(**args, step_start=0, step_stop=1)
    _timed_steps(**args, step_start=1, step_stop=2, ticks=ticks)  # compiles
    ticks[:] = 0
    c0, t0 = _cycle_count(), time.perf_counter()
    _timed_steps(**args, step_start=2, step_stop=p.n_steps + 1, ticks=ticks)
    rate = (_cycle_count() - c0) / (time.perf_counter() - t0)
    return {name: t / rate / (p.n_steps - 1) for name, t in zip(STAGES, ticks)}


@numba.njit
def _cycle_count():
    return _cycles()


if __name__ == "__main__":
    raise SystemExit(main())
