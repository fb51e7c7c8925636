"""Commands that read results: plot, report, compare."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from vtirun.cli.common import App, Format, fail, laws_and_traffic, render, study_summaries, study_traffic

app = App()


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


@app.command()
def plot(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run, study, settle or receptance file", dir_okay=False)],
    what: Annotated[PlotKind, typer.Argument(help="what to plot")],
    output: Annotated[Path, typer.Option("-o", "--output", help="PNG file", dir_okay=False)],
    wheel: Annotated[int, typer.Option(help="wheel index (force, spectrum, trajectory)", min=0)] = 0,
    law: Annotated[list[str] | None, typer.Option("--law", help="settlement law (repeatable); a settle file: "
                                                  "the rates of its last VTI run with these laws instead of the "
                                                  "settled state")] = None,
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
        fail(f"{output}: folder {output.parent} does not exist")
    # every reader raises RunFileError (exit 2, one message: what the file is and what this plot reads)
    command = f"plot FILE {what.value}"
    if what in (PlotKind.force, PlotKind.spectrum, PlotKind.trajectory):
        r = hdf5.read(result_file, command)
        if wheel >= r.wheel_rail.size:
            fail(f"--wheel {wheel}: the run has wheels 0 to {r.wheel_rail.size - 1}")
        {"force": plots.contact_force, "spectrum": plots.spectrum, "trajectory": plots.trajectory}[
            what.value](r, wheel, output)
    elif what is PlotKind.receptance:
        rec = hdf5.read_receptance(result_file, command)
        label = f"{rec['kind']}, {rec['rail']} rail at x = {rec['x']:g} m"
        plots.receptance_curve(rec["frequency"], rec["magnitude"], label, output)
    elif what is PlotKind.study:
        t, summaries = study.read_all(result_file, command)
        if x not in t.params or y not in METRICS or (group is not None and group not in t.params):
            fail(f"{result_file}: give --x and --group among {', '.join(t.params)}, --y among "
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
            fail(f"{result_file}: a study file; give the case to plot with --case ID "
                  f"(`vtirun study info {result_file}` lists them)")
        if found != hdf5.STUDY_FORMAT and case:
            fail(f"{result_file}: --case {case}: only a study file has cases, this is a "
                  f"{'run' if found == hdf5.FORMAT else 'settlement'} file")
        if found == hdf5.SETTLE_FORMAT and what is PlotKind.settlement and not law:
            from vtirun.io.settle_file import read_settle

            plots.settle_history(read_settle(result_file, command), output)
            typer.echo(f"wrote {output}")
            return
        summary = study.read_case(result_file, case, command) if case else hdf5.read_run_summary(result_file, command)
        if what is PlotKind.displacement:
            plots.sleeper_displacement(summary, output)
        elif what is PlotKind.ballast:
            plots.ballast(summary, output)
        elif what is PlotKind.stiffness:
            plots.trackbed_stiffness(summary, output)
        else:
            uses, traffic = laws_and_traffic(result_file, summary, law, case)
            if not uses:
                fail(f"{result_file}: the run has no settlement laws (no settlement block in its scenario); "
                      "give --law NAME")
            kind = "per_100_days" if traffic else "per_1e6_passes"
            plots.settlement(summary, {u.label: rates(summary, u, traffic)[kind] for u in uses},
                             kind.replace("_", " "), output)
    typer.echo(f"wrote {output}")


@app.command()
def report(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run, study or settle file", dir_okay=False)],
    output: Annotated[Path, typer.Option("-o", "--output", help="report folder (index.html is written there)",
                                         file_okay=False)],
):
    """A self-contained HTML page with the scenario, the summary tables and the plots."""
    from vtirun.io import hdf5
    from vtirun.io.report_file import write_report
    from vtirun.post import report as rp

    found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.STUDY_FORMAT, hdf5.SETTLE_FORMAT), "report")
    if found == hdf5.SETTLE_FORMAT:
        from vtirun.io.settle_file import read_settle

        page = rp.settle_page(read_settle(result_file, "report"))
    elif found == hdf5.FORMAT:
        run = hdf5.read(result_file, "report")
        page = rp.run_page(run, *laws_and_traffic(result_file, run.summary(), None))
    else:
        t, summaries = study_summaries(result_file, "report")
        sample = next(iter(summaries))
        uses, traffic = laws_and_traffic(result_file, summaries[sample], None, sample)
        traffic = study_traffic(result_file, summaries, traffic, "report")
        page = rp.study_page(result_file.name, t, summaries, uses, traffic, hdf5.scenario_text(result_file, sample),
                             _trials_table(result_file))
    typer.echo(f"wrote {write_report(output, page)}")


def _trials_table(result_file: Path):
    """An optimisation's trials table (vtirun optimise), or None for a sweep's study."""
    from vtirun.io import hdf5
    from vtirun.io.trials import is_optimisation, read_trials
    from vtirun.optimise import results
    from vtirun.optimise.spec import stored_study

    if not is_optimisation(result_file, "report"):
        return None
    st = stored_study(hdf5.datasets(result_file, ["sweep"], "report")["sweep"].item(), str(result_file))
    rows = read_trials(result_file, "report")
    return results.trials_table(st, rows, {r.number for r in results.best(st, rows)})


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

    kinds = [hdf5.kind_of(p, hdf5.FORMATS, "compare") for p in (a, b)]  # RunFileError: exit 2 (see cli.common.mapped)
    if kinds[0] != kinds[1]:
        names = [hdf5.kind_name(k) for k in kinds]
        fail(f"{a} is a vtirun {names[0]} file and {b} a vtirun {names[1]} file; `vtirun compare` compares two "
              "files of the same kind")
    da, db = hdf5.datasets(a, only, "compare"), hdf5.datasets(b, only, "compare")
    if not da and not db:
        fail(f"nothing to compare under {only}")
    diffs = compare_data(da, db, rtol, atol)
    typer.echo(render([difference_table(diffs)], fmt))
    if not all(d.ok for d in diffs):
        raise typer.Exit(1)
