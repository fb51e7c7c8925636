"""Vehicle-track time integration: static start, one factorisation per step size, compiled steps."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vtirun.errors import NumericalFailure
from vtirun.linalg import banded
from vtirun.model import beam
from vtirun.model.track import PHI, THETA, TrackModel, Y, Z
from vtirun.solver import contact3d, kernel, multirate, rows, static, structures, supports
from vtirun.solver.contact_outputs import F_ANGLE, F_GAP, F_K_H
from vtirun.solver.newmark import Newmark
from vtirun.solver.problem import Contact3D, Problem  # noqa: F401  (part of this module's interface)
from vtirun.solver.rows import ENVELOPES, SUPPORT_ENVELOPES  # noqa: F401  (part of this module's interface)
from vtirun.solver.structures import Control, Nonlinear, Outputs, Profile, Supports, Track, Vehicle, Wheels, make


@dataclass(frozen=True)
class Solution:
    """Raw time-domain output of a run.

    time (n_t,) [s] and wheel arrays (n_t, n_w) at every step the run took (not
    uniform in a multi-rate run); sleeper-end and pad arrays (n_h, 2 n_s) every
    ``decimation`` steps (of a coarse step: round(decimation / m)), at time_hist (n_h,);
    envelope: per sleeper end (2 n_s,), by the names of rows.ENVELOPES: max
    displacement [m], max |velocity| [m/s], max |acceleration| [m/s^2], max ballast
    force [N], max ballast energy F_b*z_b [J], dissipated trackbed damper energy [J],
    max ballast power F_b*dz_b/dt [W]; pad_force_max (2 n_s + n_b,) [N]: the pad arrays
    hold the rail pads, then the n_b baseplate pads (TrackModel.pad_rows).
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
    #: the run's factor of the static stiffness K, for the post-processing's static
    #: solves (one factorisation of K per run)
    static_factor: banded.BandedCholesky | None = None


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
    # each wheel reads its rail where that rail stands sideways (as the step does)
    y_rail = _rail_lateral(tr, vm.wheel_rail, x, shift) if p.contact3d is not None else None
    for _ in range(30):
        # the contact depends on the wheelset roll the equilibrium gives: iterate to a fixed point
        if p.contact3d is not None:
            gap, k_hertz = profile_contact(p, x, roll, y_rail)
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


def profile_contact(p: Problem, x: np.ndarray, roll: np.ndarray,
                    y_rail: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Table gap (n_w,) [m] and vertical Hertz constant (n_w,) of every wheel at
    positions x (n_w,) [m], for the wheelsets' initial lateral displacement and their
    roll (n_ws,) [rad], each read relative to its rail's lateral displacement y_rail
    (n_w,) [m] (default 0): the formulas of :func:`vtirun.solver.contact3d.step_contact`."""
    c3, vm = p.contact3d, p.vehicle
    assert c3 is not None
    gi, ai, ki = (int(c3.fields[f]) for f in (F_GAP, F_ANGLE, F_K_H))
    y0 = np.zeros(vm.wheelset_dofs.shape[0]) if p.initial_lateral is None else p.initial_lateral
    yr = np.zeros(vm.n_wheels) if y_rail is None else y_rail
    h = abs(vm.contact_rows[0, vm.wheelset_dofs[0, 2]])
    gap, kh = np.zeros(vm.n_wheels), np.zeros(vm.n_wheels)
    for w in range(vm.n_wheels):
        k = vm.wheel_set[w]
        look = c3.lookup(float(x[w]), float(y0[k] - yr[w]), float(roll[k]))
        side = vm.wheel_rail[w]
        s = -1.0 if side == 0 else 1.0
        gap[w] = look[gi, side] + s * h * roll[k]
        kh[w] = look[ki, side] / np.cos(look[ai, side] - s * roll[k]) ** (5.0 / 3.0)
    return gap, kh


def _rail_lateral(tr: TrackModel, rails: np.ndarray, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Lateral displacement (n,) [m] of rails ``rails`` (n,) at x (n,) [m] in the track
    state u (ndof,): the lateral Hermite weights of the step's contact."""
    e = np.clip(np.searchsorted(tr.nodes_x, x, side="right") - 1, 0, tr.nodes_x.size - 2)
    le = tr.nodes_x[e + 1] - tr.nodes_x[e]
    w = beam.hermite((x - tr.nodes_x[e]) / le, le, tr.lateral_shear_parameter[rails, e])
    idx = np.stack([tr.rail_dof[rails, e, Y], tr.rail_dof[rails, e, THETA],
                    tr.rail_dof[rails, e + 1, Y], tr.rail_dof[rails, e + 1, THETA]], axis=-1)
    return np.sum(np.where(idx >= 0, w * u[np.maximum(idx, 0)], 0.0), axis=-1)


def lateral_start_load(p: Problem, s0: static.StaticState) -> np.ndarray:
    """The rails' share (ndof,) [N] of the contact's explicit loads in the static state
    (the normal forces' lateral parts spread the rails), so that a 3-D run starts with
    the rails deflected sideways by them instead of springing apart at t = 0."""
    tr, vm = p.track, p.vehicle
    c3 = contact3d.profile(p.contact3d, tr, vm, np.asarray)  # in the model's DOF numbering
    x = p.start_x + vm.wheel_x
    contact3d.explicit_loads(c3, np.ascontiguousarray(x), s0.force.copy(), s0.vehicle, np.zeros(vm.n_dof), s0.track,
                             tr.nodes_x, np.ascontiguousarray(tr.shear_parameter), float(p.speed))
    f = np.zeros(tr.ndof)
    keep = c3.exi >= 0
    np.add.at(f, c3.exi[keep], c3.exv[keep])
    return f


def static_state_with_springs(p: Problem, solve_k, x_ref: float, t: float, nl: supports.NonlinearSprings,
                              eta: np.ndarray | None = None, shift: np.ndarray | None = None
                              ) -> tuple[static.StaticState, np.ndarray]:
    """:func:`static_state` with the nonlinear trackbed springs ``nl`` in consistent
    states, and their corrections r (n_j,) [N] (see :mod:`vtirun.solver.supports`);
    ``shift`` (ndof,) [m] the displacement of further constant loads (the 3-D contact's
    lateral start load), in the state and under the wheels."""
    if nl.size == 0:
        return static_state(p, solve_k, x_ref, t, u_const=shift, eta=eta), np.zeros(0)

    def loaded(solve, u_const):
        s = static_state(p, solve, x_ref, t, u_const if shift is None else u_const + shift, eta)
        return s.track, s

    _, s, r = supports.static_active_set(p.track.stiffness, nl, loaded)
    return s, r


def solve(p: Problem, progress: Callable[[int, int], None] | None = None, chunk: int = 4000) -> Solution:
    """Integrate the problem over p.n_steps steps; progress(done, total) is called between chunks."""
    t0 = time.perf_counter()
    _check_matrices(p)
    k_fac = banded.factorize(p.track.stiffness)
    nl = supports.nonlinear_springs(p.track, k_fac)
    start = _start_state(p, k_fac, nl)
    t_static = time.perf_counter() - t0
    fac = banded.factorize(p.newmark.effective(p.track.mass, p.track.damping, p.track.stiffness))
    args = _run_structures(p, fac, nl, start)
    out = args["out"]
    t_setup = time.perf_counter() - t0 - t_static
    if multirate.has_coarse(p):
        return _solve_multirate(p, k_fac, fac, nl, start, args, progress, chunk,
                                {"static_s": t_static, "setup_s": t_setup})
    t1 = time.perf_counter()
    n_steps = p.n_steps
    for first in range(0, n_steps + 1, chunk):
        stop = min(first + chunk, n_steps + 1)
        kernel.run(**args, step_start=first, step_stop=stop)
        if out.status[rows.ST_CODE] != kernel.OK:
            raise _failure(p, out.status, out.force)
        if progress is not None:
            progress(stop, n_steps + 1)
    t_loop = time.perf_counter() - t1
    _check_converged(p, out.iterations)
    time_ = np.arange(n_steps + 1) * p.newmark.dt
    hist_steps = np.arange(out.end_z.shape[0]) * p.decimation
    return Solution(
        time=time_, wheel_x=wheel_positions(p, time_), contact_force=out.force, wheel_z=out.wheel_z,
        rail_z=out.rail_z, irregularity=args["wheels"].irregularity, time_hist=time_[hist_steps], end_z=out.end_z,
        ballast_force=out.end_f, pad_force=out.pad_f, envelope=dict(zip(ENVELOPES, out.env_end)),
        pad_force_max=out.env_pad[rows.PAD_MAX_F], static_force=start.state.force, iterations=out.iterations,
        support_envelope=dict(zip(SUPPORT_ENVELOPES, out.env_sup)), support_events=out.events,
        nonlinear_springs=nl, bearer_envelope=out.env_obs,
        contact=out.contact if p.contact3d is not None else None, static_factor=k_fac,
        timing={"static_s": t_static, "setup_s": t_setup, "loop_s": t_loop,
                "bandwidth": float(fac.bandwidth), "ndof": float(p.track.ndof)},
    )


def _run_segment(p: Problem, args: dict, sizes: dict, seg: tuple[int, int, int], first: int, chunk: int,
                 progress) -> tuple:
    """Steps first .. n of one segment (g0, g1, m). Returns its Outputs, the times (n + 1,)
    [s] of its steps, the irregularity under the wheels (n + 1, n_w) [m] and its history
    decimation."""
    g0, g1, m = seg
    n, dt = (g1 - g0) // m, p.newmark.dt * m
    st = sizes[m]
    dec = p.decimation if m == 1 else max(1, round(p.decimation / m))
    t = (g0 + m * np.arange(n + 1)) * p.newmark.dt
    eta, given = _wheel_inputs(p, t)
    wheels = args["wheels"]._replace(x0=np.ascontiguousarray(p.start_x + p.vehicle.wheel_x + p.speed * t[0]),
                                     irregularity=eta, given_force=given)
    env_start = min(max(-(-(p.lead_in_steps - g0) // m), 0), n)
    ctl = args["ctl"]._replace(dt=dt, nm=st["nm"].constants, decimation=dec, env_start=env_start)
    out = multirate.segment_outputs(args["out"], n, dec)
    seg_args = {**args, "track": st["track"], "vehicle": st["vehicle"], "nl": st["nl"], "wheels": wheels,
                "ctl": ctl, "out": out}
    for a in range(first, n + 1, chunk):
        b = min(a + chunk, n + 1)
        kernel.run(**seg_args, step_start=a, step_stop=b)
        if out.status[rows.ST_CODE] != kernel.OK:
            raise _failure(p, out.status, out.force, t[0], dt)
        if progress is not None:
            progress(g0 + m * (b - 1) + 1, p.n_steps + 1)
    return out, t, eta, dec


def _solve_multirate(p: Problem, k_fac, fac, nl: supports.NonlinearSprings, start: _Start, args: dict,
                     progress: Callable[[int, int], None] | None, chunk: int, timing: dict) -> Solution:
    """:func:`solve` with multi-rate steps (p.multirate, see :mod:`vtirun.solver.multirate`):
    args are the fine step's loop structures from the start, fac its factor, k_fac the
    static one."""
    assert p.multirate is not None
    t1 = time.perf_counter()
    run_plan = multirate.plan(p)
    sizes = {m: multirate.per_step_size(p, fac, nl, args, m) for m in {s[2] for s in run_plan}}
    events = args["out"].events
    keep: dict[str, list] = {k: [] for k in ("time", "force", "wheel_z", "rail_z", "irregularity", "iterations",
                                             "contact", "time_hist", "end_z", "end_f", "pad_f")}
    for i, seg in enumerate(run_plan):
        first = 0 if i == 0 else 1
        closed = events[:, rows.EV_FIRST_CLOSURE] >= 0
        out, t, eta, dec = _run_segment(p, args, sizes, seg, first, chunk, progress)
        # a first closure in this segment is at its step; the run's index of it
        new = ~closed & (events[:, rows.EV_FIRST_CLOSURE] >= 0)
        events[new, rows.EV_FIRST_CLOSURE] += sum(a.shape[0] for a in keep["time"]) - first
        h0 = 0 if first == 0 else 1
        for k, a in (("time", t), ("force", out.force), ("wheel_z", out.wheel_z), ("rail_z", out.rail_z),
                     ("irregularity", eta), ("iterations", out.iterations), ("contact", out.contact)):
            keep[k].append(a[first:])
        for k, a in (("end_z", out.end_z), ("end_f", out.end_f), ("pad_f", out.pad_f)):
            keep[k].append(a[h0:])
        keep["time_hist"].append(t[::dec][h0:out.end_z.shape[0]])
    t_loop = time.perf_counter() - t1
    cat = {k: np.concatenate(v) for k, v in keep.items()}
    _check_converged(p, cat["iterations"])
    time_ = cat["time"]
    out = args["out"]
    n_coarse = sum((g1 - g0) // m for g0, g1, m in run_plan if m > 1)
    return Solution(
        time=time_, wheel_x=wheel_positions(p, time_), contact_force=cat["force"], wheel_z=cat["wheel_z"],
        rail_z=cat["rail_z"], irregularity=cat["irregularity"], time_hist=cat["time_hist"], end_z=cat["end_z"],
        ballast_force=cat["end_f"], pad_force=cat["pad_f"], envelope=dict(zip(ENVELOPES, out.env_end)),
        pad_force_max=out.env_pad[rows.PAD_MAX_F], static_force=start.state.force, iterations=cat["iterations"],
        support_envelope=dict(zip(SUPPORT_ENVELOPES, out.env_sup)), support_events=events,
        nonlinear_springs=nl, bearer_envelope=out.env_obs,
        contact=cat["contact"] if p.contact3d is not None else None, static_factor=k_fac,
        timing={**timing, "loop_s": t_loop, "bandwidth": float(fac.bandwidth), "ndof": float(p.track.ndof),
                "coarse_steps": float(n_coarse), "steps": float(time_.size - 1)},
    )


@dataclass(frozen=True)
class _Start:
    """The start of a run: the static state, the nonlinear springs' corrections r (n_j,)
    [N] in it, and the track's and vehicle's velocities (ndof,), (n_v,) and
    accelerations, in the model's DOF numbering."""

    state: static.StaticState
    r: np.ndarray
    v_track: np.ndarray
    v_vehicle: np.ndarray
    a_track: np.ndarray
    a_vehicle: np.ndarray


def _start_state(p: Problem, k_fac, nl: supports.NonlinearSprings) -> _Start:
    """The static start with the velocity of the travelling deflection bowl; k_fac the
    factor of the static stiffness."""
    tr, vm, dt = p.track, p.vehicle, p.newmark.dt
    s0, r0 = static_state_with_springs(p, k_fac.solve, p.start_x, 0.0, nl)
    shift = None
    if p.contact3d is not None:
        s0, r0, shift = _with_lateral_start(p, k_fac, nl, s0)
    _check_start(p, s0)
    # the static deflection bowl already travels at the vehicle speed at t = 0; the
    # wheels keep their start irregularity there, so the start velocity is the smooth
    # bowl's: the slope of a rough rail would give each wheel a velocity that no
    # equilibrium holds and start a free wheel-on-track oscillation
    eta0 = _start_irregularity(p)
    sp_, _ = static_state_with_springs(p, k_fac.solve, p.start_x + p.speed * dt, dt, nl, eta0, shift)
    sm_, _ = static_state_with_springs(p, k_fac.solve, p.start_x - p.speed * dt, -dt, nl, eta0, shift)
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
    return _Start(s0, r0, v_t, v_v, a_t, a_v)


def _with_lateral_start(p: Problem, k_fac, nl: supports.NonlinearSprings, s0: static.StaticState,
                        iterations: int = 20):
    """The static start with the rails deflected sideways by the contact's lateral
    loads, and the vertical equilibrium read where the rails then stand (the step reads
    each wheel at its rail's lateral displacement: without this the wheels on a
    crossing's slices started up to 7 % off their static load): a fixed point on the
    lateral load's displacement. (state, spring corrections, that displacement (ndof,) [m])."""
    shift = k_fac.solve(lateral_start_load(p, s0))
    for _ in range(iterations):
        s0, r0 = static_state_with_springs(p, k_fac.solve, p.start_x, 0.0, nl, shift=shift)
        new = k_fac.solve(lateral_start_load(p, s0))
        done = np.max(np.abs(new - shift)) <= 1e-9 * max(float(np.max(np.abs(shift))), 1e-12)
        shift = new
        if done:
            break
    return s0, r0, shift


def wheel_positions(p: Problem, time_: np.ndarray) -> np.ndarray:
    """(n_t, n_w) [m] each wheel's position at the times time_ (n_t,) [s]."""
    return p.start_x + p.vehicle.wheel_x[None, :] + p.speed * time_[:, None]


def _wheel_inputs(p: Problem, time_: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The irregularity under each wheel (n_t, n_w) [m] at the times time_ (n_t,) [s],
    ramped in over the lead-in, and the applied forces (n_t, n_w) [N] (or (0, n_w))."""
    vm = p.vehicle
    wheel_x = wheel_positions(p, time_)
    eta = p.irregularity(np.broadcast_to(vm.wheel_rail, wheel_x.shape).ravel(), wheel_x.ravel()).reshape(wheel_x.shape)
    eta = np.ascontiguousarray(eta * lead_in_ramp(p.speed * time_, p.lead_in)[:, None])
    given = (np.ascontiguousarray(p.applied(time_), dtype=float) if p.applied is not None
             else np.zeros((0, vm.n_wheels)))
    return eta, given


def _renumber(fac):
    """DOF indices (any shape) -> the factor's permuted numbering, -1 kept."""
    ip = fac.iperm

    def pidx(idx):
        idx = np.asarray(idx)
        return np.where(idx >= 0, ip[np.maximum(idx, 0)], -1)
    return pidx


def _track_structure(tr: TrackModel, fac, u: np.ndarray, v: np.ndarray, a: np.ndarray) -> Track:
    """The kernel's :class:`~vtirun.solver.structures.Track` for the factor ``fac`` of
    the effective stiffness and the state (u, v, a) in its permuted numbering."""
    pidx = _renumber(fac)
    m_data, c_data, mc_ind, mc_ptr = shared_pattern(tr.mass, tr.damping, fac.perm)
    rows_ = np.repeat(np.arange(mc_ptr.size - 1), np.diff(mc_ptr))
    if mc_ind.size and np.max(np.abs(rows_ - mc_ind)) > fac.bandwidth:
        # the step loop forms the Newmark history bandwidth rows ahead of its first use
        raise ValueError("the mass or damping matrix is wider than the effective stiffness's band")
    return make(Track, m_data=m_data, c_data=c_data, mc_ind=mc_ind, mc_ptr=mc_ptr, ut=fac.ut, urow=fac.urow,
                inv_diag=fac.inv_diag, bw=fac.bandwidth, nodes_x=tr.nodes_x,
                rail_dof_z=np.ascontiguousarray(pidx(tr.rail_dof[:, :, Z])),
                rail_dof_phi=np.ascontiguousarray(pidx(tr.rail_dof[:, :, PHI])),
                shear_phi=np.ascontiguousarray(tr.shear_parameter), u=u, v=v, a=a)


def _run_structures(p: Problem, fac, nl: supports.NonlinearSprings, start: _Start) -> dict:
    """The arguments of :func:`vtirun.solver.kernel.run` but the steps, by name: the
    structures of :mod:`vtirun.solver.structures` for problem p from its start, with
    ``fac`` the factor of the effective stiffness."""
    tr, vm, nmk, s0 = p.track, p.vehicle, p.newmark, start.state
    perm, pidx = fac.perm, _renumber(fac)
    eta, given = _wheel_inputs(p, np.arange(p.n_steps + 1) * nmk.dt)
    wheels = make(Wheels, x0=np.ascontiguousarray(p.start_x + vm.wheel_x), speed=p.speed, rail=vm.wheel_rail,
                  irregularity=eta, k_hertz=np.asarray(p.k_hertz, float), given_force=given,
                  force=s0.force.copy())
    vehicle = make(Vehicle, kv_inv=np.linalg.inv(nmk.effective(vm.mass, vm.damping, vm.stiffness)), mv=vm.mass,
                   cv=vm.damping, fv=vm.load, bc=np.ascontiguousarray(vm.contact_rows), uv=s0.vehicle.copy(),
                   vv=start.v_vehicle.copy(), av=start.a_vehicle.copy())
    ctl = make(Control, dt=nmk.dt, nm=nmk.constants, tol_force=p.tolerance * np.max(s0.force),
               max_iter=p.max_iterations, decimation=p.decimation, env_start=p.lead_in_steps,
               force_limit=np.inf if p.applied is not None else DIVERGED * float(np.max(s0.force)))
    sup = tr.supports
    sup_nl = -np.ones(sup.k.size, np.int64)
    sup_nl[nl.sup] = np.arange(nl.size)
    pad_idx, pad_coef, pad_k, pad_c = tr.pad_rows()  # the rail pads, then the baseplate pads
    obs_idx, obs_coef = tr.bearer_observations()
    supports_ = make(Supports, idx=pidx(sup.idx), coef=sup.coef, k=sup.k, c=sup.c, end=sup.end, weight=sup.weight,
                     nl=sup_nl, pad_idx=pidx(pad_idx), pad_coef=pad_coef, pad_k=pad_k,
                     pad_c=pad_c, obs_idx=pidx(obs_idx), obs_coef=obs_coef)
    nl_cols, nl_span, nl_g = supports.compliance(nl, fac.solve, perm)
    # the corrections of the start state include the damper force of its velocity
    nl_r = nl.correction(nl.rows @ s0.track, nl.rows @ start.v_track) if nl.size else start.r.copy()
    nonlinear = make(Nonlinear, sup=nl.sup.astype(np.int64), cols=nl_cols, span=nl_span, g=nl_g, kl=nl.kl,
                     cl=nl.cl, g_eff=nl.g_eff, p0=nl.p0, r=nl_r, active=nl_r != 0.0)
    n_e = 2 * tr.sleeper_x.size
    out = _outputs(p, n_e, pad_idx.shape[0], sup.k.size, obs_idx.shape[0], nl.size)
    track = _track_structure(tr, fac, s0.track[perm].copy(), start.v_track[perm].copy(),
                             start.a_track[perm].copy())
    return dict(track=track, vehicle=vehicle, wheels=wheels, ctl=ctl, sup=supports_, nl=nonlinear,
                c3=contact3d.profile(p.contact3d, tr, vm, pidx), out=out,
                ws=structures.workspace(vm.n_wheels, tr.ndof, n_e, vm.n_dof, nl.size))


def _outputs(p: Problem, n_e: int, n_p: int, n_sup: int, n_o: int, n_j: int) -> Outputs:
    """The run's :class:`~vtirun.solver.structures.Outputs`, histories zero and envelopes
    at their start values (:mod:`vtirun.solver.rows`)."""
    n_t, nw = p.n_steps + 1, p.vehicle.n_wheels
    n_hist = p.n_steps // p.decimation + 1

    def start(values, n, dtype=float):  # (len(values), n): each row at its start value
        return np.tile(np.array(values, dtype)[:, None], (1, n))

    return make(Outputs, force=np.zeros((n_t, nw)), wheel_z=np.zeros((n_t, nw)), rail_z=np.zeros((n_t, nw)),
                end_z=np.zeros((n_hist, n_e)), end_f=np.zeros((n_hist, n_e)), pad_f=np.zeros((n_hist, n_p)),
                env_end=start(rows.ENVELOPE_START, n_e), env_pad=start(rows.PAD_START, n_p),
                env_sup=start(rows.SUPPORT_START, n_sup), env_obs=start(rows.OBSERVED_START, n_o),
                events=np.ascontiguousarray(start(rows.EVENTS_START, n_j, np.int64).T),
                iterations=np.zeros(n_t, np.int64),
                contact=np.zeros((n_t if p.contact3d is not None else 0, nw, contact3d.N_OUT)),
                status=np.zeros(len(rows.STATUS), np.int64))


def _check_converged(p: Problem, iterations: np.ndarray) -> None:
    """NumericalFailure when the contact Newton stopped at max_iterations in more than
    UNCONVERGED of the steps; a warning when it did in some. iterations (n_t,): per
    step of the run (its step 0 the static start)."""
    n_steps = iterations.size - 1
    stuck = 0 if p.applied is not None else int(np.count_nonzero(iterations >= p.max_iterations))
    if stuck > UNCONVERGED * n_steps:
        raise NumericalFailure(f"the contact forces did not converge to the tolerance in {stuck} of {n_steps} steps "
                               f"(max_iterations = {p.max_iterations}, tolerance = {p.tolerance:g}): the result would "
                               "not be the solution; raise solver.max_iterations or check the contact parameters")
    if stuck:
        warnings.warn(f"the contact forces did not converge to the tolerance in {stuck} of {n_steps} steps "
                      f"(max_iterations = {p.max_iterations})", RuntimeWarning, stacklevel=3)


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


def _failure(p: Problem, status: np.ndarray, force: np.ndarray, t0: float = 0.0, dt: float | None = None
             ) -> NumericalFailure:
    """The error for the kernel's failure status (code, wheel, step), with the likely
    cause; the loop's steps of dt [s] (by default the problem's) start at t0 [s]."""
    vm = p.vehicle
    dt = p.newmark.dt if dt is None else dt
    code, w, step = (int(s) for s in status)
    t = t0 + step * dt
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
    step_of_run = int(round(t / p.newmark.dt))  # in a multi-rate run, counted in fine steps
    return Diverged(f"the run diverged at t = {t:.5f} s (step {step_of_run}): {who} became NaN, infinite or over "
                    f"{DIVERGED:g} times the static wheel load near x = {x:.3f} m; likely cause: {cause}")


def free_response(track: TrackModel, newmark: Newmark, u0: np.ndarray, v0: np.ndarray, n_steps: int,
                  every: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Unloaded track from (u0, v0) (ndof,) through the same compiled step loop.

    Returns the displacement and velocity every ``every`` steps, each of shape
    (n_steps // every + 1, ndof), in the model's DOF numbering.
    """
    fac = banded.factorize(newmark.effective(track.mass, track.damping, track.stiffness))
    perm = fac.perm
    a = spla.splu(sp.csc_matrix(track.mass)).solve(-(track.damping @ v0) - track.stiffness @ u0)[perm]
    tr = _track_structure(track, fac, u0[perm].copy(), v0[perm].copy(), a)
    # no wheels, supports observed, nonlinear springs or 3-D contact: those structures are empty
    empty = structures.empty
    ctl = make(Control, dt=newmark.dt, nm=newmark.constants, tol_force=1.0, max_iter=1, decimation=n_steps + 1,
               env_start=0, force_limit=np.inf)
    out = empty(Outputs, iterations=np.zeros(n_steps + 1, np.int64), status=np.zeros(len(rows.STATUS), np.int64))
    args = dict(track=tr, vehicle=empty(Vehicle), wheels=empty(Wheels), ctl=ctl, sup=empty(Supports),
                nl=empty(Nonlinear), c3=empty(Profile), out=out, ws=structures.workspace(0, track.ndof, 0, 0, 0))
    n_rec = n_steps // every + 1
    us, vs = np.empty((n_rec, track.ndof)), np.empty((n_rec, track.ndof))
    us[0], vs[0] = u0, v0
    for r in range(1, n_rec):
        kernel.run(**args, step_start=(r - 1) * every + 1, step_stop=r * every + 1)
        us[r, perm], vs[r, perm] = tr.u, tr.v
    return us, vs
