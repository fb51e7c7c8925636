"""Issue 17 item 3, through the CLI: every quantity option takes a number in its unit or a
string with units (vtirun.units.to_si), and its help states the unit."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import typer.main
from typer.testing import CliRunner

from vtirun.cli import app

ROOT = Path(__file__).resolve().parents[1]
PLAIN = str(ROOT / "configs" / "plain_line_60E1.yaml")

runner = CliRunner()

#: float options that are not physical quantities, with the reason
PLAIN_NUMBERS = {
    ("compare", "--rtol"): "a relative tolerance",
    ("compare", "--atol"): "in the unit of whichever dataset is compared",
    ("calibrate trackbed", "--smooth"): "a penalty weight",
    ("table settlement", "--percentiles"): "percentiles, 0-100",
}


def commands(group=None, path=()):
    """(command words, click command) for every command of the CLI."""
    group = group or typer.main.get_command(app)
    for name, cmd in group.commands.items():
        if hasattr(cmd, "commands"):
            yield from commands(cmd, (*path, name))
        else:
            yield " ".join((*path, name)), cmd


def help_of(words: str) -> str:
    res = runner.invoke(app, [*words.split(), "--help"], env={"COLUMNS": "250"})  # one line an option
    assert res.exit_code == 0, res.output
    return res.output


def test_no_float_option_without_a_unit():
    """A float option shows `<float>` in its help; a quantity option shows QUANTITY and its unit."""
    seen = 0
    for words, _ in commands():
        text = help_of(words)
        for line in text.splitlines():
            m = re.search(r"(--[\w-]+)\s+(?:-\w\s+)?(QUANTITY|<float[^>]*>)", line)
            if not m:
                continue
            if m[2] == "QUANTITY":
                seen += 1
                assert re.search(r"\[[^\]]+\]: a number in", line), line
            else:
                assert (words, m[1]) in PLAIN_NUMBERS, f"vtirun {words} {m[1]}: a float option without a unit"
    assert seen >= 8  # receptance 4, stiffness 1, calibrate 3


def test_help_has_no_bool_tags():
    for words in ("simulate", "receptance", "sweep"):
        assert "<bool>" not in help_of(words)


def receptance(*args):
    res = runner.invoke(app, ["receptance", PLAIN, "--format", "csv", "--df", "10", *args])
    assert res.exit_code == 0, res.output
    return res.stdout


def test_receptance_takes_units():
    si = receptance("--at", "18", "--fmax", "1000")
    assert receptance("--at", "1800 cm", "--fmax", "1 kHz") == si
    assert receptance("--at", "18 m", "--fmax", "1000 Hz", "--fmin", "0 Hz", "--df", "0.01 kHz") == si
    assert receptance("--at", "18.3") != si  # the position is read, not ignored


def test_stiffness_reference_takes_units():
    def table(ref):
        res = runner.invoke(app, ["stiffness", PLAIN, "--reference", ref, "--format", "csv"])
        assert res.exit_code == 0, res.output
        return res.stdout

    assert table("3600 mm") == table("3.6")


@pytest.mark.parametrize("args, message", [
    (["receptance", PLAIN, "--at", "18 s"], "--at 18 s: expected a quantity in m (e.g. '0.71 m'), got '18 s' which "
                                            "is a time"),
    (["receptance", PLAIN, "--at", "18", "--df", "-1 mHz"], "--df -1 mHz (-0.001 Hz): must be at least 1e-06 Hz"),
    (["receptance", PLAIN, "--at", "18", "--fmax", "fast"], "--fmax fast: cannot read 'fast' as a quantity"),
    (["stiffness", PLAIN, "--reference", "3 kN"], "--reference 3 kN: expected a quantity in m"),
    (["calibrate", "rates", PLAIN, PLAIN, "--scenario", PLAIN, "--days", "0", "-o", "r.csv"],
     "--days 0: must be above 0 day"),
])
def test_wrong_units_are_refused_naming_the_option(args, message):
    res = runner.invoke(app, args, env={"COLUMNS": "250"})
    assert res.exit_code == 2
    assert res.stderr.strip() == res.stderr.strip().splitlines()[0]  # one line
    assert message in res.stderr


def test_days_between_recordings_take_units(tmp_path):
    """A level that falls by 0.5 mm in 7 weeks is 0.5 / 49 * 100 mm per 100 days."""
    x = np.linspace(-5, 40, 91)
    (tmp_path / "a.csv").write_text("x,cess,6ft\n" + "\n".join(f"{v},{0.1 * v},{-0.2 * v}" for v in x))
    (tmp_path / "b.csv").write_text("x,cess,6ft\n" + "\n".join(f"{v},{0.1 * v - 0.5},{-0.2 * v - 0.5}" for v in x))
    rates = {}
    for days in ("49", "7 weeks"):
        out = tmp_path / f"{days}.csv"
        res = runner.invoke(app, ["calibrate", "rates", str(tmp_path / "a.csv"), str(tmp_path / "b.csv"),
                                  "--scenario", PLAIN, "--days", days, "-o", str(out)])
        assert res.exit_code == 0, res.output
        rates[days] = [float(r.split(",")[2]) for r in out.read_text().splitlines()[2:]]
    assert rates["7 weeks"] == rates["49"] == pytest.approx([0.5 / 49 * 100] * 120, rel=1e-5)
