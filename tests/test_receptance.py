"""Frequency-domain checks of the track model: static limit, impulse response, closed-form modes."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import ROOT, plain_line
from typer.testing import CliRunner

from vtirun.build import prepare
from vtirun.cli import app
from vtirun.config.schema import Scenario
from vtirun.model import modes
from vtirun.model.receptance import load_vector, peaks, receptance, static_stiffness
from vtirun.solver.coupled import free_response
from vtirun.solver.newmark import Newmark

runner = CliRunner()


@pytest.fixture(scope="module")
def track():
    return prepare(Scenario.model_validate(plain_line(**{"track.sleepers.count": 60, "vehicle.start": 5.0,
                                                         "solver.distance": 1.0}))).problem.track


def test_receptance_at_zero_frequency_is_the_static_compliance(track):
    n = load_vector(track, 18.1, (0,))
    static = n @ spla.spsolve(sp.csc_matrix(track.stiffness), n)
    assert abs(receptance(track, 18.1, np.array([0.0]), (0,))[0]) == pytest.approx(static, rel=1e-3)
    assert static_stiffness(track, 0, np.array([18.1]))[0] == pytest.approx(1 / static, rel=1e-9)


def test_receptance_peak_matches_the_impulse_response_spectrum(track):
    """A unit impulse on the rail, integrated in time: the spectrum of the rail
    displacement there peaks where the receptance does (within the resolution)."""
    x, dt, n_steps = 18.1, 1e-4, 8000
    n = load_vector(track, x, (0,))
    v0 = spla.splu(sp.csc_matrix(track.mass)).solve(n)  # impulse of 1 N s
    us, _ = free_response(track, Newmark(dt), np.zeros(track.ndof), v0, n_steps)
    z = us @ n
    spectrum = np.abs(np.fft.rfft(z))
    f = np.fft.rfftfreq(z.size, dt)
    band = (f > 20) & (f < 200)
    f_impulse = f[band][np.argmax(spectrum[band])]
    freqs = np.arange(20.0, 200.0, 0.25)
    first = peaks(freqs, np.abs(receptance(track, x, freqs, (0,))), n=1)[0]
    assert abs(first.frequency - f_impulse) <= 1 / (n_steps * dt) + 0.25


def test_pinned_pinned_mode_between_its_closed_forms(track):
    sec = track.sections
    ei, kga = sec.e[0, 0] * sec.i_vertical[0, 0], sec.shear_factor[0, 0] * sec.g[0, 0] * sec.area[0, 0]
    rho_i = sec.mass[0, 0] / sec.area[0, 0] * sec.i_vertical[0, 0]
    upper = modes.pinned_pinned_euler(ei, sec.mass[0, 0], 0.6)
    lower = modes.pinned_pinned_timoshenko(ei, kga, sec.mass[0, 0], rho_i, 0.6)
    f_pp, _ = modes.pinned_pinned_mode(track, 0.5 * (upper + lower))
    assert lower * 0.999 < f_pp < upper


def test_first_track_mode_matches_a_two_mass_track(track):
    """Rail (one bay) on pad on sleeper (half per rail) on trackbed."""
    f1, _ = modes.first_track_mode(track)
    two_mass, _ = modes.two_mass_track(track.sections.mass[0, 0] * 0.6, 150e6, 150.0, 70e6)
    assert f1 == pytest.approx(two_mass, rel=0.10)


def test_receptance_and_stiffness_commands(tmp_path):
    cfg = str(ROOT / "configs" / "plain_line_60E1.yaml")
    res = runner.invoke(app, ["receptance", cfg, "--at", "19.5", "--fmax", "400", "-o", str(tmp_path / "r.h5"),
                              "--format", "csv"])
    assert res.exit_code == 0, res.output
    assert "peak 1" in res.output and (tmp_path / "r.h5").exists()
    cross = runner.invoke(app, ["receptance", cfg, "--at", "19.5", "--fmax", "400", "--cross"])
    assert cross.exit_code == 0 and "Cross receptance" in cross.output
    bad = runner.invoke(app, ["receptance", cfg, "--at", "500"])
    assert bad.exit_code == 2 and "outside the rails" in bad.output
    st = runner.invoke(app, ["stiffness", cfg, "--format", "csv"])
    rows = st.output.strip().splitlines()
    assert st.exit_code == 0 and len(rows) == 1 + 60 + 59
    assert "mid-bay" in st.output and "1" in rows[1 + 10]
