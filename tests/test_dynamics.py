"""Moving-wheel dynamics against independent references: a start without transient,
the Jenkins et al. (1974) P2 formula for a dipped joint, and convergence."""

import numpy as np
import pytest
from conftest import plain_line

from vtirun.build import prepare
from vtirun.config.schema import Scenario
from vtirun.model.receptance import equivalent_track
from vtirun.runner import simulate

JOINT = 12.0  # on a sleeper of the 0.6 m plain line


def joint_case(speed, dip, dt=2e-5, elements=4):
    return Scenario.model_validate(plain_line(**{
        "vehicle.speed": speed, "vehicle.start": 9.0, "solver.distance": 4.5,
        "excitation": {"kind": "dipped_joint", "position": JOINT, "dip_angle": dip, "half_length": 0.5},
        "solver.time_step": dt, "solver.elements_per_bay": elements}))


@pytest.fixture(scope="module")
def smooth_run():
    sc = Scenario.model_validate(plain_line(**{"vehicle.speed": 10.0, "vehicle.start": 6.0,
                                               "solver.distance": 8.0}))
    return simulate(sc)


def test_start_without_drop_transient(smooth_run):
    r = smooth_run
    f = r.contact_force[:, 0]
    p0 = 100e3  # 200 kN axle on two wheels
    first = f[: int(0.01 / 2e-5)]  # the first 10 ms
    assert np.all(np.abs(first / p0 - 1) < 0.03)


def test_smooth_track_mean_load_and_sleeper_fluctuation(smooth_run):
    """Away from the ends the mean equals the static load within 0.5% and the
    fluctuation from the discrete supports stays below 3%."""
    r = smooth_run
    x = r.wheel_x[:, 0]
    inner = (x > 8.0) & (x < 13.4)  # whole sleeper bays, well inside the 23.4 m track
    f = r.contact_force[inner, 0]
    assert f.mean() == pytest.approx(100e3, rel=0.005)
    assert np.max(np.abs(f / f.mean() - 1)) < 0.03
    assert np.ptp(f) > 0  # the supports are felt at all


def jenkins_p2(p0, speed, dip, mu, kt, mt, ct):
    """Jenkins et al. (1974), as reproduced in the railway literature:
    P2 = P0 + 2a V sqrt(Mu/(Mu+Mt)) (1 - pi Ct / (4 sqrt(Kt (Mu+Mt)))) sqrt(Kt Mu)."""
    return p0 + dip * speed * np.sqrt(mu / (mu + mt)) * (1 - np.pi * ct / (4 * np.sqrt(kt * (mu + mt)))) \
        * np.sqrt(kt * mu)


@pytest.fixture(scope="module")
def track_equivalent():
    """The modelled track as Jenkins's single mass: K_t from the static receptance,
    M_t and C_t from the first receptance peak (see vtirun.model.receptance)."""
    return equivalent_track(prepare(joint_case(20.0, 0.01)).problem.track, JOINT)


@pytest.mark.parametrize("speed", [10.0, 20.0, 30.0])
def test_dipped_joint_p2_matches_jenkins(speed, track_equivalent):
    eq = track_equivalent
    assert 50 < eq.frequency < 200 and 0 < eq.damping_ratio < 0.7
    r = simulate(joint_case(speed, 0.01))
    expected = jenkins_p2(100e3, speed, 0.01, 750.0, eq.stiffness, eq.mass, eq.damping)
    assert r.p2[0] == pytest.approx(expected, rel=0.20)


def test_p1_p2_rise_with_speed_and_dip_angle():
    by_speed = [simulate(joint_case(v, 0.01)) for v in (15.0, 25.0, 35.0)]
    by_dip = [simulate(joint_case(25.0, d)) for d in (0.005, 0.015)]
    for a, b in zip(by_speed, by_speed[1:]):
        assert b.p1[0] > a.p1[0] and b.p2[0] > a.p2[0]
    assert by_dip[1].p1[0] > by_speed[1].p1[0] > by_dip[0].p1[0]
    assert by_dip[1].p2[0] > by_speed[1].p2[0] > by_dip[0].p2[0]
    assert all(r.p1[0] > r.p2[0] > r.static_wheel_load[0] for r in by_speed)


@pytest.fixture(scope="module")
def reference_joint():
    return simulate(joint_case(25.0, 0.01))


@pytest.mark.parametrize("refined", [{"dt": 1e-5}, {"elements": 8}], ids=["half-dt", "half-element"])
def test_p1_p2_converge(refined, reference_joint):
    r = simulate(joint_case(25.0, 0.01, **refined))
    assert r.p1[0] == pytest.approx(reference_joint.p1[0], rel=0.02)
    assert r.p2[0] == pytest.approx(reference_joint.p2[0], rel=0.02)
