"""The Newmark step loop: energy conservation, and agreement with an independent
reference implementation of the coupled vehicle-track step."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import plain_line

from vtirun.build import prepare
from vtirun.config.schema import Scenario
from vtirun.linalg import banded
from vtirun.solver.coupled import free_response, solve, static_state
from vtirun.solver.newmark import Newmark


def undamped_track():
    sc = plain_line(**{"track.pads.damping": {"viscous": 0.0}, "track.trackbed.both.damping": {"viscous": 0.0},
                       "track.sleepers.count": 20, "vehicle.start": 5.0, "solver.distance": 1.0})
    return prepare(Scenario.model_validate(sc)).problem


def test_average_acceleration_conserves_energy():
    """E = v'Mv/2 + u'Ku/2 stays constant to 1e-6 over 10,000 steps (the trapezoidal
    rule conserves it exactly for a linear undamped system)."""
    p = undamped_track()
    tr = p.track
    assert tr.damping.nnz == 0 or abs(tr.damping).max() == 0
    f = np.zeros(tr.ndof)
    idx, w = tr.contact_vector(0, 5.1)
    f[idx] = 1e5 * w
    u0 = spla.spsolve(sp.csc_matrix(tr.stiffness), f)  # release from a static deflection
    us, vs = free_response(tr, Newmark(2e-5), u0, np.zeros_like(u0), 10_000, every=500)
    energy = 0.5 * np.einsum("ti,ij,tj->t", vs, tr.mass.toarray(), vs) + \
        0.5 * np.einsum("ti,ij,tj->t", us, tr.stiffness.toarray(), us)
    assert np.ptp(energy) / energy[0] < 1e-6
    assert np.max(np.abs(vs[1:])) > 1e-3  # it did vibrate


def reference_run(p, n_steps):
    """A direct implementation: per step the full track system is solved with
    SuperLU for the current contact force and the contact force is iterated by
    fixed-point on the Hertz law until the force changes by < 1e-9 relative
    (the staggered scheme of the thesis §5.3.3)."""
    tr, vm, nm = p.track, p.vehicle, p.newmark
    dt = nm.dt
    a0, a1, a2, a3, a4, a5, a6, a7 = nm.constants
    lu = spla.splu(sp.csc_matrix(nm.effective(tr.mass, tr.damping, tr.stiffness)))
    kv = nm.effective(vm.mass, vm.damping, vm.stiffness)
    fac = banded.factorize(tr.stiffness)
    dt_ = dt
    def ramp(n):  # the lead-in: each wheel's irregularity weighted (1 - cos)/2 over its first lead_in
        s = min(p.speed * n * dt / p.lead_in, 1.0) if p.lead_in > 0 else 1.0
        return 0.5 * (1.0 - np.cos(np.pi * s))

    x0 = p.start_x + vm.wheel_x
    eta0 = p.irregularity(vm.wheel_rail, x0) * ramp(0)
    s0 = static_state(p, fac.solve, p.start_x, eta=eta0)
    # the start velocity is the smooth bowl's: the wheels keep their start irregularity at +-dt
    sp_ = static_state(p, fac.solve, p.start_x + p.speed * dt_, eta=eta0)
    sm_ = static_state(p, fac.solve, p.start_x - p.speed * dt_, eta=eta0)
    u, uv, force = s0.track.copy(), s0.vehicle.copy(), s0.force.copy()
    v = (sp_.track - sm_.track) / (2 * dt_)
    vv = (sp_.vehicle - sm_.vehicle) / (2 * dt_)
    a = spla.splu(sp.csc_matrix(tr.mass)).solve(-(tr.damping @ v))
    av = np.linalg.solve(vm.mass, -(vm.damping @ vv))
    out = [force.copy()]
    for n in range(1, n_steps + 1):
        x = p.start_x + vm.wheel_x + p.speed * n * dt
        nmat = np.zeros((tr.ndof, vm.n_wheels))
        for w in range(vm.n_wheels):
            idx, wt = tr.contact_vector(int(vm.wheel_rail[w]), x[w])
            keep = idx >= 0  # constrained DOFs carry no load
            nmat[idx[keep], w] += wt[keep]
        eta = p.irregularity(vm.wheel_rail, x) * ramp(n)
        hist_t = tr.mass @ (a0 * u + a2 * v + a3 * a) + tr.damping @ (a1 * u + a4 * v + a5 * a)
        hist_v = vm.load + vm.mass @ (a0 * uv + a2 * vv + a3 * av) + vm.damping @ (a1 * uv + a4 * vv + a5 * av)
        for _ in range(200):
            un = lu.solve(hist_t + nmat @ force)
            uvn = np.linalg.solve(kv, hist_v - vm.contact_rows.T @ force)
            delta = vm.contact_rows @ uvn - nmat.T @ un - eta
            new = (np.maximum(delta, 0) / p.k_hertz) ** 1.5
            done = np.max(np.abs(new - force)) < 1e-9 * np.max(s0.force)
            force = 0.5 * force + 0.5 * new  # relaxed: plain fixed point can oscillate
            if done:
                break
        un = lu.solve(hist_t + nmat @ force)
        uvn = np.linalg.solve(kv, hist_v - vm.contact_rows.T @ force)
        acc = a0 * (un - u) - a2 * v - a3 * a
        v, a, u = v + a6 * a + a7 * acc, acc, un
        acc = a0 * (uvn - uv) - a2 * vv - a3 * av
        vv, av, uv = vv + a6 * av + a7 * acc, acc, uvn
        out.append(force.copy())
    return np.array(out)


BOGIE = {"vehicle.wheelsets": [{"x": 0.0, "mass": 1500.0}, {"x": -1.8, "mass": 1500.0}],
         "vehicle.bogies": [{"x": -0.9, "mass": 2500.0, "wheelsets": [0, 1],
                             "primary": {"stiffness": 1e6, "damping": 1e4}}]}
CASES = {
    "bogie over a dipped joint": {
        **BOGIE, "excitation": {"kind": "dipped_joint", "position": 5.2, "dip_angle": 0.01, "half_length": 0.3}},
    "car body, pinned rail ends, uneven supports, wheel lift-off": {
        **BOGIE, "vehicle.axle_load": None,
        "vehicle.car_body": {"mass": 12000.0, "secondary": {"stiffness": 4e5, "damping": 2e4}},
        "track.boundary": "pinned",
        "track.sleepers": {"positions": [0.0, 0.6, 1.25, 1.8, 2.4, 3.1, 3.6, 4.2, 4.8, 5.4, 6.1, 6.6, 7.2, 7.8,
                                         8.4, 9.0], "mass": 300.0, "length": 2.5},
        "track.trackbed": {"cess": {"stiffness": 40e6, "damping": {"viscous": 5e4}},
                           "six_foot": {"stiffness": {"table": {"x": [0, 9.0], "value": [40e6, 120e6]}},
                                        "damping": {"loss_factor": 1.0, "frequency": 60.0}}},
        "excitation": {"kind": "dipped_joint", "position": 5.15, "dip_angle": 0.06, "half_length": 0.1,
                       "rails": ["right"]}},
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_compiled_step_matches_reference_implementation(case):
    """Across many element boundaries; the second case lifts a wheel off the rail."""
    sc = plain_line(**{"track.sleepers.count": 16, "vehicle.start": 5.0, "vehicle.speed": 30.0,
                       "solver.distance": 0.3, **CASES[case]})
    p = prepare(Scenario.model_validate(sc)).problem
    n = 600
    ref = reference_run(p, n)
    from dataclasses import replace
    sol = solve(replace(p, n_steps=n, tolerance=1e-10))
    assert np.max(np.abs(sol.contact_force - ref)) < 1e-6 * ref.max()
    assert ref.max() > 1.2 * ref[0].max()  # the joint was felt
    if "lift-off" in case:
        assert np.any(ref == 0.0)


def test_kernel_structures_are_checked_against_their_declaration():
    """The kernel's arguments are built by keyword and checked against one declaration
    per structure: a wrong dtype, a wrong number of dimensions or a missing field is an
    error in Python, before anything is compiled; the unused ones are empty."""
    from vtirun.solver import structures as st

    ctl = dict(dt=1e-5, nm=np.zeros(8), tol_force=1.0, max_iter=5, decimation=1, env_start=0, force_limit=np.inf)
    assert st.make(st.Control, **ctl).max_iter == 5
    with pytest.raises(TypeError, match="Control.nm must be a float64 array"):
        st.make(st.Control, **{**ctl, "nm": np.zeros(8, np.float32)})
    with pytest.raises(TypeError, match="Control.nm must be a float64 array of 1 dimensions"):
        st.make(st.Control, **{**ctl, "nm": np.zeros((2, 4))})
    with pytest.raises(TypeError, match=r"missing fields \['dt'\]"):
        st.make(st.Control, **{k: v for k, v in ctl.items() if k != "dt"})
    c3 = st.empty(st.Profile)
    assert not c3.on and c3.packed.shape == (0, 0, 0, 0) and c3.fi.dtype == np.int64
