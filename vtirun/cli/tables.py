"""`vtirun study` and `vtirun table`: inspect study files; tables of runs and studies."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from vtirun.cli.common import (
    App,
    Format,
    csv_needs_one,
    fail,
    laws_and_traffic,
    render,
    study_summaries,
    study_traffic,
)

study_app = App(no_args_is_help=True, help="Inspect study files.")


@study_app.command("info")
def study_info(
    study_file: Annotated[Path, typer.Argument(help="HDF5 study file", dir_okay=False)],
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """List the cases of a study with their status and parameters, in the sweep's order."""
    import numpy as np

    from vtirun.io import hdf5, study
    from vtirun.post.table import Table
    from vtirun.sweep.order import in_sweep_order

    t = study.read_cases(study_file, "study info")  # RunFileError: exit 2 (see cli.common.mapped)
    t = in_sweep_order(t, hdf5.datasets(study_file, ["sweep"], "study info")["sweep"].item())
    cols = {"case": np.array(t.ids, dtype=object), "status": np.array(t.status, dtype=object)}
    cols.update({k: np.array(v, dtype=object) for k, v in t.params.items()})
    cols["run_time"] = t.run_time
    cols["error"] = np.array(t.error, dtype=object)
    n_ok = sum(s == "ok" for s in t.status)
    typer.echo(render([Table(f"{study_file}: {len(t.ids)} cases, {n_ok} ok (in the sweep's order)", cols,
                             {"run_time": "s"}, {})], fmt))


table_app = App(no_args_is_help=True, help="Tables of a run or a study.")


@table_app.command("forces")
def table_forces(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run or study file", dir_okay=False)],
    by: Annotated[list[str] | None, typer.Option("--by", help="pivot a study by this parameter")] = None,
    only: Annotated[str | None, typer.Option("--table", help="a run: wheels or impacts (--format csv: one "
                                             "of them)")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """P1, P2 and peak forces: per wheel for a run, per case (or pivoted) for a study."""
    from vtirun.io import hdf5
    from vtirun.post.cases import forces_table
    from vtirun.post.run_tables import run_tables

    command = "table forces"
    found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.SETTLE_FORMAT, hdf5.STUDY_FORMAT), command)
    if only not in (None, "wheels", "impacts"):
        fail(f"--table {only}: give wheels or impacts")
    if found != hdf5.STUDY_FORMAT:
        csv_needs_one(fmt, only, ["wheels", "impacts"])
        summary = hdf5.read_run_summary(result_file, command)
        typer.echo(render(run_tables(summary, [only] if only else ["wheels", "impacts"]), fmt))
        return
    t, summaries = study_summaries(result_file, command, need_one=False)
    unknown = [p for p in by or [] if p not in t.params]
    if unknown:
        fail(f"{result_file}: no swept parameter {unknown[0]!r}; the parameters are {', '.join(t.params)}")
    typer.echo(render([forces_table(t.ids, t.status, t.params, summaries, by)], fmt))


class SettleTable(str, Enum):
    history = "history"
    ends = "ends"
    blocks = "blocks"
    rates = "rates"
    neighbours = "neighbours"


@table_app.command("settlement")
def table_settlement(
    result_file: Annotated[Path, typer.Argument(help="HDF5 run, study or settle file", dir_okay=False)],
    law: Annotated[list[str] | None, typer.Option("--law", help="law name (repeatable); default: "
                                                  "the scenario's laws, else the VTI-driven library laws")] = None,
    by: Annotated[list[str] | None, typer.Option("--by", help="pivot a study by this parameter")] = None,
    sleeper: Annotated[int | None, typer.Option("--sleeper", min=0, help="a study: values at this sleeper "
                                                "instead of statistics along the panel")] = None,
    table: Annotated[SettleTable | None, typer.Option(
        help="a settle file: history (per block), ends (per sleeper end), blocks (per block and end, for CSV) or "
             "rates (the last block's rates); default history and ends. With --percentiles: ends or neighbours")
    ] = None,
    every: Annotated[bool, typer.Option("--all", help="a settle file: every sleeper end, not only the loaded "
                                        "span")] = False,
    percentiles: Annotated[tuple[float, float, float] | None, typer.Option(
        "--percentiles", help="a study: three percentiles [%] across its cases (e.g. 5 50 95) per sleeper end and "
                              "of the differential settlement between neighbours")] = None,
    fmt: Annotated[Format, typer.Option("--format")] = Format.text,
):
    """Settlement: the settled state after each block (settle file), the settlement rate
    of a fresh track per sleeper end (run), or along the panel per case (study)."""
    from vtirun.io import hdf5
    from vtirun.post import settlement_table as st

    command = "table settlement"
    found = hdf5.kind_of(result_file, (hdf5.FORMAT, hdf5.SETTLE_FORMAT, hdf5.STUDY_FORMAT), command)
    if percentiles is not None and found != hdf5.STUDY_FORMAT:
        fail(f"{result_file}: --percentiles is for a study file (percentiles across its cases); this is a "
             f"{hdf5.kind_name(found)} file")
    if percentiles is not None and table not in (None, SettleTable.ends, SettleTable.neighbours):
        fail(f"--table {table.value}: with --percentiles give ends or neighbours")
    if table is SettleTable.neighbours and percentiles is None:
        fail("--table neighbours goes with --percentiles (a study)")
    if found != hdf5.SETTLE_FORMAT and percentiles is None and (table is not None or every):
        fail(f"{result_file}: --table and --all are for settle files (`vtirun settle`); this is a "
             f"{hdf5.kind_name(found)} file")
    if found == hdf5.SETTLE_FORMAT and table is not SettleTable.rates:
        from vtirun.io.settle_file import read_settle
        from vtirun.post import settle_history as sh

        csv_needs_one(fmt, None if table is None else table.value, ["history", "ends", "blocks", "rates"])
        h = read_settle(result_file, command)
        tables = {"history": lambda: sh.history_table(h), "ends": lambda: sh.ends_table(h, every),
                  "blocks": lambda: sh.blocks_table(h)}
        typer.echo(render([tables[n]() for n in ([table.value] if table else ["history", "ends"])], fmt))
        return
    if found != hdf5.STUDY_FORMAT:
        summary = hdf5.read_run_summary(result_file, command)
        table_, summaries = None, {}
    else:
        summary = None
        table_, summaries = study_summaries(result_file, command)
    first = summary if summary is not None else next(iter(summaries.values()))
    case = None if summary is not None else next(iter(summaries))
    uses, traffic = laws_and_traffic(result_file, first, law, case, st.DEFAULT_LAWS, command)
    if summary is not None:
        track = " of the settled track (the last block's VTI run)" if found == hdf5.SETTLE_FORMAT else " of a fresh track"
        typer.echo(render([st.run_table(summary, uses, traffic, track)], fmt))
        return
    assert table_ is not None  # a study file (not a run file) gives the table
    traffic = study_traffic(result_file, summaries, traffic, command)
    unknown = [p for p in by or [] if p not in table_.params]
    if unknown:
        fail(f"{result_file}: no swept parameter {unknown[0]!r}; the parameters are {', '.join(table_.params)}")
    if percentiles is not None:
        if by or sleeper is not None:
            fail("--percentiles summarises every case per sleeper end: it goes without --by and --sleeper")
        if not all(0 <= p <= 100 for p in percentiles):
            fail(f"--percentiles {' '.join(f'{p:g}' for p in percentiles)}: percentiles are within 0 and 100")
        if every:
            fail("--all is for settle files; --percentiles shows every sleeper end")
        csv_needs_one(fmt, None if table is None else table.value, ["ends", "neighbours"])
        spread = st.percentile_tables(table_.ids, table_.status, table_.params, summaries, uses, traffic,
                                      tuple(percentiles))
        chosen = {None: spread, SettleTable.ends: spread[:1], SettleTable.neighbours: spread[1:]}[table]
        typer.echo(render(chosen, fmt))
        return
    if sleeper is not None and sleeper >= first.sleeper_x.size:
        fail(f"{result_file}: --sleeper {sleeper}: the track has sleepers 0 to {first.sleeper_x.size - 1}")
    typer.echo(render([st.study_table(table_.ids, table_.status, table_.params, summaries, uses, traffic, by,
                                       sleeper)], fmt))
