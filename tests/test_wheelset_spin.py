"""The wheelset's rotation about its axle (thesis §5.2.1's pitch DOF) and the creep forces
at both points of a two-point contact (issue 13, item 4)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT
from conftest import changed as _changed
from test_contact3d import PLAIN, _run

from vtirun.build import prepare
from vtirun.config.schema import Scenario
from vtirun.contact.track_table import FIELDS
from vtirun.solver import contact3d


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("VTIRUN_CACHE", str(tmp_path_factory.getbasetemp() / "contact-tables"))


OFFSET = _changed(PLAIN, **{"vehicle.wheelsets": [{"x": 0.0, "mass": 1500.0, "yaw_inertia": 800.0,
                                                    "lateral_start": 0.004}], "solver.distance": 2.0})


def _axle_torque(res) -> tuple[np.ndarray, float]:
    """The creep forces' torque about the axle r_L F_xL + r_R F_xR (n_t,) [N*m] and the
    largest single wheel's |r F_x| [N*m]."""
    c = res.contact
    each = c["rolling_radius"] * c["longitudinal_force"]
    return each.sum(axis=1), float(np.abs(each).max())


def test_free_wheelset_rolls_with_no_torque_on_its_axle():
    """A free wheelset 4 mm off centre rolls on two radii. Its axle carries no torque but
    its inertia's, so the creep forces of the two wheels balance about it and it turns at
    V sum(f11 r) / sum(f11 r^2), within 1e-4 of the equal-coefficient V sum(r) / sum(r^2)."""
    _, sol, res = _run(OFFSET)
    net, each = _axle_torque(res)
    assert np.percentile(np.abs(net), 90) < 0.01 * each
    r = res.contact["rolling_radius"][-1]
    omega = 10.0 / 0.46 - res.contact["wheelset_pitch_rate"][-1, 0]
    assert omega == pytest.approx(10.0 * r.sum() / (r ** 2).sum(), rel=1e-4)

    # held at V / r0, both wheels push forward: the centred S1002 does not roll on r0
    _, _, fixed = _run(_changed(OFFSET, **{"contact.wheelset_spin": False}))
    net, _ = _axle_torque(fixed)
    last = fixed.contact["rolling_radius"][-1] * fixed.contact["longitudinal_force"][-1]
    assert np.abs(net[-1]) > 1.9 * np.abs(last).min()
    assert np.all(fixed.contact["longitudinal_force"][-1] > 1e3)
    assert np.all(fixed.contact["wheelset_pitch_rate"] == 0.0)


def _profile(**fields):
    """The 3-D contact profile of the plain-line wheelset with a two-point table whose
    every field is the constant given (the same on both rails, the second point's
    fields named as in track_table.FIELDS; lateral positions of the right rail,
    mirrored on the left); the wheelset's spin held."""
    p = prepare(Scenario.model_validate(_changed(PLAIN, **{"contact.two_point": True})), None, ROOT).problem
    prof = contact3d.profile(p.contact3d, p.track, p.vehicle, np.asarray)._replace(spin=False)
    packed = prof.packed
    packed[:] = 0.0
    for name, value in fields.items():
        packed[FIELDS.index(name)] = value
        if name.startswith("y_"):  # a lateral position: the left rail's is at -y
            packed[FIELDS.index(name), 0] = -value
    return p, prof


FIRST = dict(radius=0.46, y_rail=0.75, k_h=5e-8, ca=1e-4, cb=1e-4, c11=4.0, c22=3.5, c23=1.5, c33=1.0)


def _loads(p, prof, force, yaw: float = 0.0, yaw_rate: float = 0.0):
    """The explicit loads on the vehicle (n_v,) of the wheelset standing centred with yaw
    [rad] and yaw rate [rad/s], the wheels pressing ``force`` [N] (one or per wheel) down."""
    vm = p.vehicle
    uv, vv = np.zeros(vm.n_dof), np.zeros(vm.n_dof)
    dz, dy, dr, dpsi = vm.wheelset_dofs[0]
    uv[dpsi], vv[dpsi] = yaw, yaw_rate
    x = np.ascontiguousarray(p.start_x + vm.wheel_x)
    f = np.broadcast_to(np.asarray(force, float), (2,)).copy()
    contact3d.explicit_loads(prof, x, f, uv, vv, np.zeros(p.track.ndof), p.track.nodes_x,
                             np.ascontiguousarray(p.track.shear_parameter), float(p.speed))
    assert prof.status[0] == 0
    return prof.fv[[dz, dy, dr, dpsi]]


def test_two_point_vertical_force_acts_at_the_load_weighted_point():
    """Two equal points 740 and 780 mm from the centre share a wheel's load equally: its
    roll moment is that of the force at 760 mm, not at the first point. The wheels
    press 60 and 30 kN, so that the two sides' moments do not cancel."""
    second = {f"{k}2" if not k[-1].isdigit() else f"{k}_2": v for k, v in FIRST.items()}
    p, prof = _profile(**{**FIRST, "y_rail": 0.74}, **{**second, "y_rail2": 0.78})
    h = prof.half_span
    force = np.array([60e3, 30e3])
    # no creepage, no lean: the moment is the vertical forces' lever about the rows' s h
    at = lambda y: -(-y + h) * force[0] - (y - h) * force[1]  # noqa: E731  (both wheels at |y_c| = y)
    assert _loads(p, prof, force)[2] == pytest.approx(at(0.76), rel=1e-9)
    _, one = _profile(**{**FIRST, "y_rail": 0.74})
    assert _loads(p, one, force)[2] == pytest.approx(at(0.74), rel=1e-9)
    assert abs(at(0.76) - at(0.74)) > 500.0


def test_two_points_creep_as_two_contact_patches():
    """Two points, each under half the load: Kalker's coefficients scale with the patch
    area ab ~ N^(2/3), so in the linear range a point's creep force is (1/2)^(2/3) of
    what it would carry alone under the whole load. Equal points: 2^(1/3) one patch's;
    the second with twice the C11: 3 (1/2)^(2/3) (yaw rate gives each wheel a small
    longitudinal creepage, of opposite sign on the two wheels, and so a yaw moment)."""
    first = {**FIRST, "c23": 0.0, "c33": 0.0}  # no spin coupling: the longitudinal law alone
    second = {f"{k}2" if not k[-1].isdigit() else f"{k}_2": v for k, v in first.items()}
    p, two = _profile(**first, **second)
    _, stiffer = _profile(**first, **{**second, "c11_2": 2 * FIRST["c11"]})
    _, one = _profile(**first)
    kw = dict(force=60e3, yaw_rate=2e-5)  # Shen-Hedrick-Elkins takes about F/(3 mu N) = 1.3e-4 off
    m_one = _loads(p, one, **kw)[3]
    assert abs(m_one) > 1.0
    assert _loads(p, two, **kw)[3] == pytest.approx(2 ** (1 / 3) * m_one, rel=5e-4)
    assert _loads(p, stiffer, **kw)[3] == pytest.approx(3 * 0.5 ** (2 / 3) * m_one, rel=5e-4)


def test_yawed_wheelset_lateral_forces_turn_it_further():
    """Eq. 5.27: yawed by psi, each contact point stands -y_c psi ahead of the centre, so
    the normal forces' lateral parts (toward the track centre, from the contact angle)
    make a yaw moment 2 y_c psi N sin(delta) (gravitational yaw, destabilising)."""
    p, prof = _profile(**{**FIRST, "c11": 0.0, "c22": 0.0, "c23": 0.0, "c33": 0.0, "angle": 0.05})
    psi = 2e-3
    moment = _loads(p, prof, 60e3, yaw=psi)[3]
    n = 60e3 / np.cos(0.05)
    assert moment == pytest.approx(2 * 0.75 * psi * n * np.sin(0.05), rel=1e-9)
