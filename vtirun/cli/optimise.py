"""`vtirun optimise`: search a design space with optuna; `vtirun table trials`: its trials."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from vtirun.cli.common import App, Format, fail, render
from vtirun.cli.run import Backend
from vtirun.cli.tables import table_app

app = App()


def _outputs(ls, rows, folder: Path) -> list[Path]:
    """The best design (or the Pareto front) as scenarios, and the plots, in ``folder``."""
    import numpy as np

    from vtirun.io.text import write_text
    from vtirun.io.trials import results_folder
    from vtirun.optimise import results
    from vtirun.optimise.metrics import METRICS
    from vtirun.post import optimise_plots as op

    st = ls.study
    folder = results_folder(folder)
    written = []
    chosen = results.best(st, rows)
    if len(st.objectives) == 1 and chosen:
        written.append(write_text(folder / "best.yaml", results.scenario_text(ls, chosen[0])))
    for k, r in enumerate(chosen if len(st.objectives) > 1 else []):
        written.append(write_text(folder / f"pareto_{k:02d}_trial_{r.number}.yaml", results.scenario_text(ls, r)))
    rows = sorted(rows, key=lambda r: r.number)
    o = st.objectives[0]
    m = METRICS[o.metric]
    trial = np.array([r.number for r in rows])
    value = np.array([r.objectives[o.label] for r in rows]) * m.scale
    ok = np.array([r.state == "complete" and r.feasible for r in rows])
    sign = 1.0 if o.direction == "minimise" else -1.0
    best = np.minimum.accumulate(np.where(ok, sign * value, np.inf)) * sign
    written.append(op.history(trial, value, ok, np.where(np.isfinite(best), best, np.nan),
                              f"{o.label} [{m.shown}]", f"{st.name}: {o.direction} {o.label}"
                              + (f" (the first of {len(st.objectives)} objectives)" if len(st.objectives) > 1 else ""),
                              folder / "history.png"))
    if len(st.objectives) > 1 and ok.any():
        o2 = st.objectives[1]
        m2 = METRICS[o2.metric]
        use = [r for r in rows if r.state == "complete" and r.feasible]
        x = np.array([r.objectives[o.label] for r in use]) * m.scale
        y = np.array([r.objectives[o2.label] for r in use]) * m2.scale
        front = results.non_dominated(results.costs(st, use))
        written.append(op.pareto(x, y, front, f"{o.label} [{m.shown}]", f"{o2.label} [{m2.shown}]",
                                 f"{st.name}: Pareto front of {o.label} and {o2.label}", folder / "pareto.png"))
    values, method = results.importance(st, rows)
    names = list(values)
    written.append(op.importance(names, np.array([values[k] for k in names]), method,
                                 f"{st.name}: parameter importance", folder / "importance.png"))
    return written


@app.command()
def optimise(
    study_file: Annotated[Path, typer.Argument(help="optimisation study YAML file", dir_okay=False)],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="HDF5 study file of the trials",
                                                dir_okay=False)] = None,
    jobs: Annotated[int, typer.Option("-j", "--jobs", min=1, help="parallel worker processes")] = 1,
    backend: Annotated[Backend, typer.Option(help="loky (this machine) or dask")] = "loky",  # type: ignore[assignment]
    scheduler: Annotated[str | None, typer.Option(help="dask scheduler address; none starts a local cluster")] = None,
    results_dir: Annotated[Path | None, typer.Option("--results", help="folder for the best design(s) and the "
                                                     "plots (default: the output's name without its suffix)",
                                                     file_okay=False)] = None,
    check: Annotated[bool, typer.Option("--check", help="check the study and its base scenario, print the design "
                                        "space and stop")] = False,
):
    """Search the study's design space (optuna, ask-and-tell) and store every trial (resumable).

    Every design runs on every operating case, in parallel batches, into one study file
    that `vtirun table`, `plot`, `report` and `compare` read; running the same command
    again resumes. Writes the best design (or the Pareto front) as scenarios and the
    plots to the results folder."""
    from vtirun.cli.progress import Bar, SweepProgress, estimated_steps
    from vtirun.errors import ScenarioError
    from vtirun.io import progress_files
    from vtirun.optimise import results
    from vtirun.optimise.design import design_case, load_study
    from vtirun.optimise.loop import optimise as run_optimise

    try:
        ls = load_study(study_file)
    except ScenarioError as exc:
        fail(str(exc))
    if check:
        typer.echo(_described(ls, study_file))
        return
    if output is None:
        fail("give the study file with -o/--output (or --check to only check the study)")
    if not output.parent.exists():
        fail(f"{output}: folder {output.parent} does not exist")
    folder = results_dir or (output.with_suffix("") if output.suffix else output.with_name(f"{output.name}_results"))
    if folder.exists() and not folder.is_dir():
        fail(f"{folder}: not a folder (give the results folder with --results)")
    st = ls.study
    from vtirun.optimise.design import corners

    first = {v.label: corners(v)[0] for v in st.variables}
    per_case = [estimated_steps(design_case(ls, first, c).scenario) for c in st.cases]
    estimates = {f"t{n}c{k}": s for n in range(st.trials) for k, s in enumerate(per_case)}
    with Bar() as bar, progress_files.folder() as steps:
        try:
            with SweepProgress(bar, estimates, steps, name="optimisation") as shown:
                report = run_optimise(ls, output, jobs=jobs, backend=backend.value, scheduler=scheduler,
                                      progress=shown.cases_done, steps_dir=steps)
        except KeyboardInterrupt:
            typer.echo(f"interrupted: the finished trials are in {output}; run the same command again to resume",
                       err=True)
            raise typer.Exit(130) from None
    written = _outputs(ls, report.rows, folder)
    chosen = results.best(st, report.rows)
    typer.echo(f"{output}: {report.trials} trials; {report.evaluated} cases run, {report.reused} found in the file; "
               f"{len(report.failed)} trials failed")
    for number, err in report.failed:
        typer.echo(f"trial {number} failed: {err}", err=True)
    if not chosen:
        fail(f"{output}: no trial is complete and feasible; see `vtirun table trials {output}`", code=1)
    what = "best trial" if len(st.objectives) == 1 else f"Pareto front ({len(chosen)} designs): trial"
    for r in chosen:
        design = ", ".join(f"{k} = {v}" for k, v in r.params.items())
        typer.echo(f"{what} {r.number}: {design}; " + ", ".join(_shown(o, r) for o in st.objectives))
        what = "  trial" if len(st.objectives) > 1 else what
    typer.echo("wrote " + ", ".join(str(p) for p in written))


def _described(ls, study_file: Path) -> str:
    """The design space, cases, aims and budget of a checked study, in words."""
    from vtirun.optimise.design import corners, shown

    st = ls.study
    lines = [f"{study_file}: valid — {st.trials} trials in batches of {st.batch}, sampler {st.sampler.kind}, "
             f"seed {st.seed}; {st.trials * len(st.cases)} runs at most"]
    for v in st.variables:
        ends = [shown(v, x) for x in corners(v)]
        kind = ("choice of " + ", ".join(ends) if v.values is not None else
                f"{ends[0]} to {ends[1]}, {v.range.spacing if v.range else ''}{', integer' if v.integer else ''}")
        lines.append(f"  variable {v.label} ({v.path}): {kind}")
    lines += [f"  case {c.name} (weight {c.weight:g}): {c.set or 'the base scenario'}" for c in st.cases]
    lines += [f"  {o.direction} {o.label}, {o.over_cases} over the cases" for o in st.objectives]
    lines += [f"  constraint {c.label}: " + " and ".join(f"{w} {getattr(c, w)}" for w in ("min", "max")
                                                       if getattr(c, w) is not None) for c in st.constraints]
    return "\n".join(lines)


def _shown(o, r) -> str:
    from vtirun.optimise.metrics import METRICS

    m = METRICS[o.metric]
    return f"{o.label} = {r.objectives[o.label] * m.scale:.4g} {m.shown}"


@table_app.command("trials")
def table_trials(
    result_file: Annotated[Path, typer.Argument(help="HDF5 file of `vtirun optimise`", dir_okay=False)],
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """The trials of an optimisation: design, objectives, constraints, feasibility; the best marked."""
    from vtirun.io import hdf5
    from vtirun.io.trials import is_optimisation, read_trials
    from vtirun.optimise import results
    from vtirun.optimise.spec import stored_study

    command = "table trials"
    hdf5.kind_of(result_file, (hdf5.STUDY_FORMAT,), command)  # RunFileError: exit 2 (see cli.common.mapped)
    if not is_optimisation(result_file, command):
        fail(f"{result_file}: a sweep's study file, not an optimisation's (it has no trials); "
             f"`vtirun table forces {result_file}` shows its cases")
    st = stored_study(hdf5.datasets(result_file, ["sweep"], command)["sweep"].item(), str(result_file))
    rows = read_trials(result_file, command)
    marked = {r.number for r in results.best(st, rows)}
    typer.echo(render([results.trials_table(st, rows, marked)], fmt))
