"""Issue 17 item 6, through the CLI: `vtirun schema` gives the JSON Schema of scenario,
sweep and bearer files; every shipped YAML file validates against it, and a misspelt key
or a value of the wrong type is refused, as an editor's YAML language server would."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from typer.testing import CliRunner

from vtirun.cli import app

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = sorted((ROOT / "configs").glob("*.yaml"))

runner = CliRunner()


def kind_of(data: dict) -> str:
    if "variables" in data and "objectives" in data:
        return "optimise"
    return "sweep" if "axes" in data else "bearer" if "bearer" in data and "cases" in data else "scenario"


@pytest.fixture(scope="module")
def validators() -> dict:
    out = {}
    for kind in ("scenario", "sweep", "bearer", "optimise"):
        res = runner.invoke(app, ["schema", kind])
        assert res.exit_code == 0, res.output
        schema = json.loads(res.stdout)
        jsonschema.Draft202012Validator.check_schema(schema)
        out[kind] = jsonschema.Draft202012Validator(schema)
    return out


def test_every_kind_of_shipped_file_is_there():
    assert {kind_of(yaml.safe_load(p.read_text())) for p in CONFIGS} == {"scenario", "sweep", "bearer", "optimise"}


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_files_validate(validators, path):
    data = yaml.safe_load(path.read_text())
    errors = [f"{list(e.path)}: {e.message[:200]}" for e in validators[kind_of(data)].iter_errors(data)]
    assert not errors, errors


@pytest.mark.parametrize("path, edit, where", [
    ("plain_line_60E1.yaml", lambda d: d["track"]["sleepers"].update(spacin=d["track"]["sleepers"].pop("spacing")),
     ["track", "sleepers"]),
    ("plain_line_60E1.yaml", lambda d: d.update(vehicel=d.pop("vehicle")), []),
    ("plain_line_60E1.yaml", lambda d: d["vehicle"].update(speed="fast"), ["vehicle", "speed"]),
    ("plain_line_60E1.yaml", lambda d: d["contact"].update(model="3d") if "contact" in d else d.update(
        contact={"model": "3d"}), ["contact", "model"]),
    ("ch7_stationary_sweep.yaml", lambda d: d["axes"][0].update(pth=d["axes"][0].pop("path")), ["axes", 0]),
    ("bearer_table_6_2.yaml", lambda d: d["bearer"].update(lenght=d["bearer"].pop("length")), ["bearer"]),
    ("optimise_pad_trackbed.yaml", lambda d: d["variables"][0].update(pth=d["variables"][0].pop("path")),
     ["variables", 0]),
])
def test_misspelt_key_or_bad_value_is_refused(validators, path, edit, where):
    data = yaml.safe_load((ROOT / "configs" / path).read_text())
    edit(data)
    errors = list(validators[kind_of(data)].iter_errors(data))
    assert errors
    # a union (Vehicle | None) reports at its key, with the members' errors as context
    paths = [list(c.absolute_path) for e in errors for c in (e, *e.context)]
    assert any(p[:len(where)] == where for p in paths), paths


def test_descriptions_state_units(validators):
    schema = validators["scenario"].schema
    pads = schema["$defs"]["Pads"]["properties"]
    assert pads["vertical_stiffness"]["description"].startswith("[N/m]")
    # a quantity is a number in SI or a string with a unit
    kinds = {alt["type"] for alt in pads["vertical_stiffness"]["anyOf"]}
    assert kinds == {"number", "string"}


def test_schema_written_to_a_file(tmp_path):
    out = tmp_path / "scenario.schema.json"
    res = runner.invoke(app, ["schema", "scenario", "-o", str(out)])
    assert res.exit_code == 0
    assert json.loads(out.read_text())["title"] == "vtirun scenario"
    res = runner.invoke(app, ["schema", "-o", str(tmp_path / "no" / "s.json")])
    assert res.exit_code == 2 and "does not exist" in res.stderr


def test_an_inline_scenario_of_a_sweep_is_checked_as_a_scenario(validators):
    scenario = yaml.safe_load((ROOT / "configs" / "plain_line_60E1.yaml").read_text())
    sweep = {"name": "inline", "scenario": scenario, "axes": [{"path": "vehicle.speed", "values": ["20 m/s"]}]}
    assert not list(validators["sweep"].iter_errors(sweep))
    scenario["track"]["sleepers"]["spacin"] = scenario["track"]["sleepers"].pop("spacing")
    assert list(validators["sweep"].iter_errors(sweep))
