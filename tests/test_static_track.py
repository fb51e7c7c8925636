"""Static deflection of the FE track against the beam on elastic (Winkler) foundation."""

import numpy as np
import pytest
from conftest import plain_line
from scipy.integrate import quad

from vtirun.build import prepare
from vtirun.config.schema import Scenario
from vtirun.linalg import banded
from vtirun.solver.coupled import static_state

P_AXLE = 200e3
KP, KB, SPACING = 200e6, 30e6, 0.2  # stiff pads, soft trackbed, dense supports


def dense_track(shear_factor, shear_modulus=8.1e10):
    sc = plain_line(**{
        "track.rail": {"type": "60E1", "shear_factor": shear_factor, "g": shear_modulus},
        "track.sleepers": {"spacing": SPACING, "count": 301, "mass": 100.0, "length": 2.5},
        "track.pads.vertical_stiffness": KP,
        "track.trackbed.both.stiffness": KB,
        "vehicle.start": 30.05, "vehicle.axle_load": P_AXLE, "solver.distance": 1.0,
    })
    return prepare(Scenario.model_validate(sc))


def winkler_foundation_modulus():
    """Support per metre of rail: pad in series with the trackbed spring under it.

    Under a wheelset both rails carry the same load, the sleeper does not roll and
    each rail seat sees the pad in series with one trackbed spring.
    """
    return KP * KB / (KP + KB) / SPACING


def rail_deflection(prep):
    p = prep.problem
    s0 = static_state(p, banded.factorize(p.track.stiffness).solve, p.start_x)
    idx, w = p.track.contact_vector(0, p.start_x)
    return float(s0.track[idx] @ w), s0


def test_euler_bernoulli_winkler_deflection():
    """w0 = P beta / (2k), beta = (k / 4EI)^(1/4), with shear deformation made negligible."""
    prep = dense_track(shear_factor=1.0, shear_modulus=1e16)  # shear-rigid rail
    sec = prep.problem.track.sections
    w0, s0 = rail_deflection(prep)
    k = winkler_foundation_modulus()
    ei = sec.e[0, 0] * sec.i_vertical[0, 0]
    beta = (k / (4 * ei)) ** 0.25
    p_wheel = s0.force[0]
    closed = p_wheel * beta / (2 * k)
    assert w0 == pytest.approx(closed, rel=0.03)
    assert w0 == pytest.approx(closed, rel=0.005)  # discrete supports at 0.2 m barely show


def timoshenko_winkler_deflection(p, ei, kga, k):
    """Deflection under a point load on an infinite Timoshenko beam on a Winkler
    foundation, by Fourier transform: w(0) = P/pi * int_0^inf (1 + EI s^2/kGA) /
    (EI s^4 + EI k s^2/kGA + k) ds."""
    f = lambda s: (1 + ei * s * s / kga) / (ei * s**4 + ei * k * s * s / kga + k)  # noqa: E731
    return p / np.pi * quad(f, 0, np.inf, limit=400)[0]


@pytest.mark.parametrize("kappa", [0.4, 1.0])
def test_timoshenko_winkler_deflection(kappa):
    prep = dense_track(shear_factor=kappa)
    sec = prep.problem.track.sections
    w0, s0 = rail_deflection(prep)
    ei = sec.e[0, 0] * sec.i_vertical[0, 0]
    kga = kappa * sec.g[0, 0] * sec.area[0, 0]
    closed = timoshenko_winkler_deflection(s0.force[0], ei, kga, winkler_foundation_modulus())
    assert w0 == pytest.approx(closed, rel=0.01)


def test_rail_seat_forces_sum_to_the_wheel_loads():
    prep = dense_track(shear_factor=0.4)
    tr = prep.problem.track
    _, s0 = rail_deflection(prep)
    idx, coef = tr.pad_map()
    compression = (s0.track[idx] * coef).sum(axis=1)
    assert (tr.pad_k.ravel() * compression).sum() == pytest.approx(P_AXLE, rel=1e-9)
    assert s0.force.sum() == pytest.approx(P_AXLE, rel=1e-9)
