"""Issue 13: the facing passage over a crossing has the thesis's signature (§5.4.2,
Figs. 5.16 and 5.19): the crossing-rail wheel unloads on the wing rail before the nose,
the largest force of the passage is at the transfer (P1 and the wheel's landing on the
nose), P2 is lower than P1 and comes later, and the
force's spectrum has its high peak (P1, the wheel on the rail's contact stiffness) in
400-600 Hz and its low one (P2, wheel and track on the trackbed) in 40-200 Hz."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from vtirun.build import prepare
from vtirun.config import load
from vtirun.runner import run

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data"


def _passage(name: str):
    sc, src = load.load(ROOT / "configs" / name)
    return run(sc, prepare(sc, src), "")


def _peaks(force: np.ndarray, dt: float, static: float) -> tuple[float, float]:
    """The force's spectral peaks [Hz] above and below 300 Hz."""
    seg = (force - static) * signal.windows.tukey(force.size, 0.2)
    f, p = signal.periodogram(seg, 1 / dt, nfft=2**16)
    hi, lo = (f > 300) & (f < 1500), (f > 20) & (f < 300)
    return float(f[hi][np.argmax(p[hi])]), float(f[lo][np.argmax(p[lo])])


def _signature(r, near_only: bool = False):
    for w in np.flatnonzero(r.wheel_rail == 1):  # the crossing is on the right rail
        x, force, static = r.wheel_x[:, w], r.contact_force[:, w], r.static_wheel_load[w]
        row = int(np.flatnonzero(r.impact_wheel == w)[0])
        xe, p1, p2 = r.impact_x[row], r.p1[row], r.p2[row]
        before = (x > xe - 0.3) & (x < xe)
        assert force[before].min() < 0.5 * static            # unloads on the wing rail
        near = np.abs(x - xe) < 0.15 if near_only else np.ones(x.size, bool)
        assert abs(x[near][np.argmax(force[near])] - xe) < 0.15  # the largest force is at the transfer
        assert static < p2 < p1 and r.t_p2[row] > r.t_p1[row]
        window = (x > xe - 0.2) & (x < xe + 0.6)
        steps = np.diff(r.time[window])  # the transfer runs at the fine step (multi-rate or not)
        assert np.ptp(steps) < 1e-9 * steps[0]
        high, low = _peaks(force[window], float(steps[0]), static)
        yield high, low


def test_parametric_crossing_facing_has_the_thesis_signature():
    for high, low in _signature(_passage("parametric_crossing.yaml")):
        assert 400 <= high <= 600 and 40 <= low <= 200


@pytest.mark.slow
def test_measured_crossing_facing_has_the_thesis_signature_at_the_nose():
    """On the UK slices with S1002 the P1 peak sits lower (about 350 Hz, the contact on
    the nose's field side less stiff), and a larger force comes earlier, at the wing rail
    (next test): checked here near the nose only."""
    if not SHARED.is_dir():
        pytest.skip(f"needs the measured crossing at {SHARED} (a fresh clone has no ../shared)")
    for high, low in _signature(_passage("uk_crossing_facing.yaml"), near_only=True):
        assert 300 <= high <= 600 and 40 <= low <= 200


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="S1002 on the measured slices: within 90 mm (x = -0.72 to -0.63 m of the "
                   "data) the wing rail's field side changes from the rail head's fall-away to a top flat across "
                   "the track, 5-6 mm higher at 30 mm from the crown, and the conical tread meets it first "
                   "(188/188 kN at 15.59 m against P1 175/181 kN); the thesis's UK wheel is not available")
def test_measured_crossing_facing_p1_is_the_largest_force_of_the_passage():
    if not SHARED.is_dir():
        pytest.skip(f"needs the measured crossing at {SHARED} (a fresh clone has no ../shared)")
    for _ in _signature(_passage("uk_crossing_facing.yaml")):
        pass
