"""Bad scenarios: one clear message naming file, key path and line; exit code 2; no output."""

import copy
import re
from pathlib import Path

import pytest
import yaml
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.cli import app

BASE = (Path(__file__).resolve().parents[1] / "configs" / "plain_line_60E1.yaml").read_text()
runner = CliRunner()


def run_bad(tmp_path, text, *extra_files):
    for name, content in extra_files:
        (tmp_path / name).write_text(content)
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    out = tmp_path / "run.h5"
    res = runner.invoke(app, ["simulate", str(scenario), "-o", str(out), "-q"])
    assert res.exit_code == 2, res.output
    assert not out.exists()
    assert list(tmp_path.glob("*.tmp")) == []
    return res.output


def edit(old, new):
    assert old in BASE
    return BASE.replace(old, new)


CASES = {
    "negative stiffness": (edit("vertical_stiffness: 140 kN/mm", "vertical_stiffness: -140 kN/mm"),
                           "track.pads.vertical_stiffness",
                           "'-140 kN/mm' (-1.4e+08 N/m) is out of range: it must be above 0 N/m"),
    "missing required key": (edit("  speed: 100 km/h\n", ""), "vehicle.speed", "missing required key 'speed'"),
    "misspelt key": (edit("    spacing: 0.65 m", "    spacin: 0.65 m"), "track.sleepers.spacin",
                     "did you mean 'spacing'"),
    "unit of the wrong dimension": (edit("speed: 100 km/h", "speed: 100 kN"), "vehicle.speed",
                                    "expected a quantity in m/s"),
    "time step too coarse": (edit("time_step: 2e-5 s", "time_step: 1e-3 s"), "solver.time_step",
                             "must be at most"),
    "vehicle outside the track": (edit("start: 6 m", "start: -3 m"), "vehicle.start", "before the first sleeper"),
    "vehicle runs off the track": (edit("distance: 20 m", "distance: 200 m"), "solver.distance",
                                   "past the last sleeper"),
    "angular frequency": (edit("frequency: 300 Hz", "frequency: 300 rad/s"), "track.pads.damping.frequency",
                          "give the frequency in Hz"),
    "negative Rayleigh damping": (edit("excitation: {kind: smooth}", "excitation: {kind: smooth}").replace(
        "  trackbed:", "  rail_damping: {ratios: [0.02, 0.0], frequencies: [50 Hz, 3000 Hz]}\n  trackbed:"),
        "track.rail_damping", "negative Rayleigh coefficient"),
    "concave wheel": (edit("  start: 6 m", "  start: 6 m\n  wheel_transverse_radius: -0.2 m"),
                      "vehicle.wheel_transverse_radius", "no Hertz contact"),
    "zero stiffness in a table": (edit("stiffness: 80 kN/mm", "stiffness: {table: {x: [0, 10 m], value: [0, 80 kN/mm]}}"),
                                  "track.trackbed.both.stiffness.table.value[0]",
                                  "0 is out of range: it must be above 0 N/m"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_bad_scenario(case, tmp_path):
    text, key, message = CASES[case]
    out = run_bad(tmp_path, text)
    lines = out.strip().splitlines()
    assert len(lines) == 1, out
    assert re.match(rf".*bad\.yaml:\d+: {re.escape(key)}: .*{re.escape(message)}", lines[0]), out


def test_line_number_points_at_the_key(tmp_path):
    text = edit("vertical_stiffness: 140 kN/mm", "vertical_stiffness: -140 kN/mm")
    line = next(i for i, l in enumerate(text.splitlines(), 1) if "-140 kN/mm" in l)
    assert f"bad.yaml:{line}: " in run_bad(tmp_path, text)


@pytest.mark.parametrize("content, message", [
    (None, "cannot read irregularity file"),
    ("x,z\n0,0\n1,abc\n", "not a number"),
    ("x,z\n0,0\n0,1\n", "x must increase"),
    ("x,y\n0,0\n1,1\n", "no column 'z'"),
], ids=["missing", "not numeric", "not increasing", "wrong column"])
def test_unreadable_irregularity_file(content, message, tmp_path):
    files = [] if content is None else [("irr.csv", content)]
    text = edit("excitation: {kind: smooth}", "excitation: {kind: measured, file: irr.csv, columns: {left: z}}")
    out = run_bad(tmp_path, text, *files)
    assert re.match(r".*bad\.yaml:\d+: excitation\[0\]\.(file|columns): ", out) and message in out, out


def test_missing_scenario_file(tmp_path):
    res = runner.invoke(app, ["simulate", str(tmp_path / "none.yaml"), "-o", str(tmp_path / "r.h5")])
    assert res.exit_code == 2 and "none.yaml" in res.output and "cannot read" in res.output


def test_validate_reports_the_same_problems(tmp_path):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(edit("speed: 100 km/h", "speed: 100 kN"))
    res = runner.invoke(app, ["validate", str(scenario)])
    assert res.exit_code == 2 and "vehicle.speed" in res.output


def test_summary_of_a_file_that_is_not_a_run(tmp_path):
    bogus = tmp_path / "x.h5"
    bogus.write_text("not hdf5")
    res = runner.invoke(app, ["summary", str(bogus)])
    assert res.exit_code == 2 and "x.h5" in res.output


def test_axle_load_within_rounding_of_the_modelled_weight(tmp_path):
    """Found by the slow fuzz run: a wheel load of zero was a ZeroDivisionError."""
    scenario, out = tmp_path / "s.yaml", tmp_path / "r.h5"
    scenario.write_text(yaml.safe_dump(plain_line(**{"vehicle.axle_load": 1e-30}), sort_keys=False))
    res = runner.invoke(app, ["simulate", str(scenario), "-o", str(out), "-q"])
    assert res.exit_code == 2 and (res.exception is None or isinstance(res.exception, SystemExit))
    assert "vehicle.axle_load" in res.output and "static wheel load" in res.output
    assert not out.exists()


def test_a_sweep_case_says_a_repeated_list_item_problem_once(tmp_path):
    """Found by the slow fuzz run: a per-sleeper list of 45 tables in a sweep value gave 45
    messages, each quoting the whole value (34,600 characters)."""
    root = Path(__file__).resolve().parents[1] / "configs"
    doc = yaml.safe_load((root / "study_site_trackbed_sweep.yaml").read_text())
    doc["base"] = str(root / doc["base"])
    value = doc["axes"][0]["values"][0]
    value["six_foot"]["stiffness"] = [copy.deepcopy(value["six_foot"]["stiffness"]) for _ in range(45)]
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(yaml.safe_dump(doc, sort_keys=False))
    res = runner.invoke(app, ["sweep", str(sweep), "-o", str(tmp_path / "s.h5"), "--yes"])
    assert res.exit_code == 2
    lines = [line for line in res.output.splitlines() if "six_foot.stiffness" in line]
    assert len(lines) == 1 and "44 more items" in lines[0] and len(lines[0]) < 400
