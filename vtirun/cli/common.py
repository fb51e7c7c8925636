"""What every command shares: the error mapping, the output formats, reading a scenario
or a study for a command, and rendering tables."""

from __future__ import annotations

import functools
from enum import Enum
from pathlib import Path
from typing import Annotated, NoReturn

import typer


def mapped(func):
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


def _flags_untagged() -> None:
    """typer (0.2x) tags every flag ``<bool>`` in the help, --help included, though a
    flag takes no value; the tag is left out for flags (other options keep theirs)."""
    from typer.core import TyperOption

    shown = getattr(TyperOption, "display_type_rich", None)
    if shown is None or getattr(shown, "flags_untagged", False):
        return

    def display_type_rich(self, ctx):
        return None if self.is_flag and not self.metavar else shown(self, ctx)

    display_type_rich.flags_untagged = True  # type: ignore[attr-defined]  # applied once per process
    TyperOption.display_type_rich = display_type_rich  # type: ignore[method-assign]


_flags_untagged()


class App(typer.Typer):
    """Typer whose commands map the package's errors to exit codes (see :func:`mapped`)."""

    def command(self, *args, **kwargs):
        register = super().command(*args, **kwargs)
        return lambda func: register(mapped(func))


def quantity(unit: str, help: str, *names: str, example: str, gt: float | None = None, ge: float | None = None,
             **kwargs):
    """A typer option for a physical quantity: a number in ``unit`` or a string with any
    unit of its dimension (``"26 m"``, ``"2 kHz"``), converted by :func:`vtirun.units.to_si`
    to a float in ``unit``; the help states the unit and an example. Bounds ``gt``/``ge``
    apply to the converted value. Bad input exits 2 with one line that names the option
    and the value (as the commands' own checks do), not click's boxed usage error. The
    unit's bracket is escaped in the help: typer's help is rich markup, where "[m]" would
    be read as a style tag and vanish."""

    def parse(value) -> float:
        from vtirun.units import to_si

        try:
            number = to_si(value, unit)
        except ValueError as exc:
            fail(f"{names[0]} {value}: {exc}")
        for bound, ok, word in ((gt, lambda b: number > b, "above"), (ge, lambda b: number >= b, "at least")):
            if bound is not None and not ok(bound):
                shown = "" if f"{number:g}" == str(value) else f" ({number:g} {unit})"
                fail(f"{names[0]} {value}{shown}: must be {word} {bound:g} {unit}")
        return number

    return typer.Option(*names, parser=parse, metavar="QUANTITY",
                        help=f"{help} \\[{unit}]: a number in {_IN.get(unit, unit)}, or with a unit, e.g. '{example}'",
                        **kwargs)


#: how the help of :func:`quantity` names a unit that is not a symbol
_IN = {"1": "parts of one", "day": "days", "1/day": "passes per day"}


ScenarioPath = Annotated[Path, typer.Argument(help="scenario YAML file", dir_okay=False)]


class Format(str, Enum):
    text = "text"
    csv = "csv"
    markdown = "markdown"


def fail(message: str, code: int = 2) -> NoReturn:
    typer.echo(message, err=True)
    raise typer.Exit(code)


def load_scenario(path: Path):
    """The scenario of a YAML file and its source (lines for messages); ScenarioError
    (exit 2) when it is not valid."""
    from vtirun.config import load

    return load.load(path)


def prepared(scenario: Path, output: Path | None = None):
    """Scenario, its source and the prepared run; checks the output folder."""
    from vtirun.build import prepare

    sc, source = load_scenario(scenario)
    prep = prepare(sc, source)
    if output is not None and not output.parent.exists():
        fail(f"{output}: folder {output.parent} does not exist")
    return sc, source, prep


def study_summaries(result_file: Path, command: str | None = None, need_one: bool = True):
    """A study's cases table, in the sweep's order, and the summaries of its finished
    cases; exit 2 when none is finished (``need_one``)."""
    from vtirun.io import hdf5, study
    from vtirun.sweep.order import in_sweep_order

    t, summaries = study.read_all(result_file, command)  # RunFileError: exit 2 (see cli.common.mapped)
    if need_one and not summaries:
        fail(f"{result_file}: no finished case")
    return in_sweep_order(t, hdf5.datasets(result_file, ["sweep"], command)["sweep"].item()), summaries


def csv_needs_one(fmt: Format, chosen: str | None, names: list[str], option: str = "--table") -> None:
    """Exit 2 before any work when CSV output would hold several tables: a CSV stream
    is one table (one header), so the user picks one of ``names`` with ``option``."""
    if fmt is Format.csv and chosen is None and len(names) > 1:
        fail(f"--format csv writes one table (a CSV file has one header); choose it with "
             f"{option} {' or '.join(', '.join(names).rsplit(', ', 1))}")


def render(tables, fmt: Format, option: str = "--table") -> str:
    """The tables as text, Markdown or CSV. A CSV stream is one table: several exit 2
    (the command's ``option`` chooses one). An empty table that says why prints the
    reason in place of its rows (on stderr for CSV, whose stream stays a table)."""
    if fmt is Format.csv:
        if len(tables) != 1:
            fail(f"--format csv writes one table (a CSV file has one header); choose it with {option}")
        if tables[0].reason():
            typer.echo(f"{tables[0].title}: {tables[0].reason()}", err=True)
        return tables[0].to_csv().rstrip("\n")  # the caller's echo ends the last row: no blank line after it
    if fmt is Format.markdown:
        return "\n".join(t.to_markdown() for t in tables)
    return "\n".join(t.to_text() for t in tables)


def laws_and_traffic(result_file: Path, summary, laws: list[str] | None, case: str | None = None,
                     default: tuple[str, ...] | None = None, command: str | None = None):
    """Laws (LawUse) and traffic for settlement output of a stored run: --law, else the
    stored scenario's block, else ``default`` (see post.settlement_table.laws_and_traffic)."""
    from vtirun.io import hdf5
    from vtirun.post.settlement_table import laws_and_traffic as resolve

    text = hdf5.scenario_text(result_file, case, command) if command else hdf5.scenario_text(result_file, case)
    kind = hdf5.kind_of(result_file)
    runs = None
    if kind in (hdf5.FORMAT, hdf5.SETTLE_FORMAT):
        runs = hdf5.read_traffic(result_file, command)
    elif kind == hdf5.STUDY_FORMAT and case is not None:
        from vtirun.io import study

        runs = study.read_traffic(result_file, [case], command)[case]
    return resolve(text, str(result_file), summary, laws, default, runs)


def study_traffic(result_file: Path, summaries: dict, traffic, command: str | None = None):
    """A study's traffic for its tables: ``traffic`` (that of its first case) for every
    case, or, for a traffic mix, each case's own (its vehicle types' runs)."""
    from vtirun.io import hdf5, study
    from vtirun.post.settlement_table import MixRuns
    from vtirun.post.settlement_table import laws_and_traffic as resolve

    if not isinstance(traffic, MixRuns):
        return traffic
    runs = study.read_traffic(result_file, list(summaries), command)
    return {i: resolve(hdf5.scenario_text(result_file, i, command), str(result_file), s, None, ("guerin",),
                       runs[i])[1] for i, s in summaries.items()}
