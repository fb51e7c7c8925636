"""Vehicle-track time integration: static start, one factorisation, compiled steps."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vtirun.model.track import PHI, Z, TrackModel
from vtirun.model.vehicle import VehicleModel
from vtirun.linalg import banded
from vtirun.solver import contact3d, kernel, static, supports
from vtirun.solver.newmark import Newmark
from vtirun.solver.problem import Contact3D, Problem  # noqa: F401  (part of this module's interface)
from vtirun.errors import NumericalFailure


@dataclass(frozen=True)
class Solution:
    """Raw time-domain output of a run.

    time (n_t,) [s] and wheel arrays (n_t, n_w) at every step; sleeper-end and
    pad arrays (n_h, 2 n_s) every ``decimation`` steps (time_hist (n_h,));
    envelopes per sleeper end (2 n_s,): max displacement [m], max |velocity|
    [m/s], max |acceleration| [m/s^2], max ballast force [N], max ballast energy
    F_b*z_b [J], dissipated trackbed damper energy [J]; pad_force_max (2 n_s,) [N].
    support_envelope: per trackbed spring (n_sup,) max/min compression [m] and
    max/min dynamic force [N]; support_events (n_j, 3) per nonlinear spring: lift-offs,
    gap closures, first closing step (-1: never); bearer_envelope (2, n_o): max and
    min of the rows of :meth:`TrackModel.bearer_observations`.
    """

    time: np.ndarray
    wheel_x: np.ndarray
    contact_force: np.ndarray
    wheel_z: np.ndarray
    rail_z: np.ndarray
    irregularity: np.ndarray
    time_hist: np.ndarray
    end_z: np.ndarray
    ballast_force: np.ndarray
    pad_force: np.ndarray
    envelope: dict[str, np.ndarray]
    pad_force_max: np.ndarray
    static_force: np.ndarray
    iterations: np.ndarray
    timing: dict[str, float]
    support_envelope: dict[str, np.ndarray] | None = None
    support_events: np.ndarray | None = None
    nonlinear_springs: supports.NonlinearSprings | None = None
    bearer_envelope: np.ndarray | None = None
    contact: np.ndarray | None = None  # (n_t, n_w, N_OUT) 3-D contact quantities, see contact3d.OUTPUTS
    #: b (ndof,) -> K^-1 b with the run's factor of the static stiffness, for the
    #: post-processing's static solves (one factorisation of K per run)
    static_solve: Callable[[np.ndarray], np.ndarray] | None = None


SUPPORT_ENVELOPES = ("max_compression", "min_compression", "max_force", "min_force")

ENVELOPES = ("max_displacement", "max_velocity", "max_acceleration", "max_ballast_force",
             "max_ballast_energy", "dissipated_energy", "max_ballast_power")


class ContactLost(NumericalFailure):
    """A wheelset of a 3-D run found no rail surface under it (e.g. it left the table's range)."""


#: a run whose contact Newton stopped at max_iterations in more than this share of its
#: steps fails: its forces are not the solution (a few such steps only warn)
UNCONVERGED = 0.01

#: a contact force this many times the largest static wheel load is no impact but a
#: diverged step (measured impacts reach 3-4 times, Jenkins's P1 on a severe dip ~6)
DIVERGED = 1000.0


class Diverged(NumericalFailure):
    """The state of a run became NaN or infinite; the message names the time, the wheel
    and the likely cause."""


def lead_in_ramp(travelled: np.ndarray, length: float) -> np.ndarray:
    """Weight (same shape) of the irregularity after ``travelled`` [m] of a wheel's
    travel: (1 - cos)/2 from 0 to 1 over ``length`` [m], so that the wheel starts on a
    smooth rail with no slope and meets the full irregularity without a jolt."""
    if length <= 0:
        return np.ones_like(travelled, dtype=float)
    s = np.clip(np.asarray(travelled, float) / length, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(np.pi * s))


def _contact3d_args(c3: "Contact3D | None", tr: TrackModel, vm: VehicleModel | None, pidx, n_steps: int):
    """The kernel's 3-D contact arguments, and its contact output (n_t, n_w, N_OUT)."""
    nw, nv = (0, 0) if vm is None else (vm.n_wheels, vm.n_dof)
    if c3 is None:
        ws = (np.zeros((1, 2, 1, 2)), np.zeros(1), np.zeros(6), np.zeros(len(contact3d.FIELDS), np.int64), np.zeros((0, 4), np.int64),
              -np.ones((2, 1, 4), np.int64), np.zeros((2, 1)))
        out = np.zeros((0, nw, contact3d.N_OUT))
        return (False,) + ws + contact3d.workspace(1, nw, nv) + (False, out), out
    ws = (np.ascontiguousarray(c3.packed), np.ascontiguousarray(c3.x_tab, float),
          np.array([c3.y_start, c3.y_step, c3.nominal_radius, c3.friction, c3.shear_modulus,
                    abs(vm.contact_rows[0, vm.wheelset_dofs[0, 2]])]),
          np.asarray(c3.fields, np.int64), np.ascontiguousarray(vm.wheelset_dofs, np.int64),
          np.ascontiguousarray(pidx(tr.rail_dof)), np.ascontiguousarray(tr.lateral_shear_parameter))
    out = np.zeros((n_steps + 1, nw, contact3d.N_OUT))
    return (True,) + ws + contact3d.workspace(c3.packed.shape[0], nw, nv) + (bool(c3.two_point), out), out


def shared_pattern(m: sp.spmatrix, c: sp.spmatrix, perm: np.ndarray):
    """M and C permuted to perm and stored on their union CSR pattern.

    Returns (m_data, c_data, indices, indptr) with int64 indices, so that one pass
    over the pattern forms M w1 + C w2 in the step loop.
    """
    mp = sp.csr_matrix(m)[perm][:, perm]
    cp = sp.csr_matrix(c)[perm][:, perm]
    pattern = (abs(mp) + abs(cp)).tocsr()
    pattern.sort_indices()
    n = pattern.shape[0]
    rows = np.repeat(np.arange(n), np.diff(pattern.indptr))
    keys = rows * n + pattern.indices
    out = []
    for x in (mp.tocoo(), cp.tocoo()):
        data = np.zeros(pattern.nnz)
        np.add.at(data, np.searchsorted(keys, x.row.astype(np.int64) * n + x.col), x.data)
        out.append(data)
    return out[0], out[1], pattern.indices.astype(np.int64), pattern.indptr.astype(np.int64)


def _contact_vectors(track: TrackModel, rails: np.ndarray, x: np.ndarray):
    return [track.contact_vector(int(r), float(xx)) for r, xx in zip(rails, x)]


def static_state(p: Problem, solve_k, x_ref: float, t: float = 0.0, u_const=None,
                 eta: np.ndarray | None = None) -> static.StaticState:
    """Static equilibrium with the vehicle reference at x_ref [m] (and, for applied
    loads, their value at time t [s]) on the linear track; u_const (ndof,) [m]: the
    displacement of a constant load on the track, added to the state; eta (n_w,) [m]:
    the irregularity under the wheels, by default the (ramped) one at x_ref."""
    vm, tr = p.vehicle, p.track
    x = x_ref + vm.wheel_x
    contact = _contact_vectors(tr, vm.wheel_rail, x)
    shift = np.zeros(tr.ndof) if u_const is None else u_const
    if p.applied is not None:
        force = p.applied(np.array([t]))[0]
        n_mat = static.load_matrix(contact, tr.ndof)
        return static.StaticState(solve_k(n_mat @ force) + shift, np.zeros(vm.n_dof), force)
    guess = vm.axle_loads[vm.wheel_set] / 2.0
    # a constant load on the track (from the supports' states) deflects the rail under the wheels
    if eta is None:
        eta = p.irregularity(vm.wheel_rail, x) * lead_in_ramp(np.full(x.shape, x_ref - p.start_x), p.lead_in)
    eta = eta + np.array([np.dot(w[i >= 0], shift[i[i >= 0]]) for i, w in contact])
    vert = np.arange(vm.n_dof)
    if p.contact3d is not None:
        # the lateral plane is decoupled in the vehicle's matrices; its start is given
        vert = np.flatnonzero([not n.endswith((".y", ".yaw")) for n in vm.dof_names])
    roll = np.zeros(vm.wheelset_dofs.shape[0]) if vm.wheelset_dofs is not None else np.zeros(0)
    for _ in range(30):
        # the contact depends on the wheelset roll the equilibrium gives: iterate to a fixed point
        if p.contact3d is not None:
            gap, k_hertz = profile_contact(p, x, roll)
            eta_w = eta + gap
        else:
            eta_w, k_hertz = eta, p.k_hertz
        s = static.equilibrium(solve_k, tr.ndof, contact, vm.stiffness[np.ix_(vert, vert)], vm.load[vert],
                               vm.contact_rows[:, vert], eta_w, k_hertz, guess)
        u_v = np.zeros(vm.n_dof)
        u_v[vert] = s.vehicle
        if p.contact3d is None:
            break
        new = u_v[vm.wheelset_dofs[:, 2]]
        if np.max(np.abs(new - roll)) < 1e-9:
            break
        roll, guess = new, s.force
    if p.initial_lateral is not None:
        u_v[vm.wheelset_dofs[:, 1]] = p.initial_lateral
    return static.StaticState(s.track + shift, u_v, s.force)


def profile_contact(p: Problem, x: np.ndarray, roll: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Table gap (n_w,) [m] and vertical Hertz constant (n_w,) of every wheel at
    positions x (n_w,) [m], for the wheelsets' initial lateral displacement and their
    roll (n_ws,) [rad]: the formulas of :func:`vtirun.solver.contact3d.step_contact`."""
    c3, vm = p.contact3d, p.vehicle
    from vtirun.solver.contact3d import FIELDS

    gi, ai, ki = (int(c3.fields[FIELDS.index(n)]) for n in ("gap", "angle", "k_h"))
    y0 = np.zeros(vm.wheelset_dofs.shape[0]) if p.initial_lateral is None else p.initial_lateral
    h = abs(vm.contact_rows[0, vm.wheelset_dofs[0, 2]])
    gap, kh = np.zeros(vm.n_wheels), np.zeros(vm.n_wheels)
    for w in range(vm.n_wheels):
        k = vm.wheel_set[w]
        look = c3.lookup(float(x[w]), float(y0[k]), float(roll[k]))
        side = vm.wheel_rail[w]
        s = -1.0 if side == 0 else 1.0
        gap[w] = look[gi, side] + s * h * roll[k]
        kh[w] = look[ki, side] / np.cos(look[ai, side] - s * roll[k]) ** (5.0 / 3.0)
    return gap, kh


def lateral_start_load(p: Problem, s0: static.StaticState) -> np.ndarray:
    """The rails' share (ndof,) [N] of the contact's explicit loads in the static state
    (the normal forces' lateral parts spread the rails), so that a 3-D run starts with
    the rails deflected sideways by them instead of springing apart at t = 0."""
    tr, vm = p.track, p.vehicle
    args, _ = _contact3d_args(p.contact3d, tr, vm, lambda idx: np.asarray(idx), 0)
    (_, packed, xtab, par, fi, ws, rail, phi_lat, look, herm, kh, irr, theta, fv, exi, exv, out, status,
     irr2, kh2, two, _) = args
    x = p.start_x + vm.wheel_x
    contact3d.step_contact(packed, xtab, par[0], par[1], par[2], fi, par[3], par[4], float(p.speed), par[5],
                           np.ascontiguousarray(x), s0.force.copy(), theta, ws, s0.vehicle, np.zeros(vm.n_dof),
                           s0.track, tr.nodes_x, rail, phi_lat, np.ascontiguousarray(tr.shear_parameter), look, herm,
                           kh, irr, fv, exi, exv, out, status, two, irr2, kh2)
    f = np.zeros(tr.ndof)
    keep = exi >= 0
    np.add.at(f, exi[keep], exv[keep])
    return f


def static_state_with_springs(p: Problem, solve_k, x_ref: float, t: float, nl: supports.NonlinearSprings,
                              eta: np.ndarray | None = None) -> tuple[static.StaticState, np.ndarray]:
    """:func:`static_state` with the nonlinear trackbed springs ``nl`` in consistent
    states, and their corrections r (n_j,) [N] (see :mod:`vtirun.solver.supports`)."""
    if nl.size == 0:
        return static_state(p, solve_k, x_ref, t, eta=eta), np.zeros(0)

    def loaded(solve, u_const):
        s = static_state(p, solve, x_ref, t, u_const, eta)
        return s.track, s

    _, s, r = supports.static_active_set(p.track.stiffness, nl, loaded)
    return s, r


def solve(p: Problem, progress: Callable[[int, int], None] | None = None, chunk: int = 4000) -> Solution:
    """Integrate the problem over p.n_steps steps; progress(done, total) is called between chunks."""
    t0 = time.perf_counter()
    tr, vm, nmk = p.track, p.vehicle, p.newmark
    dt = nmk.dt
    _check_matrices(p)
    k_fac = banded.factorize(tr.stiffness)
    nl = supports.nonlinear_springs(tr)
    s0, r0 = static_state_with_springs(p, k_fac.solve, p.start_x, 0.0, nl)
    if p.contact3d is not None:
        s0 = static.StaticState(s0.track + k_fac.solve(lateral_start_load(p, s0)), s0.vehicle, s0.force)
    _check_start(p, s0)
    # the static deflection bowl already travels at the vehicle speed at t = 0; the
    # wheels keep their start irregularity there, so the start velocity is the smooth
    # bowl's: the slope of a rough rail would give each wheel a velocity that no
    # equilibrium holds and start a free wheel-on-track oscillation
    eta0 = _start_irregularity(p)
    sp_, _ = static_state_with_springs(p, k_fac.solve, p.start_x + p.speed * dt, dt, nl, eta0)
    sm_, _ = static_state_with_springs(p, k_fac.solve, p.start_x - p.speed * dt, -dt, nl, eta0)
    v_t = (sp_.track - sm_.track) / (2 * dt)
    v_v = (sp_.vehicle - sm_.vehicle) / (2 * dt)
    if p.applied is not None:
        # the damping force of the moving deflection is part of the equilibrium: with
        # K u0 + C v0 = F0 the start is consistent (a0 = 0), where the quasi-static
        # state alone would start with the jolt M a0 = -C v0
        s0 = static.StaticState(s0.track - k_fac.solve(tr.damping @ v_t), s0.vehicle, s0.force)
        a_t = np.zeros(tr.ndof)
    else:
        a_t = spla.splu(sp.csc_matrix(tr.mass)).solve(-(tr.damping @ v_t))
    a_v = np.linalg.solve(vm.mass, -(vm.damping @ v_v))
    t_static = time.perf_counter() - t0

    keff = nmk.effective(tr.mass, tr.damping, tr.stiffness)
    fac = banded.factorize(keff)
    perm, ip = fac.perm, fac.iperm
    m_data, c_data, mc_ind, mc_ptr = shared_pattern(tr.mass, tr.damping, perm)

    def pidx(idx):
        idx = np.asarray(idx)
        return np.where(idx >= 0, ip[np.maximum(idx, 0)], -1)

    kv_eff = nmk.effective(vm.mass, vm.damping, vm.stiffness)
    n_steps = p.n_steps
    nw = vm.n_wheels
    time_ = np.arange(n_steps + 1) * dt
    wheel_x = p.start_x + vm.wheel_x[None, :] + p.speed * time_[:, None]
    eta = p.irregularity(np.broadcast_to(vm.wheel_rail, wheel_x.shape).ravel(), wheel_x.ravel()).reshape(wheel_x.shape)
    eta = np.ascontiguousarray(eta * lead_in_ramp(p.speed * time_, p.lead_in)[:, None])

    given = (np.ascontiguousarray(p.applied(time_), dtype=float) if p.applied is not None
             else np.zeros((0, nw)))
    sup = tr.supports
    sup_nl = -np.ones(sup.k.size, np.int64)
    sup_nl[nl.sup] = np.arange(nl.size)
    nl_cols, nl_span, nl_g = supports.compliance(nl, fac.solve, perm)
    # the corrections of the start state include the damper force of its velocity
    nl_r = nl.correction(nl.rows @ s0.track, nl.rows @ v_t) if nl.size else r0.copy()
    nl_events = np.zeros((nl.size, 3), np.int64)
    nl_events[:, 2] = -1
    obs_idx, obs_coef = tr.bearer_observations()
    c3_args, out_contact = _contact3d_args(p.contact3d, tr, vm, pidx, n_steps)
    status = np.zeros(3, np.int64)  # the kernel stops with (code, wheel, step) in it
    pad_idx, pad_coef = tr.pad_map()
    n_e, n_p = 2 * tr.sleeper_x.size, pad_idx.shape[0]
    n_hist = n_steps // p.decimation + 1
    out_force = np.zeros((n_steps + 1, nw))
    out_wz, out_rz = np.zeros_like(out_force), np.zeros_like(out_force)
    out_end_z, out_end_f = np.zeros((n_hist, n_e)), np.zeros((n_hist, n_e))
    out_pad_f = np.zeros((n_hist, n_p))
    env_end = np.zeros((7, n_e))
    env_end[[0, 3, 4, 6]] = -np.inf
    env_pad = np.full((1, n_p), -np.inf)
    env_sup = np.array([[-np.inf], [np.inf], [-np.inf], [np.inf]]) * np.ones(sup.k.size)
    env_obs = np.array([[-np.inf], [np.inf]]) * np.ones(obs_idx.shape[0])
    out_iter = np.zeros(n_steps + 1, np.int64)
    cols, span, elem, ez_prev = kernel.workspace(nw, tr.ndof, n_e)

    u, v, a = s0.track[perm].copy(), v_t[perm].copy(), a_t[perm].copy()
    uv, vv, av = s0.vehicle.copy(), v_v.copy(), a_v.copy()
    force = s0.force.copy()
    args_static = (
        m_data, c_data, mc_ind, mc_ptr,
        fac.ut, fac.urow, fac.inv_diag, fac.bandwidth, dt, nmk.constants, u, v, a,
        np.linalg.inv(kv_eff), vm.mass, vm.damping, vm.load, np.ascontiguousarray(vm.contact_rows),
        uv, vv, av,
        np.ascontiguousarray(p.start_x + vm.wheel_x), float(p.speed), vm.wheel_rail, tr.nodes_x,
        np.ascontiguousarray(pidx(tr.rail_dof[:, :, Z])), np.ascontiguousarray(pidx(tr.rail_dof[:, :, PHI])),
        np.ascontiguousarray(tr.shear_parameter), eta, np.asarray(p.k_hertz, float), given, force,
        float(p.tolerance * np.max(s0.force)), int(p.max_iterations),
        pidx(sup.idx), sup.coef, sup.k, sup.c, sup.end, sup.weight, sup_nl,
        nl.sup.astype(np.int64), nl_cols, nl_span, nl_g, nl.kl, nl.cl, nl.g_eff, nl.p0, nl_r,
        nl_r != 0.0, nl_events,
        pidx(pad_idx), pad_coef, tr.pad_k.ravel().copy(), tr.pad_c.ravel().copy(),
        pidx(obs_idx), obs_coef,
        *c3_args,
        int(p.decimation), p.lead_in_steps,
        np.inf if p.applied is not None else DIVERGED * float(np.max(s0.force)), status,
        out_force, out_wz, out_rz, out_end_z, out_end_f, out_pad_f, env_end, env_pad, env_sup, env_obs, out_iter,
        cols, span, elem, ez_prev,
    )
    t_setup = time.perf_counter() - t0 - t_static
    t1 = time.perf_counter()
    for start in range(0, n_steps + 1, chunk):
        stop = min(start + chunk, n_steps + 1)
        kernel.run(*args_static, start, stop)
        if status[0] != kernel.OK:
            raise _failure(p, status, out_force)
        if progress is not None:
            progress(stop, n_steps + 1)
    t_loop = time.perf_counter() - t1
    stuck = 0 if p.applied is not None else int(np.count_nonzero(out_iter >= p.max_iterations))
    if stuck > UNCONVERGED * n_steps:
        raise NumericalFailure(f"the contact forces did not converge to the tolerance in {stuck} of {n_steps} steps "
                               f"(max_iterations = {p.max_iterations}, tolerance = {p.tolerance:g}): the result would "
                               "not be the solution; raise solver.max_iterations or check the contact parameters")
    if stuck:
        warnings.warn(f"the contact forces did not converge to the tolerance in {stuck} of {n_steps} steps "
                      f"(max_iterations = {p.max_iterations})", RuntimeWarning, stacklevel=2)
    hist_steps = np.arange(n_hist) * p.decimation
    return Solution(
        time=time_, wheel_x=wheel_x, contact_force=out_force, wheel_z=out_wz, rail_z=out_rz,
        irregularity=eta, time_hist=time_[hist_steps], end_z=out_end_z, ballast_force=out_end_f,
        pad_force=out_pad_f, envelope=dict(zip(ENVELOPES, env_end)), pad_force_max=env_pad[0],
        static_force=s0.force, iterations=out_iter,
        support_envelope=dict(zip(SUPPORT_ENVELOPES, env_sup)), support_events=nl_events,
        nonlinear_springs=nl, bearer_envelope=env_obs,
        contact=out_contact if p.contact3d is not None else None, static_solve=k_fac.solve,
        timing={"static_s": t_static, "setup_s": t_setup, "loop_s": t_loop,
                "bandwidth": float(fac.bandwidth), "ndof": float(tr.ndof)},
    )


def _start_irregularity(p: Problem) -> np.ndarray:
    """The irregularity (n_w,) [m] under each wheel at t = 0 (zero with a lead-in)."""
    vm = p.vehicle
    x = p.start_x + vm.wheel_x
    return p.irregularity(vm.wheel_rail, x) * lead_in_ramp(np.zeros(x.shape), p.lead_in)


def _check_matrices(p: Problem) -> None:
    """NumericalFailure unless the track's and the vehicle's matrices are finite (values
    that are each in range can still overflow when the assembly multiplies them)."""
    tr, vm = p.track, p.vehicle
    for name, m in (("mass", tr.mass), ("damping", tr.damping), ("stiffness", tr.stiffness)):
        if not np.all(np.isfinite(m.data)):
            raise Diverged(f"the track's {name} matrix has non-finite entries: a product of the scenario's values "
                           "overflows (check the stiffnesses, masses and section properties)")
    for name, m in (("mass", vm.mass), ("damping", vm.damping), ("stiffness", vm.stiffness)):
        if not np.all(np.isfinite(m)):
            raise Diverged(f"the vehicle's {name} matrix has non-finite entries: a product of the scenario's values "
                           "overflows")


def _check_start(p: Problem, s0: static.StaticState) -> None:
    for name, arr in (("track displacement", s0.track), ("vehicle state", s0.vehicle), ("contact force", s0.force)):
        if not np.all(np.isfinite(arr)):
            raise Diverged(f"the static start has a non-finite {name}: check the stiffnesses and masses "
                           "of the scenario (a zero or infinite value makes the static system singular)")


def _failure(p: Problem, status: np.ndarray, force: np.ndarray) -> NumericalFailure:
    """The error for the kernel's failure status (code, wheel, step), with the likely cause."""
    vm, dt = p.vehicle, p.newmark.dt
    code, w, step = (int(s) for s in status)
    t = step * dt
    if code == kernel.CONTACT_LOST:
        x = p.start_x + vm.wheel_x[2 * w] + p.speed * t
        return ContactLost(f"wheelset {w} found no rail surface under it at x = {x:.3f} m (t = {t:.4f} s): "
                           "its lateral position left the contact table's range, or the profiles do not meet")
    wheels = [w] if w >= 0 else list(range(vm.n_wheels))
    who = f"wheel {w}" if w >= 0 else "the track state"
    x = p.start_x + vm.wheel_x[wheels[0]] + p.speed * t
    earlier = force[max(step - 200, 0):step, wheels]
    if p.conditionally_stable:
        cause = (f"the Newmark parameters (gamma = {p.newmark.gamma:g}, beta = {p.newmark.beta:g}) are only "
                 "conditionally stable: use gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4 or a smaller time step")
    elif p.applied is None and earlier.size and np.any(earlier == 0.0):
        cause = "a wheel lost contact before it (check the irregularity and the speed)"
    else:
        cause = f"the time step ({dt:.3g} s) may be too coarse for the stiffest part of the model"
    return Diverged(f"the run diverged at t = {t:.5f} s (step {step}): {who} became NaN, infinite or over "
                    f"{DIVERGED:g} times the static wheel load near x = {x:.3f} m; likely cause: {cause}")


def free_response(track: TrackModel, newmark: Newmark, u0: np.ndarray, v0: np.ndarray, n_steps: int,
                  every: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Unloaded track from (u0, v0) (ndof,) through the same compiled step loop.

    Returns the displacement and velocity every ``every`` steps, each of shape
    (n_steps // every + 1, ndof), in the model's DOF numbering.
    """
    fac = banded.factorize(newmark.effective(track.mass, track.damping, track.stiffness))
    perm = fac.perm
    m_data, c_data, mc_ind, mc_ptr = shared_pattern(track.mass, track.damping, perm)
    u, v = u0[perm].copy(), v0[perm].copy()
    a = spla.splu(sp.csc_matrix(track.mass)).solve(-(track.damping @ v0) - track.stiffness @ u0)[perm]
    none_f, none_i = np.zeros(0), np.zeros(0, np.int64)
    e0 = np.zeros((0, 2))
    rail_z = np.full((2, track.nodes_x.size), -1, np.int64)
    n_rec = n_steps // every + 1
    us, vs = np.empty((n_rec, track.ndof)), np.empty((n_rec, track.ndof))
    cols, span, elem, ez_prev = kernel.workspace(0, track.ndof, 0)
    args = (m_data, c_data, mc_ind, mc_ptr, fac.ut, fac.urow, fac.inv_diag, fac.bandwidth, newmark.dt, newmark.constants,
            u, v, a, np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)), none_f, np.zeros((0, 0)),
            none_f.copy(), none_f.copy(), none_f.copy(), none_f.copy(), 0.0, none_i, track.nodes_x, rail_z, rail_z,
            np.ascontiguousarray(track.shear_parameter), np.zeros((n_steps + 1, 0)), none_f.copy(), np.zeros((0, 0)),
            none_f.copy(), 1.0, 1,
            e0.astype(np.int64), e0, none_f.copy(), none_f.copy(), none_i, none_f.copy(), none_i,
            none_i, np.zeros((0, track.ndof)), e0.astype(np.int64), np.zeros((0, 0)), none_f.copy(), none_f.copy(),
            none_f.copy(), none_f.copy(), none_f.copy(), np.zeros(0, np.bool_), np.zeros((0, 3), np.int64),
            np.zeros((0, 3), np.int64), np.zeros((0, 3)), none_f.copy(), none_f.copy(),
            np.zeros((0, 1), np.int64), np.zeros((0, 1)),
            *_contact3d_args(None, track, None, None, 0)[0],
            n_steps + 1, 0, np.inf, np.zeros(3, np.int64),
            np.zeros((n_steps + 1, 0)), np.zeros((n_steps + 1, 0)), np.zeros((n_steps + 1, 0)),
            np.zeros((1, 0)), np.zeros((1, 0)), np.zeros((1, 0)), np.zeros((7, 0)), np.zeros((1, 0)),
            np.zeros((4, 0)), np.zeros((2, 0)),
            np.zeros(n_steps + 1, np.int64), cols, span, elem, ez_prev)
    us[0], vs[0] = u0, v0
    for r in range(1, n_rec):
        kernel.run(*args, (r - 1) * every + 1, r * every + 1)
        us[r, perm], vs[r, perm] = u, v
    return us, vs
