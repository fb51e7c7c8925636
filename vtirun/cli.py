"""The vtirun command line: parse, call one library function, map errors to exit codes.

Exit codes: 0 success, 1 a run failed numerically, 2 bad input (scenario or file).
"""

from __future__ import annotations

import functools
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from vtirun import __version__
from vtirun.post.run_tables import run_tables

def _mapped(func):
    """The package's two error kinds mapped to their exit codes in one place: an
    InputError exits 2 and a NumericalFailure exits 1, each with its message only."""

    @functools.wraps(func)
    def command(*args, **kwargs):
        from vtirun.errors import InputError, NumericalFailure

        try:
            return func(*args, **kwargs)
        except (InputError, NumericalFailure) as exc:
            typer.echo(f"error: {exc}" if isinstance(exc, NumericalFailure) else str(exc), err=True)
            raise typer.Exit(exc.exit_code) from None

    return command


class _App(typer.Typer):
    """Typer whose commands map the package's errors to exit codes (see :func:`_mapped`)."""

    def command(self, *args, **kwargs):
        register = super().command(*args, **kwargs)
        return lambda func: register(_mapped(func))


app = _App(add_completion=False, no_args_is_help=True, help="Railway vehicle-track interaction studies.")

ScenarioPath = Annotated[Path, typer.Argument(help="scenario YAML file", dir_okay=False)]


class Format(str, Enum):
    text = "text"
    csv = "csv"
    markdown = "markdown"


class Backend(str, Enum):
    loky = "loky"
    dask = "dask"


class Which(str, Enum):
    all = "all"
    wheels = "wheels"
    impacts = "impacts"
    sleepers = "sleepers"
    supports = "supports"
    bearers = "bearers"
    contact = "contact"


def _fail(message: str, code: int = 2):
    typer.echo(message, err=True)
    raise typer.Exit(code)


def _load(path: Path):
    from vtirun.config import load
    from vtirun.errors import ScenarioError

    try:
        return load.load(path)
    except ScenarioError as exc:
        _fail(str(exc))


def _prepared(scenario: Path, output: Path | None = None):
    """Scenario, its source and the prepared run, or exit 2; checks the output folder."""
    from vtirun.errors import ScenarioError
    from vtirun.build import prepare

    sc, source = _load(scenario)
    try:
        prep = prepare(sc, source)
    except ScenarioError as exc:
        _fail(str(exc))
    if output is not None and not output.parent.exists():
        _fail(f"{output}: folder {output.parent} does not exist")
    return sc, source, prep


def _study(result_file: Path, command: str | None = None):
    """A study's cases table and the summaries of its finished cases, or exit 2."""
    from vtirun.io import study

    t, summaries = study.read_all(result_file, command)  # RunFileError: exit 2 (see _mapped)
    if not summaries:
        _fail(f"{result_file}: no finished case")
    return t, summaries


def _render(tables, fmt: Format) -> str:
    if fmt is Format.csv:
        return "\n".join(t.to_csv() for t in tables)
    if fmt is Format.markdown:
        return "\n".join(t.to_markdown() for t in tables)
    return "\n".join(t.to_text() for t in tables)


def _tables(result, which: Which):
    return run_tables(result, None if which is Which.all else [which.value])


@app.command()
def validate(scenario: ScenarioPath):
    """Check a scenario file (schema and model checks) without running it."""

    sc, source, prep = _prepared(scenario)
    p = prep.problem
    typer.echo(f"{scenario}: valid — {p.track.ndof} track DOFs, {p.vehicle.n_dof} vehicle DOFs, "
               f"{p.vehicle.n_wheels} wheels, {p.n_steps} steps of {p.newmark.dt:g} s")


@app.command()
def simulate(
    scenario: ScenarioPath,
    output: Annotated[Path, typer.Option("-o", "--output", help="HDF5 result file", dir_okay=False)],
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
):
    """Run one scenario and write its result to HDF5."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from vtirun.io import hdf5
    from vtirun.runner import run

    sc, source, prep = _prepared(scenario, output)
    columns = (TextColumn("simulating"), BarColumn(), TextColumn("{task.percentage:>5.1f}%"),
               TimeElapsedColumn(), TimeRemainingColumn())
    with Progress(*columns, disable=quiet or not sys.stderr.isatty(), transient=True) as bar:
        task = bar.add_task("run", total=prep.problem.n_steps + 1)
        result = run(sc, prep, scenario.read_text(), lambda done, total: bar.update(task, completed=done))
    hdf5.write(result, output)
    t = result.timing
    typer.echo(f"wrote {output}: {prep.problem.n_steps} steps, {int(t['ndof'])} DOFs, "
               f"step loop {t['loop_s']:.2f} s")


@app.command()
def summary(
    run: Annotated[Path, typer.Argument(help="HDF5 result of `vtirun simulate`", dir_okay=False)],
    table: Annotated[Which, typer.Option(help="which table")] = Which.all,
    fmt: Annotated[Format, typer.Option("--format", help="output format")] = Format.text,
):
    """Print P1/P2 per wheel and the sleeper-end maxima of a run."""
    from vtirun.io import hdf5

    result = hdf5.read_run_summary(run, "summary")  # RunFileError: exit 2 with its message (see _mapped)
    typer.echo(f"{result.name}\n" if fmt is Format.text else "", nl=False)
    typer.echo(_render(_tables(result, table), fmt))


#: cases `vtirun sweep --list` expands without --yes even above confirm_above (about a second)
LIST_WITHOUT_YES = 1000


@app.command()
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="sweep YAML file", dir_okay=False)],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="HDF5 study file", dir_okay=False)] = None,
    jobs: Annotated[int, typer.Option("-j", "--jobs", min=1, help="parallel worker processes")] = 1,
    backend: Annotated[Backend, typer.Option(help="loky (this machine) or dask")] = "loky",
    scheduler: Annotated[str | None, typer.Option(help="dask scheduler address; none starts a local cluster")] = None,
    list_: Annotated[bool, typer.Option("--list", help="print the cases and stop")] = False,
    yes: Annotated[bool, typer.Option("--yes", help="run even a sweep larger than its confirm_above")] = False,
    fmt: Annotated[Format, typer.Option("--format", help="format of --list")] = Format.text,
):
    """Expand a sweep into cases and run them in parallel into one study file (resumable)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
        TimeRemainingColumn

    from vtirun.errors import ScenarioError
    from vtirun.post.table import Table
    from vtirun.sweep.execute import cases_of, load_sweep, run_sweep
    from vtirun.sweep.expand import count_cases

    try:
        ls = load_sweep(sweep_file)
        # confirm_above before the sweep is expanded: a 10^7-case grid is refused at once
        # (--list shows up to LIST_WITHOUT_YES cases without --yes)
        n_cases = count_cases(ls.sweep, ls.source)
        if n_cases > max(ls.sweep.confirm_above, LIST_WITHOUT_YES if list_ else 0) and not yes:
            most = max(ls.sweep.confirm_above, LIST_WITHOUT_YES) if list_ else ls.sweep.confirm_above
            _fail(f"{sweep_file}: {n_cases:,} cases is more than {'--list shows' if list_ else 'confirm_above ='} "
                  f"{most}{' without --yes' if list_ else ''}; add --yes to {'list' if list_ else 'run'} them")
        cases = cases_of(ls)
    except ScenarioError as exc:
        _fail(str(exc))
    if list_:
        cols = {"case": [c.id for c in cases]}
        for label in ls.labels:
            cols[label] = [str(c.params.get(label, "")) for c in cases]
        import numpy as np

        table = Table(f"{len(cases)} cases of {ls.sweep.name}",
                      {k: np.array(v, dtype=object) for k, v in cols.items()}, {}, {})
        typer.echo(_render([table], fmt))
        return
    if output is None:
        _fail("give the study file with -o/--output (or --list to only print the cases)")
    if len(cases) > ls.sweep.confirm_above and not yes:
        _fail(f"{sweep_file}: {len(cases)} cases is more than confirm_above = {ls.sweep.confirm_above}; "
              "add --yes to run them")
    if not output.parent.exists():
        _fail(f"{output}: folder {output.parent} does not exist")
    columns = (TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn())
    with Progress(*columns, disable=not sys.stderr.isatty(), transient=True) as bar:
        task = bar.add_task("cases", total=len(cases))
        try:
            report = run_sweep(ls, cases, output, jobs=jobs, backend=backend.value, scheduler=scheduler,
                               progress=lambda done, total: bar.update(task, completed=done))
        except KeyboardInterrupt:
            typer.echo(f"interrupted: the finished cases are in {output}; run the same command again to resume",
                       err=True)
            raise typer.Exit(130) from None
    typer.echo(f"{output}: {report.total} cases, {report.skipped} already done, {report.ran} run, "
               f"{len(report.failed)} failed")
    for cid, err in report.failed:
        typer.echo(f"case {cid} failed: {err}", err=True)
    if report.failed:
        raise typer.Exit(1)


@app.command()
def settle(
    scenario: ScenarioPath,
    output: Annotated[Path, typer.Option("-o", "--output", help="HDF5 settlement file", dir_okay=False)],
):
    """Long-term settlement: VTI runs and settlement blocks until the target tonnage or time."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from vtirun.io import hdf5
    from vtirun.settle import settle as run_settle
    from vtirun.solver.static import ContactFailure

    sc, source = _load(scenario)
    if sc.settlement is None or sc.settlement.long_term is None:
        _fail(f"{scenario}: settlement.long_term: missing; the long-term loop needs settlement laws, "
              "traffic and a long_term block")
    sc, source, prep = _prepared(scenario, output)
    text = scenario.read_text()
    columns = (TextColumn("settling"), BarColumn(), TextColumn("{task.percentage:>5.1f}% of the target"),
               TimeElapsedColumn())
    with Progress(*columns, disable=not sys.stderr.isatty(), transient=True) as bar:
        task = bar.add_task("settle", total=1.0)
        try:
            res = run_settle(sc, prep, text, progress=lambda n, total: bar.update(task, completed=n / total))
        except (RuntimeError, ContactFailure) as exc:
            _fail(f"{scenario}: {exc}", code=1)
    hdf5.write_settle(res, text, output)
    last = res.blocks[-1]
    typer.echo(f"wrote {output}: {len(res.blocks)} blocks, {last.passes + last.d_passes:.3g} passes, "
               f"largest settlement {last.settlement.max() * 1e3:.3g} mm ({res.law})")


class Rail(str, Enum):
    left = "left"
    right = "right"


@app.command()
def receptance(
    scenario: ScenarioPath,
    at: Annotated[float, typer.Option("--at", help="load position x [m]")],
    rail: Annotated[Rail, typer.Option(help="loaded rail")] = Rail.left,
    cross: Annotated[bool, typer.Option("--cross", help="read the other rail (cross receptance)")] = False,
    fmin: Annotated[float, typer.Option(help="[Hz]", min=0)] = 0.0,
    fmax: Annotated[float, typer.Option(help="[Hz]", min=0)] = 2000.0,
    df: Annotated[float, typer.Option(help="[Hz]", min=1e-6)] = 1.0,
    output: Annotated[Path | None, typer.Option("-o", "--output", help="HDF5 file for the curve and modes")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Track receptance and mobility at a point, its peaks (Table 5.2) and the track's first
    and pinned-pinned modes."""
    import numpy as np

    from vtirun.io import hdf5
    from vtirun.model import modes
    from vtirun.model import receptance as rc
    from vtirun.post.table import Table
    from vtirun.build.track import RAIL

    from vtirun import limits

    for name, value in (("--fmin", fmin), ("--fmax", fmax), ("--df", df), ("--at", at)):
        if not np.isfinite(value):
            _fail(f"{name} {value}: give a finite number")
    if fmax <= fmin:
        _fail("--fmax must be above --fmin")
    sc, _, prep = _prepared(scenario)
    tr = prep.problem.track
    if not tr.nodes_x[0] <= at <= tr.nodes_x[-1]:
        _fail(f"--at {at}: outside the rails ({tr.nodes_x[0]:.3f} to {tr.nodes_x[-1]:.3f} m)")
    n_freqs, most = (fmax - fmin) / df + 1, limits.get("frequencies", sc.limits)
    if not n_freqs <= most:
        _fail(f"--fmin {fmin:g} --fmax {fmax:g} --df {df:g}: {n_freqs:.4g} frequencies, more than the limit of "
              f"{most:.4g} ({limits.how_to_raise('frequencies')})")
    freqs = np.arange(fmin, fmax + 0.5 * df, df)
    r = RAIL[rail.value]
    h = rc.receptance(tr, at, freqs, (r,), response=(1 - r if cross else r, at))
    mag = np.abs(h)
    found = rc.peaks(freqs, mag)
    sec = tr.sections
    spacing = float(np.median(np.diff(tr.sleeper_x)))
    ei, kga = sec.e[r, 0] * sec.i_vertical[r, 0], sec.shear_factor[r, 0] * sec.g[r, 0] * sec.area[r, 0]
    rho_i = sec.mass[r, 0] / sec.area[r, 0] * sec.i_vertical[r, 0]
    f_eb = modes.pinned_pinned_euler(ei, sec.mass[r, 0], spacing)
    f_t = modes.pinned_pinned_timoshenko(ei, kga, sec.mass[r, 0], rho_i, spacing)
    f1, shape1 = modes.first_track_mode(tr)
    fpp, shape_pp = modes.pinned_pinned_mode(tr, 0.5 * (f_eb + f_t))
    kind = "cross" if cross else "direct"
    rows = [(f"magnitude at {freqs[0]:g} Hz", freqs[0], mag[0])]
    rows += [(f"peak {i + 1}", p.frequency, p.magnitude) for i, p in enumerate(found)]
    rows += [("first track mode", f1, np.nan), ("pinned-pinned mode", fpp, np.nan),
             ("pinned-pinned, Euler-Bernoulli", f_eb, np.nan), ("pinned-pinned, Timoshenko", f_t, np.nan)]
    table = Table(f"{kind.capitalize()} receptance, {rail.value} rail at x = {at:g} m",
                  {"what": np.array([r_[0] for r_ in rows], dtype=object),
                   "frequency": np.array([r_[1] for r_ in rows]), "magnitude": np.array([r_[2] for r_ in rows])},
                  {"frequency": "Hz", "magnitude": "1e-9 m/N"}, {"magnitude": 1e9})
    typer.echo(_render([table], fmt))
    if output is not None:
        hdf5.write_receptance(output, freqs, h, kind, rail.value, at,
                              {"first_track": (f1, shape1), "pinned_pinned": (fpp, shape_pp)})


@app.command()
def stiffness(
    scenario: ScenarioPath,
    reference: Annotated[float | None, typer.Option(help="normalise to the stiffness at this x [m] "
                                                    "(default: the sixth sleeper)")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Static track stiffness per rail at every sleeper and mid-bay, normalised (Fig. 5.8)."""
    import numpy as np

    from vtirun.model.receptance import static_stiffness
    from vtirun.post.table import Table

    tr = _prepared(scenario)[2].problem.track
    xs = np.sort(np.concatenate([tr.sleeper_x, 0.5 * (tr.sleeper_x[1:] + tr.sleeper_x[:-1])]))
    ref = tr.sleeper_x[min(5, tr.sleeper_x.size - 1)] if reference is None else reference
    if not tr.sleeper_x[0] <= ref <= tr.sleeper_x[-1]:
        _fail(f"--reference {ref}: outside the sleepers ({tr.sleeper_x[0]:.3f} to {tr.sleeper_x[-1]:.3f} m)")
    cols = {"x": xs, "where": np.array(["sleeper" if x in set(tr.sleeper_x) else "mid-bay" for x in xs],
                                       dtype=object)}
    units, scale = {"x": "m"}, {}
    for r, name in ((0, "left"), (1, "right")):
        k = static_stiffness(tr, r, np.append(xs, ref))
        cols[f"{name} k"], units[f"{name} k"], scale[f"{name} k"] = k[:-1], "kN/mm", 1e-6
        cols[f"{name} k/k_ref"] = k[:-1] / k[-1]
    typer.echo(_render([Table(f"Static track stiffness, normalised at x = {ref:g} m", cols, units, scale)], fmt))


class PlotKind(str, Enum):
    force = "force"
    spectrum = "spectrum"
    trajectory = "trajectory"
    displacement = "displacement"
    ballast = "ballast"
    stiffness = "stiffness"
    settlement = "settlement"
    receptance = "receptance"
    study = "study"


def _laws_and_traffic(result_file: Path, summary, laws: list[str] | None, case: str | None = None):
    """Laws (LawUse) and traffic for settlement output: --law, else the stored scenario's block."""
    from vtirun.config import load
    from vtirun.errors import ScenarioError
    from vtirun.config.schema import Law
    from vtirun.io import hdf5
    from vtirun.post import settlement_table as st
    from vtirun.settlement.laws import UnknownLawError
    from vtirun.settlement.rates import resolve
    from vtirun.settlement.traffic import combine

    try:
        block = load.loads(hdf5.scenario_text(result_file, case), str(result_file))[0].settlement
    except ScenarioError:  # a stored scenario this version no longer accepts: no block
        block = None
    specs = [Law(name=n) for n in laws] if laws else (block.laws if block else None)
    try:
        uses = resolve(specs) if specs else None
        traffic = combine(block.traffic, st.axle_load(summary)) if block else None
    except (UnknownLawError, ValueError) as exc:
        _fail(f"{result_file}: {exc.args[0] if exc.args else exc}")
    return uses, traffic


@app.command()
def plot(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run, study, settle or receptance file", dir_okay=False)],
    what: Annotated[PlotKind, typer.Argument(help="what to plot")],
    output: Annotated[Path, typer.Option("-o", "--output", help="PNG file", dir_okay=False)],
    wheel: Annotated[int, typer.Option(help="wheel index (force, spectrum, trajectory)", min=0)] = 0,
    law: Annotated[list[str] | None, typer.Option("--law", help="settlement law (repeatable)")] = None,
    case: Annotated[str | None, typer.Option(help="a study's case id (summary plots)")] = None,
    x: Annotated[str | None, typer.Option("--x", help="study: the swept parameter on the x axis")] = None,
    y: Annotated[str, typer.Option("--y", help="study: the per-case quantity")] = "P2",
    group: Annotated[str | None, typer.Option(help="study: one line per value of this parameter")] = None,
):
    """Plot a result: forces, spectra, trajectories, envelopes, settlement, receptance, studies."""
    import numpy as np

    from vtirun.io import hdf5, study
    from vtirun.post import plots
    from vtirun.post.cases import METRICS
    from vtirun.post.settlement_table import rates

    if not output.parent.exists():
        _fail(f"{output}: folder {output.parent} does not exist")
    # every reader raises RunFileError (exit 2, one message: what the file is and what this plot reads)
    command = f"plot FILE {what.value}"
    if what in (PlotKind.force, PlotKind.spectrum, PlotKind.trajectory):
        r = hdf5.read(result_file, command)
        if wheel >= r.wheel_rail.size:
            _fail(f"--wheel {wheel}: the run has wheels 0 to {r.wheel_rail.size - 1}")
        {"force": plots.contact_force, "spectrum": plots.spectrum, "trajectory": plots.trajectory}[
            what.value](r, wheel, output)
    elif what is PlotKind.receptance:
        rec = hdf5.read_receptance(result_file, command)
        label = f"{rec['kind']}, {rec['rail']} rail at x = {rec['x']:g} m"
        plots.receptance_curve(rec["frequency"], rec["magnitude"], label, output)
    elif what is PlotKind.study:
        t, summaries = study.read_all(result_file, command)
        if x not in t.params or y not in METRICS or (group is not None and group not in t.params):
            _fail(f"{result_file}: give --x and --group among {', '.join(t.params)}, --y among "
                  f"{', '.join(METRICS)}")
        ok = [n for n, (i, st_) in enumerate(zip(t.ids, t.status)) if st_ == "ok"]
        fn, unit, k = METRICS[y]
        xs = np.array([t.values[x][n] for n in ok])
        ys = np.array([fn(summaries[t.ids[n]]) * k for n in ok])
        groups = None
        if group:
            labels = np.array([t.params[group][n] for n in ok])
            groups = {g: labels == g for g in sorted(set(labels))}
        plots.study_quantity(xs, ys, f"{x} [SI]", f"{y} [{unit}]", f"{t.ids and result_file.name}: {y}",
                             output, groups)
    else:
        found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.SETTLE_FORMAT, hdf5.STUDY_FORMAT), command)
        if found == hdf5.STUDY_FORMAT and not case:
            _fail(f"{result_file}: a study file; give the case to plot with --case ID "
                  f"(`vtirun study info {result_file}` lists them)")
        if found != hdf5.STUDY_FORMAT and case:
            _fail(f"{result_file}: --case {case}: only a study file has cases, this is a "
                  f"{'run' if found == hdf5.FORMAT else 'settlement'} file")
        summary = study.read_case(result_file, case, command) if case else hdf5.read_run_summary(result_file, command)
        if what is PlotKind.displacement:
            plots.sleeper_displacement(summary, output)
        elif what is PlotKind.ballast:
            plots.ballast(summary, output)
        elif what is PlotKind.stiffness:
            plots.trackbed_stiffness(summary, output)
        else:
            uses, traffic = _laws_and_traffic(result_file, summary, law, case)
            if not uses:
                _fail(f"{result_file}: the run has no settlement laws (no settlement block in its scenario); "
                      "give --law NAME")
            kind = "per_100_days" if traffic else "per_1e6_passes"
            plots.settlement(summary, {u.label: rates(summary, u, traffic)[kind] for u in uses},
                             kind.replace("_", " "), output)
    typer.echo(f"wrote {output}")


@app.command()
def report(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run or study file", dir_okay=False)],
    output: Annotated[Path, typer.Option("-o", "--output", help="report folder (index.html is written there)",
                                         file_okay=False)],
):
    """A self-contained HTML page with the scenario, the summary tables and the plots."""
    import numpy as np

    from vtirun.io import hdf5
    from vtirun.io.report_file import write_report
    from vtirun.post import plots
    from vtirun.post import report as rp
    from vtirun.post import settlement_table as st
    from vtirun.post.cases import forces_table

    found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.STUDY_FORMAT), "report")
    run = hdf5.read(result_file, "report") if found == hdf5.FORMAT else None
    if run is not None:
        s = run.summary()
        uses, traffic = _laws_and_traffic(result_file, s, None)
        tables = run_tables(s, ["wheels", "impacts", "sleepers"])
        wheels = sorted(set(run.impact_wheel.tolist())) or [0]
        figs = [rp.png_data(lambda f, w=w: plots.contact_force(run, w, f)) for w in wheels]
        figs += [rp.png_data(lambda f: plots.trajectory(run, wheels[0], f)),
                 rp.png_data(lambda f: plots.spectrum(run, wheels[0], f)),
                 rp.png_data(lambda f: plots.sleeper_displacement(s, f)),
                 rp.png_data(lambda f: plots.ballast(s, f)), rp.png_data(lambda f: plots.trackbed_stiffness(s, f))]
        sections = [("Forces", [rp.table_html(t) for t in tables[:2]] + figs[:len(wheels) + 2]),
                    ("Sleepers and trackbed", figs[len(wheels) + 2:] + [rp.table_html(tables[2])])]
        if uses:
            kind = "per_100_days" if traffic else "per_1e6_passes"
            sections.append(("Settlement", [
                rp.png_data(lambda f: plots.settlement(s, {u.label: st.rates(s, u, traffic)[kind] for u in uses},
                                                       kind.replace("_", " "), f)),
                rp.table_html(st.run_table(s, uses, traffic))]))
        page = rp.page(f"vtirun report: {run.name}", sections, run.scenario_yaml)
    else:
        t, summaries = _study(result_file, "report")
        ok = [n for n, s_ in enumerate(t.status) if s_ == "ok"]
        first = next(iter(t.params), None)
        items = [rp.table_html(forces_table(t.ids, t.status, t.params, summaries))]
        if first is not None and np.all(np.isfinite([t.values[first][n] for n in ok])):
            xs = np.array([t.values[first][n] for n in ok])
            for metric, unit, fn, k in (("P2", "kN", lambda s_: np.nanmax(s_.p2) if s_.p2.size else np.nan, 1e-3),
                                        ("max ballast force", "kN",
                                         lambda s_: s_.envelopes["max_ballast_force"].max(), 1e-3)):
                ys = np.array([fn(summaries[t.ids[n]]) * k for n in ok])
                if np.any(np.isfinite(ys)):
                    items.append(rp.png_data(lambda f, ys=ys, metric=metric, unit=unit: plots.study_quantity(
                        xs, ys, f"{first} [SI]", f"{metric} [{unit}]", f"{metric} against {first}", f)))
        sample = next(iter(summaries))
        uses, traffic = _laws_and_traffic(result_file, summaries[sample], None, sample)
        if uses:
            items.append(rp.table_html(st.study_table(t.ids, t.status, t.params, summaries, uses, traffic)))
        page = rp.page(f"vtirun study report: {result_file.name}", [("Cases", items)],
                       hdf5.scenario_text(result_file, sample))
    typer.echo(f"wrote {write_report(output, page)}")


calibrate_app = _App(no_args_is_help=True, help="Calibrate the model against measurements.")
app.add_typer(calibrate_app, name="calibrate")


class CalMethod(str, Enum):
    thesis = "thesis"
    lsq = "lsq"


@calibrate_app.command("trackbed")
def calibrate_trackbed(
    scenario: ScenarioPath,
    measured: Annotated[Path, typer.Option(help="CSV: sleeper, side (cess|6ft), displacement", dir_okay=False)],
    output: Annotated[Path, typer.Option("-o", "--output", help="calibrated scenario YAML", dir_okay=False)],
    method: Annotated[CalMethod, typer.Option(help="thesis (§6.3.1) or lsq (least squares)")] = CalMethod.thesis,
    unit: Annotated[str, typer.Option(help="unit of the measured displacements")] = "mm",
    threshold: Annotated[float, typer.Option(help="thesis method: stop below this mean |difference|")] = 0.07,
    max_iter: Annotated[int, typer.Option(help="thesis method: most simulations", min=1)] = 20,
    smooth: Annotated[float, typer.Option(help="lsq: weight of the smoothness penalty", min=0)] = 0.0,
    history: Annotated[Path | None, typer.Option(help="CSV of stiffness and difference per end per iteration",
                                                 dir_okay=False)] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Trackbed stiffness per sleeper end from measured peak displacements."""
    import numpy as np

    from vtirun.calibrate import trackbed as tb
    from vtirun.calibrate.run import calibrated_yaml, trackbed_model
    from vtirun.errors import ScenarioError
    from vtirun.io.measured import SIDES, read_per_end
    from vtirun.io.text import write_text
    from vtirun.post.table import Table
    from vtirun.units import to_si

    sc, source = _load(scenario)
    try:
        scale = to_si(f"1 {unit}", "m")
    except ValueError as exc:
        _fail(f"--unit {unit}: {exc}")
    for p in (output, history):
        if p is not None and not p.parent.exists():
            _fail(f"{p}: folder {p.parent} does not exist")
    try:
        model = trackbed_model(sc, source)
        data = read_per_end(measured, "displacement", scale, model.x.size // 2, allow_zero=False)
    except ScenarioError as exc:
        _fail(str(exc))
    idx = model.end_index(data.sleeper, data.side)

    def show(it):
        typer.echo(f"simulation {show.n}: mean |difference| {it.objective * 100:.2f}%", err=True)
        show.n += 1
    show.n = 1
    if method is CalMethod.thesis:
        res = tb.thesis_method(model.simulate, idx, data.value, model.k0, model.x, threshold, max_iter, show)
    else:
        res = tb.least_squares_method(model.simulate, idx, data.value, model.k0, model.x, smoothness=smooth,
                                      progress=show)
    final = (res.simulated[idx] - data.value) / data.value
    note = (f"Trackbed calibrated by vtirun ({method.value}) against {measured.name}: mean |difference| "
            f"{np.mean(np.abs(final)) * 100:.2f}%.")
    write_text(output, calibrated_yaml(source.data, model, res.stiffness, note))
    if history is not None:
        cols = {"iteration": [], "sleeper": [], "side": [], "stiffness_kN_per_mm": [], "difference": []}
        for n, it in enumerate(res.history):
            for j, e in enumerate(idx):
                cols["iteration"].append(n)
                cols["sleeper"].append(int(data.sleeper[j]))
                cols["side"].append(SIDES[int(data.side[j])])
                cols["stiffness_kN_per_mm"].append(it.stiffness[e] / 1e6)
                cols["difference"].append(it.difference[j])
        write_text(history, Table("history", {k: np.array(v, dtype=object if k == "side" else float)
                                              for k, v in cols.items()}, {}, {}).to_csv())
    table = Table(f"Measured and simulated displacement after calibration ({method.value}), "
                  f"mean |difference| {np.mean(np.abs(final)) * 100:.2f}%",
                  {"sleeper": data.sleeper, "side": np.array([SIDES[s_] for s_ in data.side], dtype=object),
                   "measured": data.value, "simulated": res.simulated[idx], "difference": final * 100,
                   "k_start": model.k0[idx], "k_calibrated": res.stiffness[idx]},
                  {"measured": "mm", "simulated": "mm", "difference": "%", "k_start": "kN/mm", "k_calibrated": "kN/mm"},
                  {"measured": 1e3, "simulated": 1e3, "k_start": 1e-6, "k_calibrated": 1e-6})
    typer.echo(_render([table], fmt))
    typer.echo(f"wrote {output}", err=True)


@calibrate_app.command("settlement")
def calibrate_settlement(
    run_file: Annotated[Path, typer.Argument(help="HDF5 run (or settle) file: the regressors", dir_okay=False)],
    observed: Annotated[Path, typer.Option(help="CSV: sleeper, side (cess|6ft), rate (mm per 100 days)",
                                           dir_okay=False)],
    law: Annotated[str, typer.Option(help="law name")],
    output: Annotated[Path, typer.Option("-o", "--output", help="law block YAML", dir_okay=False)],
    fit: Annotated[list[str] | None, typer.Option("--fit", help="coefficient to fit (repeatable); "
                                                  "default: the law's numeric coefficients")] = None,
    passes_per_day: Annotated[float | None, typer.Option(help="axle passes per day, if the run's scenario "
                                                         "has no traffic", min=0)] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Fit a settlement law's coefficients to observed rates per sleeper end."""
    import numpy as np
    import yaml

    from vtirun.calibrate.settlement import fit_law
    from vtirun.errors import ScenarioError
    from vtirun.io import hdf5
    from vtirun.io.measured import SIDES, read_per_end
    from vtirun.io.text import write_text
    from vtirun.post.settlement_table import axle_load
    from vtirun.post.table import Table
    from vtirun.settlement.laws import UnknownLawError
    from vtirun.settlement.laws import law as find_law

    summary = hdf5.read_run_summary(run_file, "calibrate settlement")  # RunFileError: exit 2 (see _mapped)
    try:
        info = find_law(law)
    except UnknownLawError as exc:
        _fail(f"--law: {exc.args[0]}")
    _, traffic = _laws_and_traffic(run_file, summary, [law])
    per_day = passes_per_day if passes_per_day is not None else (traffic.passes_per_day if traffic else None)
    if not per_day:
        _fail(f"{run_file}: its scenario has no traffic; give --passes-per-day")
    try:
        # a recorded level can rise (heave, noise): rates may be negative
        obs = read_per_end(observed, "rate", 1e-3, summary.sleeper_x.size, allow_negative=True)
    except ScenarioError as exc:
        _fail(str(exc))
    rail = obs.side if summary.six_foot_side == "right" else 1 - obs.side
    idx = 2 * obs.sleeper + rail
    ends = {k: v[idx] for k, v in summary.envelopes.items()}
    skip = {"contact_area", "ballast_depth", "sleeper_spacing", "rail_bending_stiffness", "b", "exponents"}
    names = fit or [c for c, v in info.defaults.items() if isinstance(v, (int, float)) and c not in skip]
    if not names:
        _fail(f"--law {law}: no coefficient to fit; name them with --fit")
    try:
        res = fit_law(info, law, ends, axle_load(summary), 100 * per_day, obs.value, names)
    except ValueError as exc:
        _fail(f"{observed}: {exc}")
    block = {"laws": [{"name": law, "coefficients": {k: float(f"{v:.6g}") for k, v in res.coefficients.items()}}]}
    header = (f"# {law} fitted by vtirun to {observed.name} with the outputs of {run_file.name}: "
              f"R2 = {res.r2:.4f}, RMSE = {res.rmse * 1e3:.4g} mm per 100 days\n")
    write_text(output, header + yaml.safe_dump(block, sort_keys=False))
    coeffs = Table(f"{law}: fitted coefficients (95% confidence), R2 = {res.r2:.4f}, "
                   f"RMSE = {res.rmse * 1e3:.4g} mm per 100 days",
                   {"coefficient": np.array(names, dtype=object), "value": np.array([res.coefficients[c] for c in names]),
                    "minus": np.array([res.coefficients[c] - res.half_width[c] for c in names]),
                    "plus": np.array([res.coefficients[c] + res.half_width[c] for c in names])}, {}, {})
    resid = Table("Observed and fitted settlement per 100 days",
                  {"sleeper": obs.sleeper, "side": np.array([SIDES[s_] for s_ in obs.side], dtype=object),
                   "observed": obs.value, "fitted": res.predicted, "residual": res.residuals},
                  {"observed": "mm", "fitted": "mm", "residual": "mm"},
                  {"observed": 1e3, "fitted": 1e3, "residual": 1e3})
    typer.echo(_render([coeffs, resid], fmt))


@calibrate_app.command("rates")
def calibrate_rates(
    early: Annotated[Path, typer.Argument(help="first top-level recording CSV: x [m], cess, 6ft", dir_okay=False)],
    late: Annotated[Path, typer.Argument(help="second recording, same columns", dir_okay=False)],
    scenario: Annotated[Path, typer.Option(help="scenario whose sleepers the rates are aligned to", dir_okay=False)],
    days: Annotated[float, typer.Option(help="days between the two recordings", min=0)],
    output: Annotated[Path, typer.Option("-o", "--output", help="rates CSV (sleeper, side, rate)", dir_okay=False)],
    positive: Annotated[str, typer.Option(help="'up' if the recordings are levels (a fall is settlement), "
                                          "'down' if they are settlements")] = "up",
):
    """Settlement per 100 days per sleeper end from two track-recording runs (§6.1.3)."""
    import numpy as np

    from vtirun.calibrate.settlement import rates_from_recordings
    from vtirun.io.measured import read_recording
    from vtirun.io.text import write_text
    from vtirun.build.track import sleeper_positions

    if positive not in ("up", "down"):
        _fail("--positive: give up or down")
    sc, _ = _load(scenario)
    xs = sleeper_positions(sc.track.sleepers)
    xa, ca, sa = read_recording(early)
    xb, cb, sb = read_recording(late)
    try:
        rates = [rates_from_recordings(xa, a, xb, b, days, xs, positive == "up") for a, b in ((ca, cb), (sa, sb))]
    except ValueError as exc:
        _fail(f"--days: {exc}")
    lines = [f"# settlement per 100 days from {early.name} and {late.name}, {days:g} days apart",
             "sleeper,side,rate"]
    for side, r in zip(("cess", "6ft"), rates):
        lines += [f"{i},{side},{v:.6g}" for i, v in enumerate(r) if np.isfinite(v)]
    if len(lines) == 2:
        _fail(f"{early}: the recordings do not cover any sleeper of {scenario}")
    write_text(output, "\n".join(lines) + "\n")
    typer.echo(f"wrote {output}: {len(lines) - 2} sleeper ends")


@app.command()
def bearer(
    study_file: Annotated[Path, typer.Argument(help="bearer study YAML", dir_okay=False)],
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Static 2-D bearer on its trackbed under rail-seat loads (Table 6.2 cases) and its modes."""
    import numpy as np
    import pydantic

    from vtirun.config.bearer_schema import BearerStudy
    from vtirun.errors import ScenarioError
    from vtirun.config.errors import from_validation_error
    from vtirun.config.yamlsource import load_yaml
    from vtirun.model import bearer as br
    from vtirun.post.table import Table

    try:
        source = load_yaml(study_file)
        st_ = BearerStudy.model_validate(source.data)
    except ScenarioError as exc:
        _fail(str(exc))
    except pydantic.ValidationError as exc:
        _fail(str(from_validation_error(exc, source, model=BearerStudy)))
    b = br.Bearer(**st_.bearer.model_dump())
    m = br.mesh(b, st_.elements)
    seats = st_.seats
    rows = []
    for c in st_.cases:
        if isinstance(c.support, str) and c.support not in br.PATTERNS:
            _fail(f"{study_file}: case {c.name!r}: unknown support pattern {c.support!r} "
                  f"(known: {', '.join(br.PATTERNS)})")
        pattern = c.support
        modulus = (br.pattern_modulus(st_.modulus, pattern, (seats[0], seats[-1]), st_.seat_width)
                   if len(seats) == 2 else st_.modulus)
        k = br.support_springs(m.y, modulus, b.length)
        try:
            res = br.static(b, k, list(zip(seats, c.loads)), st_.elements, st_.tensionless)
        except (RuntimeError, np.linalg.LinAlgError) as exc:
            _fail(f"{study_file}: case {c.name!r}: {exc}", code=1)
        at = lambda y: float(np.interp(y, res.y, res.deflection))  # noqa: E731
        stress = np.abs(res.moment).max() * b.height / 2 / b.i
        rows.append((c.name, str(c.support), at(0.0), *[at(s_) for s_ in seats], at(b.length / 2), at(b.length),
                     float(res.moment.max()), float(res.moment.min()), stress, int(res.lifted.sum())))
    seat_cols = [f"seat {i + 1}" for i in range(len(seats))]
    names = ["case", "support", "left end", *seat_cols, "centre", "right end", "max moment", "min moment",
             "max stress", "lifted nodes"]
    cols = {n: np.array([r[j] for r in rows], dtype=object if j < 2 else float) for j, n in enumerate(names)}
    disp = ["left end", *seat_cols, "centre", "right end"]
    units = {**{d: "mm" for d in disp}, "max moment": "kN m", "min moment": "kN m", "max stress": "MPa"}
    scale = {**{d: 1e3 for d in disp}, "max moment": 1e-3, "min moment": 1e-3, "max stress": 1e-6}
    f = br.modes(b, 4, st_.elements)
    modes_t = Table(f"Free-free bending frequencies of the {b.length:g} m bearer",
                    {"mode": np.arange(1, f.size + 1), "frequency": f}, {"frequency": "Hz"}, {})
    typer.echo(_render([Table(f"{st_.name}: displacement (down) and bending moment (sagging +)", cols, units,
                              scale), modes_t], fmt))


study_app = _App(no_args_is_help=True, help="Inspect study files.")
app.add_typer(study_app, name="study")


@study_app.command("info")
def study_info(
    study_file: Annotated[Path, typer.Argument(help="HDF5 study file", dir_okay=False)],
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """List the cases of a study with their status and parameters."""
    import numpy as np

    from vtirun.io import study
    from vtirun.post.table import Table

    t = study.read_cases(study_file, "study info")  # RunFileError: exit 2 (see _mapped)
    cols = {"case": np.array(t.ids, dtype=object), "status": np.array(t.status, dtype=object)}
    cols.update({k: np.array(v, dtype=object) for k, v in t.params.items()})
    cols["run_time"] = t.run_time
    cols["error"] = np.array(t.error, dtype=object)
    n_ok = sum(s == "ok" for s in t.status)
    typer.echo(_render([Table(f"{study_file}: {len(t.ids)} cases, {n_ok} ok", cols, {"run_time": "s"}, {})], fmt))


table_app = _App(no_args_is_help=True, help="Tables of a run or a study.")
app.add_typer(table_app, name="table")


@table_app.command("forces")
def table_forces(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run or study file", dir_okay=False)],
    by: Annotated[list[str] | None, typer.Option("--by", help="pivot a study by this parameter")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """P1, P2 and peak forces: per wheel for a run, per case (or pivoted) for a study."""
    from vtirun.io import hdf5, study
    from vtirun.post.cases import forces_table

    command = "table forces"
    found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.SETTLE_FORMAT, hdf5.STUDY_FORMAT), command)
    if found != hdf5.STUDY_FORMAT:
        summary = hdf5.read_run_summary(result_file, command)
        typer.echo(_render(run_tables(summary, ["wheels", "impacts"]), fmt))
        return
    t, summaries = study.read_all(result_file, command)
    unknown = [p for p in by or [] if p not in t.params]
    if unknown:
        _fail(f"{result_file}: no swept parameter {unknown[0]!r}; the parameters are {', '.join(t.params)}")
    typer.echo(_render([forces_table(t.ids, t.status, t.params, summaries, by)], fmt))


@table_app.command("settlement")
def table_settlement(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run or study file", dir_okay=False)],
    law: Annotated[list[str] | None, typer.Option("--law", help="law name (repeatable); default: "
                                                  "the scenario's laws, else the VTI-driven library laws")] = None,
    by: Annotated[list[str] | None, typer.Option("--by", help="pivot a study by this parameter")] = None,
    sleeper: Annotated[int | None, typer.Option("--sleeper", min=0, help="a study: values at this sleeper "
                                                "instead of statistics along the panel")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Settlement of a fresh track per sleeper end (run) or along the panel per case (study)."""
    from vtirun.config import load
    from vtirun.errors import ScenarioError
    from vtirun.config.schema import Law
    from vtirun.io import hdf5
    from vtirun.post import settlement_table as st
    from vtirun.settlement.laws import UnknownLawError
    from vtirun.settlement.rates import resolve
    from vtirun.settlement.traffic import combine

    command = "table settlement"
    found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.SETTLE_FORMAT, hdf5.STUDY_FORMAT), command)
    if found != hdf5.STUDY_FORMAT:
        summary = hdf5.read_run_summary(result_file, command)
        table, summaries = None, {}
    else:
        summary = None
        table, summaries = _study(result_file, command)
    first = summary if summary is not None else next(iter(summaries.values()))
    text = hdf5.scenario_text(result_file, None if summary is not None else next(iter(summaries)), command)
    try:
        block = load.loads(text, str(result_file))[0].settlement
    except ScenarioError:
        block = None
    specs = [Law(name=n) for n in law] if law else (block.laws if block else [Law(name=n) for n in st.DEFAULT_LAWS])
    try:
        uses = resolve(specs)
        traffic = combine(block.traffic, st.axle_load(first)) if block else None
    except (UnknownLawError, ValueError) as exc:
        _fail(f"{result_file}: {exc.args[0] if exc.args else exc}")
    if summary is not None:
        typer.echo(_render([st.run_table(summary, uses, traffic)], fmt))
        return
    unknown = [p for p in by or [] if p not in table.params]
    if unknown:
        _fail(f"{result_file}: no swept parameter {unknown[0]!r}; the parameters are {', '.join(table.params)}")
    if sleeper is not None and sleeper >= first.sleeper_x.size:
        _fail(f"{result_file}: --sleeper {sleeper}: the track has sleepers 0 to {first.sleeper_x.size - 1}")
    typer.echo(_render([st.study_table(table.ids, table.status, table.params, summaries, uses, traffic, by,
                                       sleeper)], fmt))


@app.command()
def compare(
    a: Annotated[Path, typer.Argument(help="run or study file A (e.g. the new result)", dir_okay=False)],
    b: Annotated[Path, typer.Argument(help="run or study file B (e.g. the golden file)", dir_okay=False)],
    rtol: Annotated[float, typer.Option(help="relative tolerance")] = 1e-6,
    atol: Annotated[float, typer.Option(help="absolute tolerance, in the dataset's unit")] = 0.0,
    only: Annotated[list[str] | None, typer.Option(help="compare only this group (repeatable), e.g. summary")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Compare two results dataset by dataset; exit 0 when all agree within tolerance, 1 otherwise."""
    from vtirun.io import hdf5
    from vtirun.post.compare import compare as compare_data
    from vtirun.post.compare import difference_table

    kinds = [hdf5.kind_of(p, hdf5.FORMATS, "compare") for p in (a, b)]  # RunFileError: exit 2 (see _mapped)
    if kinds[0] != kinds[1]:
        names = [hdf5.kind_name(k) for k in kinds]
        _fail(f"{a} is a vtirun {names[0]} file and {b} a vtirun {names[1]} file; `vtirun compare` compares two "
              "files of the same kind")
    da, db = hdf5.datasets(a, only, "compare"), hdf5.datasets(b, only, "compare")
    if not da and not db:
        _fail(f"nothing to compare under {only}")
    diffs = compare_data(da, db, rtol, atol)
    typer.echo(_render([difference_table(diffs)], fmt))
    if not all(d.ok for d in diffs):
        raise typer.Exit(1)


@app.command()
def version():
    """Print the vtirun version."""
    typer.echo(__version__)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    typer.echo(f"warning: {message}", err=True)


def main():
    import warnings

    warnings.showwarning = _show_warning
    app()


if __name__ == "__main__":
    main()
