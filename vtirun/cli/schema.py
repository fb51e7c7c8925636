"""`vtirun schema`: the JSON Schema of scenario, sweep and bearer files, for editors."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from vtirun.cli.common import App, fail

app = App()


class Kind(str, Enum):
    scenario = "scenario"
    sweep = "sweep"
    bearer = "bearer"
    optimise = "optimise"


@app.command()
def schema(
    kind: Annotated[Kind, typer.Argument(help="which file")] = Kind.scenario,
    output: Annotated[Path | None, typer.Option("-o", "--output", help="JSON file (default: print it)",
                                                dir_okay=False)] = None,
):
    """The JSON Schema of scenario, sweep, bearer-study or optimisation-study files, for editors.

    An editor's YAML language server given it completes and describes the keys (units
    first) and marks misspelt keys; see the README for the one-line modeline."""
    import json

    from vtirun.config.json_schema import json_schema
    from vtirun.io.text import write_text

    text = json.dumps(json_schema(kind.value), indent=1) + "\n"
    if output is None:
        typer.echo(text, nl=False)
        return
    if not output.parent.exists():
        fail(f"{output}: folder {output.parent} does not exist")
    write_text(output, text)
    typer.echo(f"wrote {output}", err=True)
