"""The vtirun command line: each command parses its arguments, calls one library
function and prints; errors map to exit codes in one place (:func:`common.mapped`).

Exit codes: 0 success, 1 a run failed numerically, 2 bad input (scenario or file).
The commands live by what they work on: :mod:`run` (validate, simulate, summary,
sweep, settle), :mod:`optimise` (optimise, table trials), :mod:`track` (receptance, stiffness, bearer), :mod:`results` (plot,
report, compare), :mod:`calibrate`, :mod:`tables` (study info, table), :mod:`schema`. Each module
imports the library only inside its commands, so ``vtirun --help`` starts at once.
"""

from __future__ import annotations

import typer

from vtirun import __version__
from vtirun.cli import calibrate, optimise, results, run, schema, tables, track
from vtirun.cli.common import App

app = App(add_completion=False, no_args_is_help=True, help="Railway vehicle-track interaction studies.")
app.add_typer(run.app)
app.add_typer(optimise.app)
app.add_typer(track.app)
app.add_typer(results.app)
app.add_typer(calibrate.app, name="calibrate")
app.add_typer(tables.study_app, name="study")
app.add_typer(tables.table_app, name="table")
app.add_typer(schema.app)
_about = App()
app.add_typer(_about)


@_about.command()
def version():
    """Print the vtirun version."""
    typer.echo(__version__)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    typer.echo(f"warning: {message}", err=True)


def main():
    import warnings

    warnings.showwarning = _show_warning
    app()
