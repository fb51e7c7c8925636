"""Beam bearers in the dynamic track, tensionless trackbed and voided sleeper ends (issue 8)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import plain_line
from typer.testing import CliRunner

from vtirun.build import prepare
from vtirun.cli import app
from vtirun.config import schema
from vtirun.model import bearer
from vtirun.solver import coupled, supports

VOID = 20  # the sleeper under the wheel's path in the middle of the run


def run(**changes):
    # the fine step throughout: these runs are compared step by step (a void makes a fine zone)
    sc = schema.Scenario.model_validate(plain_line(**{"solver.coarse_time_step": "none", **changes}))
    prep = prepare(sc)
    return prep.problem, coupled.solve(prep.problem)


def end_force(sol, sleeper):
    return sol.envelope["max_ballast_force"][2 * sleeper:2 * sleeper + 2]


def test_a_void_deeper_than_the_deflection_is_the_track_without_that_spring():
    _, ref = run()
    deflection = ref.envelope["max_displacement"][2 * VOID]
    _, void = run(**{"track.trackbed.voids": [{"sleeper": VOID, "gap": 3 * deflection}]})
    k, c = [70e6] * 40, [60e3] * 40
    k[VOID], c[VOID] = 1e-3, 0.0  # the linear model with the spring-damper (all but) removed
    _, cut = run(**{"track.trackbed.both.stiffness": k, "track.trackbed.both.damping": {"viscous": c}})
    assert np.all(end_force(void, VOID) == 0.0)
    np.testing.assert_allclose(void.contact_force, cut.contact_force, rtol=1e-6, atol=1e-3)
    mask = np.ones(80, bool)
    mask[2 * VOID:2 * VOID + 2] = False
    np.testing.assert_allclose(void.envelope["max_ballast_force"][mask], cut.envelope["max_ballast_force"][mask],
                               rtol=1e-6)
    assert np.all(void.support_events[:, 1] == 0)


def test_a_shallow_void_closes_and_the_neighbours_carry_more():
    _, ref = run()
    deflection = ref.envelope["max_displacement"][2 * VOID]
    gap = 0.4 * deflection
    _, void = run(**{"track.trackbed.voids": [{"sleeper": VOID, "gap": gap}]})
    f_void, f_ref = end_force(void, VOID), end_force(ref, VOID)
    assert np.all(f_void > 0) and np.all(f_void < 0.9 * f_ref)
    for n in (VOID - 1, VOID + 1):
        assert np.all(end_force(void, n) > 1.03 * end_force(ref, n))
    assert np.all(void.support_events[:, 1] >= 1)  # the gap closed
    # once closed, the spring carries k (z - gap): its largest force says so
    z = void.envelope["max_displacement"][2 * VOID]
    np.testing.assert_allclose(f_void, 70e6 * (z - gap), rtol=0.05)


def test_voids_cost_at_most_twice_the_run_time():
    run()  # compiled
    _, ref = run()
    _, void = run(**{"track.trackbed.voids": [{"sleeper": s, "gap": 2e-4} for s in (18, 20, 22)]})
    assert void.timing["loop_s"] < 2.0 * ref.timing["loop_s"]


def test_static_active_set_matches_brute_force_enumeration():
    """Static supports on a voided, tensionless track, against a direct search over
    which springs touch, with dense solves."""
    p, _ = run(**{"track.trackbed.tensionless": True, "solver.distance": 0.1,
                  "track.trackbed.voids": [{"sleeper": VOID, "gap": 2e-4}, {"sleeper": VOID + 1, "gap": 1e-5}]})
    tr = p.track
    nl = supports.nonlinear_springs(tr)
    f = np.zeros(tr.ndof)
    idx, w = tr.contact_vector(0, float(tr.sleeper_x[VOID]))
    np.add.at(f, idx[idx >= 0], 100e3 * w[idx >= 0])
    idx, w = tr.contact_vector(1, float(tr.sleeper_x[VOID]))
    np.add.at(f, idx[idx >= 0], 100e3 * w[idx >= 0])

    def loaded(solve, u_const):
        return solve(f) + u_const, None

    u, _, r = supports.static_active_set(tr.stiffness, nl, loaded)
    # brute force: springs in K as in their usual state, corrections by fixed point on dense solves
    k = tr.stiffness.toarray()
    t = nl.rows.toarray()
    touching = nl.usual_contact.copy()
    for _ in range(20):
        dk = np.where(touching, nl.k - nl.kl, -nl.kl)
        const = np.where(touching, nl.k * nl.gap, nl.p0)
        ch = touching != nl.usual_contact
        u_ref = np.linalg.solve(k + t[ch].T @ np.diag(dk[ch]) @ t[ch], f + t[ch].T @ const[ch])
        now = (t @ u_ref > nl.g_eff)
        if np.array_equal(now, touching):
            break
        touching = now
    np.testing.assert_allclose(u, u_ref, rtol=1e-9, atol=1e-12)
    assert np.count_nonzero(r) >= 2  # the deep void stays open, the shallow one closes
    assert nl.p0.max() > 0


def test_the_step_loop_holds_a_static_state_with_open_and_closed_springs():
    """A stationary load on a voided tensionless track starts in its static state;
    the compiled loop (Newton with the springs as unknowns) must keep it."""
    changes = {"track.trackbed.tensionless": True,
               "track.trackbed.voids": [{"sleeper": VOID, "gap": 2e-3}, {"sleeper": VOID + 1, "gap": 1e-5}],
               "vehicle": None, "load": {"static": 100e3, "position": float(0.6 * VOID), "speed": 0.0},
               "solver.distance": None, "solver.duration": 0.01}
    sc = schema.Scenario.model_validate(plain_line(**changes))
    sol = coupled.solve(prepare(sc).problem)
    f = sol.ballast_force
    np.testing.assert_allclose(f[-1], f[0], atol=1e-6 * np.abs(f).max())
    assert f[0, 2 * VOID] == 0.0 and f[0, 2 * VOID + 2] > 0


def test_tensionless_sleepers_lift_ahead_of_a_heavy_wheel():
    """With a light track (little preload) the uplift ahead of the wheel lifts sleepers
    off the ballast: the tensionless force never drops below -preload."""
    p, sol = run(**{"track.trackbed.tensionless": True, "track.trackbed.both.stiffness": 250e6,
                    "track.sleepers.mass": 60.0, "track.pads.vertical_stiffness": 2e9, "vehicle.axle_load": 300e3})
    nl = sol.nonlinear_springs
    low = sol.support_envelope["min_force"][nl.sup]
    assert np.any(sol.support_events[:, 0] > 0)
    tol = 1e-6 * sol.static_force.max()  # the solver's force tolerance
    np.testing.assert_array_less(-nl.p0 - tol, low)
    lifted = sol.support_events[:, 0] > 0
    np.testing.assert_allclose(low[lifted], -nl.p0[lifted], atol=tol)


def test_a_very_stiff_semi_flexible_bearer_behaves_as_the_rigid_sleeper():
    _, rigid = run()
    _, stiff = run(**{"track.sleepers.model": "semi-flexible", "track.sleepers.section": {"e": 4.3e15, "g": 1.9e15}})
    np.testing.assert_allclose(stiff.contact_force.max(), rigid.contact_force.max(), rtol=2e-3)
    np.testing.assert_allclose(stiff.envelope["max_ballast_force"], rigid.envelope["max_ballast_force"], rtol=5e-3,
                               atol=5.0)


def test_flexible_bearer_converges_with_its_elements():
    _, coarse = run(**{"track.sleepers.model": "flexible", "track.sleepers.elements": 12})
    _, fine = run(**{"track.sleepers.model": "flexible", "track.sleepers.elements": 24})
    np.testing.assert_allclose(coarse.envelope["max_ballast_force"][2 * VOID:2 * VOID + 2],
                               fine.envelope["max_ballast_force"][2 * VOID:2 * VOID + 2], rtol=0.01)
    np.testing.assert_allclose(coarse.contact_force.max(), fine.contact_force.max(), rtol=2e-3)


def test_bearer_moment_rows_give_minus_ei_curvature():
    p, _ = run(**{"track.sleepers.model": "flexible", "solver.distance": 0.1})
    tr = p.track
    idx, coef = tr.bearer_observations()
    c = 1e-4  # w = c y^2: the ends lower than the centre, i.e. hogging
    u = np.zeros(tr.ndof)
    u[tr.bearer_dof[:, 0]] = c * tr.bearer_y ** 2
    u[tr.bearer_dof[:, 1]] = 2 * c * tr.bearer_y
    n_bn, n_be = tr.bearer_dof.shape[0], tr.bearer_elements.shape[0]
    rows = (np.where(idx >= 0, u[np.maximum(idx, 0)], 0.0) * coef).sum(axis=1)
    ei = 43e9 * 1.104e-4
    np.testing.assert_allclose(rows[n_bn:n_bn + n_be], -2 * c * ei, rtol=1e-6)
    np.testing.assert_allclose(rows[n_bn + n_be:], -2 * c * ei * 0.165 / 2 / 1.104e-4, rtol=1e-6)


def test_beam_bearer_support_weights_keep_each_end_total():
    for kind in ("semi-flexible", "flexible"):
        for pattern in ("constant", "variable 1", "variable 2", [0.2, 1, 0, 1, 3]):
            b = bearer.track_bearer(kind, 2.6, 1.5, 300.0, schema.BeamSection().model_dump(), pattern, 0.4)
            np.testing.assert_allclose(b.weights.sum(axis=0), 1.0)
            assert b.nodes_y[0] == pytest.approx(-0.75 - 0.7) and b.nodes_y[-1] == pytest.approx(1.15)
    semi = bearer.track_bearer("semi-flexible", 2.75, 1.5, 300.0, schema.BeamSection().model_dump())
    np.testing.assert_allclose(semi.weights[:, 0], [0.4, 0.4, 0.2, 0, 0])  # K_end / 2.5 each (§6.5)


@pytest.mark.parametrize("change, message", [
    ({"track.sleepers.model": "flexible", "track.sleepers.length": 1.4}, "not longer than the gauge"),
    ({"track.sleepers.model": "semi-flexible", "track.sleepers.six_foot_overhang": 1.2}, "outside the bearer"),
    ({"track.trackbed.voids": [{"sleeper": 3, "gap": -1e-3}]}, "-0.001 is out of range: it must be at least 0 m"),
    ({"track.sleepers.model": "flexible", "track.sleepers.pattern": "centre bound"}, "unknown support pattern"),
    ({"track.trackbed.voids": [{"sleeper": 99, "gap": 1e-3}]}, "sleeper 99 does not exist"),
])
def test_bad_bearer_and_void_input(tmp_path, change, message):
    import yaml

    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(plain_line(**change)))
    res = CliRunner().invoke(app, ["simulate", str(path), "-o", str(tmp_path / "r.h5"), "-q"])
    assert res.exit_code == 2, res.output
    assert message in res.output and "bad.yaml" in res.output
    assert not (tmp_path / "r.h5").exists()


def test_summary_shows_support_events_and_bearer_maxima(tmp_path):
    import yaml

    path = tmp_path / "void.yaml"
    path.write_text(yaml.safe_dump(plain_line(**{
        "track.sleepers.model": "semi-flexible", "track.trackbed.voids": [{"sleeper": VOID, "gap": 1e-4}]})))
    out = tmp_path / "void.h5"
    runner = CliRunner()
    assert runner.invoke(app, ["simulate", str(path), "-o", str(out), "-q"]).exit_code == 0
    for table, column in (("supports", "gap_closures"), ("bearers", "max_sagging")):
        res = runner.invoke(app, ["summary", str(out), "--table", table, "--format", "csv"])
        assert res.exit_code == 0
        assert column in res.output
    from vtirun.io import hdf5

    s = hdf5.read_run_summary(out)
    assert s.supports["gap_closures"][s.supports["nonlinear"] == 1].min() >= 1
    assert s.bearers["max_moment"].max() > 0
