"""Commands that run scenarios: validate, simulate, summary, sweep, settle."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from vtirun.cli.common import App, Format, ScenarioPath, csv_needs_one, fail, load_scenario, prepared, render

app = App()


class Which(str, Enum):
    all = "all"
    wheels = "wheels"
    impacts = "impacts"
    sleepers = "sleepers"
    supports = "supports"
    bearers = "bearers"
    contact = "contact"
    seats = "seats"


@app.command()
def validate(scenario: ScenarioPath):
    """Check a scenario file (schema and model checks) without running it."""

    sc, source, prep = prepared(scenario)
    mix = _traffic_types(sc, scenario, source)
    if mix is not None:
        from vtirun.mix import prepared_types

        prepared_types(sc, mix, scenario.parent, str(scenario))  # each vehicle type's run builds
    p = prep.problem
    types = f", a traffic mix of {len(mix.vehicles)} vehicle types" if mix is not None else ""
    typer.echo(f"{scenario}: valid — {p.track.ndof} track DOFs, {p.vehicle.n_dof} vehicle DOFs, "
               f"{p.vehicle.n_wheels} wheels, {_steps(p)}{types}")


def _steps(p) -> str:
    """The run's time steps in words."""
    if p.multirate is None:
        return f"{p.n_steps} steps of {p.newmark.dt:g} s"
    return (f"{p.n_steps * p.newmark.dt:g} s in steps of {p.newmark.dt:g} s near the excitations and "
            f"{p.multirate.factor * p.newmark.dt:g} s away from them (multi-rate)")


@app.command()
def simulate(
    scenario: ScenarioPath,
    output: Annotated[Path, typer.Option("-o", "--output", help="HDF5 result file", dir_okay=False)],
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
    jobs: Annotated[int, typer.Option("-j", "--jobs", min=1, help="parallel worker processes for the other "
                                      "vehicle types of a traffic mix")] = 1,
):
    """Run one scenario and write its result to HDF5; with a traffic mix (traffic items
    naming their own vehicles) also one run per other vehicle type, stored with it."""
    from vtirun.cli.progress import Bar, step_progress
    from vtirun.io import hdf5
    from vtirun.runner import run

    with Bar(quiet) as bar:
        bar.phase("building the model")
        sc, source, prep = prepared(scenario, output)
        mix = _traffic_types(sc, scenario, source)
        bar.phase("starting the step loop (static state, kernel)")
        result = run(sc, prep, scenario.read_text(), step_progress(bar))
        runs = None
        if mix is not None:
            from vtirun.mix import run_types
            from vtirun.result import TrafficRuns

            bar.phase(f"running the traffic's other {len(mix.vehicles) - 1} vehicle type(s)")
            runs = TrafficRuns(mix.names, mix.of_item, tuple(run_types(sc, mix, scenario.parent, jobs)))
        bar.phase("writing")
        bar.note(str(output))
        hdf5.write(result, output, runs)
    t = result.timing
    # where the time went, phase by phase (the step loop's own time is in the result's timing)
    spent = ", ".join(f"{name.split(' (')[0]} {seconds:.1f} s" for name, seconds in bar.durations())
    typer.echo(f"wrote {output}: {prep.problem.n_steps} steps, {int(t['ndof'])} DOFs, "
               f"step loop {t['loop_s']:.2f} s; {spent}")


def _traffic_types(sc, scenario: Path, source):
    """The vehicle types of a scenario whose traffic items name vehicles (None if none
    does); their files are read now, so that a bad one stops before any run."""
    if sc.settlement is None or all(it.vehicle is None for it in sc.settlement.traffic):
        return None
    from vtirun.config.load import traffic_vehicles
    from vtirun.mix import vehicle_types

    return vehicle_types(sc, traffic_vehicles(sc, scenario.parent, source))


@app.command()
def summary(
    run: Annotated[Path, typer.Argument(help="HDF5 result of `vtirun simulate`", dir_okay=False)],
    table: Annotated[Which, typer.Option(help="which table (--format csv: one of them)")] = Which.all,
    every: Annotated[bool, typer.Option("--all", help="every sleeper end (default: the loaded span, where the "
                                        "run's envelopes are its result)")] = False,
    fmt: Annotated[Format, typer.Option("--format", help="output format")] = Format.text,
):
    """Print P1/P2 per wheel and the sleeper-end maxima of a run."""
    from vtirun.io import hdf5
    from vtirun.post.run_tables import applicable, run_tables

    result = hdf5.read_run_summary(run, "summary")  # RunFileError: exit 2 with its message (see cli.common.mapped)
    names = applicable(result) if table is Which.all else [table.value]
    csv_needs_one(fmt, None, names)
    typer.echo(f"{result.name}\n" if fmt is Format.text else "", nl=False)
    typer.echo(render(run_tables(result, names, every), fmt))


class Backend(str, Enum):
    loky = "loky"
    dask = "dask"


#: cases `vtirun sweep --list` expands without --yes even above confirm_above (about a second)
LIST_WITHOUT_YES = 1000


@app.command()
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="sweep YAML file", dir_okay=False)],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="HDF5 study file", dir_okay=False)] = None,
    jobs: Annotated[int, typer.Option("-j", "--jobs", min=1, help="parallel worker processes")] = 1,
    # the str default is what typer expects (it converts it to a Backend); mypy sees a str for a Backend
    backend: Annotated[Backend, typer.Option(help="loky (this machine) or dask")] = "loky",  # type: ignore[assignment]
    scheduler: Annotated[str | None, typer.Option(help="dask scheduler address; none starts a local cluster")] = None,
    list_: Annotated[bool, typer.Option("--list", help="print the cases and stop")] = False,
    yes: Annotated[bool, typer.Option("--yes", help="run even a sweep larger than its confirm_above")] = False,
    fmt: Annotated[Format, typer.Option("--format", help="format of --list")] = Format.text,
):
    """Expand a sweep into cases and run them in parallel into one study file (resumable)."""
    from vtirun.cli.progress import Bar, SweepProgress, estimated_steps
    from vtirun.errors import ScenarioError
    from vtirun.io import progress_files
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
            fail(f"{sweep_file}: {n_cases:,} cases is more than {'--list shows' if list_ else 'confirm_above ='} "
                  f"{most}{' without --yes' if list_ else ''}; add --yes to {'list' if list_ else 'run'} them")
        cases = cases_of(ls)
    except ScenarioError as exc:
        fail(str(exc))
    if list_:
        cols = {"case": [c.id for c in cases]}
        for label in ls.labels:
            cols[label] = [str(c.params.get(label, "")) for c in cases]
        import numpy as np

        table = Table(f"{len(cases)} cases of {ls.sweep.name}",
                      {k: np.array(v, dtype=object) for k, v in cols.items()}, {}, {})
        typer.echo(render([table], fmt))
        return
    if output is None:
        fail("give the study file with -o/--output (or --list to only print the cases)")
    if len(cases) > ls.sweep.confirm_above and not yes:
        fail(f"{sweep_file}: {len(cases)} cases is more than confirm_above = {ls.sweep.confirm_above}; "
              "add --yes to run them")
    if not output.parent.exists():
        fail(f"{output}: folder {output.parent} does not exist")
    with Bar() as bar, progress_files.folder() as steps:
        try:
            with SweepProgress(bar, {c.id: estimated_steps(c.scenario) for c in cases}, steps) as shown:
                report = run_sweep(ls, cases, output, jobs=jobs, backend=backend.value, scheduler=scheduler,
                                   progress=shown.cases_done, steps_dir=steps)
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
    jobs: Annotated[int, typer.Option("-j", "--jobs", min=1, help="parallel worker processes for the other "
                                      "vehicle types of a traffic mix, each block")] = 1,
):
    """Long-term settlement: VTI runs and settlement blocks until the target tonnage or time."""
    from vtirun.cli.progress import Bar, SettleProgress
    from vtirun.io import hdf5
    from vtirun.settle import settle as run_settle
    from vtirun.solver.static import ContactFailure

    sc, source = load_scenario(scenario)
    if sc.settlement is None or sc.settlement.long_term is None:
        fail(f"{scenario}: settlement.long_term: missing; the long-term loop needs settlement laws, "
              "traffic and a long_term block")
    growth = sc.settlement.long_term.growth
    text = scenario.read_text()
    with Bar() as bar:
        bar.phase("building the model")
        sc, source, prep = prepared(scenario, output)
        found = _traffic_types(sc, scenario, source)
        types = None
        if found is not None and found.is_mix:
            from vtirun.mix import prepared_types
            from vtirun.settle import MixTypes

            types = MixTypes(found.names, found.of_item, prepared_types(sc, found, scenario.parent, str(scenario)))
        loop = SettleProgress(bar, growth)
        try:
            res = run_settle(sc, prep, text, progress=loop.block_done, steps=loop.steps, types=types, jobs=jobs)
        except (RuntimeError, ContactFailure) as exc:
            fail(f"{scenario}: {exc}", code=1)
        bar.phase("writing")
        bar.note(str(output))
        hdf5.write_settle(res, text, output)
    last = res.blocks[-1]
    typer.echo(f"wrote {output}: {len(res.blocks)} blocks, {last.passes + last.d_passes:.3g} passes, "
               f"largest settlement {last.settlement.max() * 1e3:.3g} mm ({res.law}); the settled state: "
               f"`vtirun table settlement {output}`, `vtirun plot {output} settlement -o FILE.png`")
