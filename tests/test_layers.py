"""The import rules of the package's layers, read from the source (no import is run).

The numerics (model, contact, solver, settlement, linalg) take plain arrays and numbers:
they import nothing that reads files, parses scenarios, formats tables or runs
commands. model and solver form no cycle: the banded algebra both use is in linalg.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "vtirun"
NUMERICS = ("model", "contact", "solver", "settlement", "linalg")
#: what numerics may not import: files, scenarios, tables, commands and drivers
FORBIDDEN = ("io", "cli", "config", "post", "result", "runner", "build", "settle", "sweep",
             "calibrate")


def imports(package: str) -> dict[str, set[str]]:
    """module path -> the vtirun top-level modules or packages it imports."""
    out = {}
    for f in sorted((PACKAGE / package).rglob("*.py")):
        found = set()
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            found |= {n.split(".")[1] for n in names if n.startswith("vtirun.")}
        out[str(f.relative_to(PACKAGE.parent))] = found
    return out


@pytest.mark.parametrize("package", NUMERICS)
def test_numerics_import_no_io_config_post_or_commands(package):
    bad = {m: sorted(found & set(FORBIDDEN)) for m, found in imports(package).items() if found & set(FORBIDDEN)}
    assert not bad, bad


def test_model_does_not_import_the_solver():
    bad = [m for m, found in imports("model").items() if "solver" in found]
    assert not bad, bad


def test_the_rule_reads_real_imports():
    """The reader finds the imports that are there (a rule over nothing would pass)."""
    found = imports("solver")
    assert "linalg" in found["vtirun/solver/kernel.py"] and "model" in found["vtirun/solver/coupled.py"]
