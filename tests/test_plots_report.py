"""Plots (PNG files with the expected axes) and the HTML report (rendered in headless Chromium)."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from conftest import ROOT
from PIL import Image
from typer.testing import CliRunner

from vtirun.cli import app

runner = CliRunner()


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plots")
    data = yaml.safe_load((ROOT / "configs" / "study_site_crossing.yaml").read_text())
    data["vehicle"]["start"], data["solver"]["distance"] = 14.0, 3.0
    (tmp / "run.yaml").write_text(yaml.safe_dump(data))
    assert runner.invoke(app, ["simulate", str(tmp / "run.yaml"), "-o", str(tmp / "run.h5"), "-q"]).exit_code == 0
    sweep = {"name": "speeds", "base": "run.yaml",
             "axes": [{"path": "vehicle.speed", "values": ["25 m/s", "33 m/s"]}]}
    (tmp / "sweep.yaml").write_text(yaml.safe_dump(sweep))
    assert runner.invoke(app, ["sweep", str(tmp / "sweep.yaml"), "-o", str(tmp / "study.h5")]).exit_code == 0
    cfg = str(ROOT / "configs" / "plain_line_60E1.yaml")
    assert runner.invoke(app, ["receptance", cfg, "--at", "19.5", "--fmax", "300", "-o",
                               str(tmp / "rec.h5")]).exit_code == 0
    return tmp


PLOTS = {
    "force": ("run.h5", [], "distance x [m]", "contact force [kN]"),
    "spectrum": ("run.h5", [], "frequency [Hz]", "force amplitude [kN]"),
    "trajectory": ("run.h5", [], "distance x [m]", "vertical position, down [mm]"),
    "displacement": ("run.h5", [], "sleeper position x [m]", "max displacement [mm]"),
    "ballast": ("run.h5", [], "sleeper position x [m]", "max ballast energy [J]"),
    "stiffness": ("run.h5", [], "sleeper position x [m]", "trackbed stiffness [kN/mm]"),
    "settlement": ("run.h5", [], "sleeper position x [m]", "settlement [mm per 100 days]"),
    "receptance": ("rec.h5", [], "frequency [Hz]", "receptance [m/N]"),
    "study": ("study.h5", ["--x", "vehicle.speed", "--y", "P2"], "vehicle.speed [SI]", "P2 [kN]"),
}


@pytest.mark.parametrize("what", PLOTS, ids=list(PLOTS))
def test_plot_writes_a_png_with_its_axes(files, what, tmp_path):
    source, extra, xlabel, ylabel = PLOTS[what]
    out = tmp_path / f"{what}.png"
    res = runner.invoke(app, ["plot", str(files / source), what, "-o", str(out), "--wheel", "1", *extra])
    assert res.exit_code == 0, res.output
    with Image.open(out) as img:
        assert img.format == "PNG" and img.size[0] > 400
        assert (img.text["xlabel"], img.text["ylabel"]) == (xlabel, ylabel)


def test_plot_without_the_data_fails_clearly(files, tmp_path):
    plain = tmp_path / "plain.h5"
    text = (ROOT / "configs" / "plain_line_60E1.yaml").read_text().replace("distance: 20 m", "distance: 1 m")
    (tmp_path / "p.yaml").write_text(text)
    assert runner.invoke(app, ["simulate", str(tmp_path / "p.yaml"), "-o", str(plain), "-q"]).exit_code == 0
    res = runner.invoke(app, ["plot", str(plain), "settlement", "-o", str(tmp_path / "s.png")])
    assert res.exit_code == 2 and "no settlement laws" in res.output
    res = runner.invoke(app, ["plot", str(files / "study.h5"), "force", "-o", str(tmp_path / "f.png")])
    assert res.exit_code == 2 and "needs a run file" in res.output
    assert not (tmp_path / "s.png").exists() and not (tmp_path / "f.png").exists()


def chromium_check(page: Path) -> str:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("headless Chromium is not installed (Debian package chromium)")
    out = subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                          "--disable-component-update", "--no-first-run", f"--user-data-dir={page.parent / '.chr'}",
                          "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120)
    found = re.search(r'data-check="([^"]*)"', out.stdout)
    assert found, out.stderr[-2000:]
    return found.group(1)


@pytest.mark.parametrize("source, images", [("run.h5", 7), ("study.h5", 2)])
def test_report_renders_offline_with_every_image_and_table(files, tmp_path, source, images):
    res = runner.invoke(app, ["report", str(files / source), "-o", str(tmp_path / "report")])
    assert res.exit_code == 0, res.output
    page = tmp_path / "report" / "index.html"
    html = page.read_text()
    assert "http://" not in html and "https://" not in html  # nothing to fetch: readable offline
    assert html.count("<img") == images and "<table>" in html
    check = dict(kv.split("=") for kv in chromium_check(page).split())
    assert check["images"] == check["loaded"] == str(images) and int(check["tables"]) >= 1
    assert check["empty"] == "0"
