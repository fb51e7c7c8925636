"""The compiled vehicle-track time-step loop (Newmark-beta, thesis §5.3.3 and App. D).

Per step the track and the vehicle are advanced as linear systems whose only
unknown inputs are the wheel-rail contact forces F (n_w,). Because the
effective stiffness is constant, the new track state is

    u = p + sum_w F_w * G_w,    G_w = Kbar^-1 N_w,

with p the solution for the known history terms (one banded solve) and N_w the
load vector of wheel w (the rail element's shape functions at the wheel). N_w is
a combination of the four unit loads on the DOFs of the element under the
wheel, so G_w is the same combination of four
compliance columns; they are recomputed only when the wheel enters a new
element (two solves every few hundred steps). The vehicle is handled the same
way with its dense inverse. The contact conditions then reduce to n_w Hertz
equations, solved by Newton to the tolerance: the coupled state is exact without
re-solving the track per iteration (what the thesis's staggered scheme does).

:func:`run` is the loop; each step is the five stages of the thesis's Fig. 5.11,
one compiled function each, in this file in that order:

1. :func:`predict` -- the known part of the step: the 3-D contact's explicit loads
   from the last state, the Newmark history, the states p and pv without the
   unknown forces;
2. :func:`locate_wheels` -- the element and shape functions under each wheel, and
   the compliance columns when a wheel enters a new element;
3. :func:`contact_newton` -- the contact forces (Hertz) and the nonlinear trackbed
   springs' corrections, by Newton on the reduced system;
4. :func:`advance` -- the new track and vehicle states;
5. :func:`observe` -- histories, envelopes and events.

A stage that finds the run failed writes out.status = (code, wheel, step), see
:mod:`vtirun.solver.rows`, and the loop returns. What the loop reads and writes is
in the named structures of :mod:`vtirun.solver.structures`; all DOF numbers are in
the permuted (banded) numbering, -1 marking a constrained DOF. The stages and the
helpers that call others are ``inlined`` into :func:`run`, the other helpers
``compiled`` on their own (see :mod:`vtirun.solver.structures`): one compile of the
loop, as when it was a single function.
"""

from __future__ import annotations

import numba
import numpy as np

from vtirun.linalg.banded import LOCAL_CUT, band_solve, local_solve
from vtirun.solver.contact3d import finish_outputs, step_contact
from vtirun.solver.rows import (  # noqa: F401  (OK, CONTACT_LOST, NON_FINITE: part of this module's interface)
    CONTACT_LOST,
    END_DISSIPATED,
    END_MAX_ENERGY,
    END_MAX_F,
    END_MAX_POWER,
    END_MAX_Z,
    END_MAX_ZD,
    END_MAX_ZDD,
    EV_CLOSURES,
    EV_FIRST_CLOSURE,
    EV_LIFT_OFFS,
    NON_FINITE,
    OBS_MAX,
    OBS_MIN,
    OK,
    PAD_MAX_F,
    ST_CODE,
    ST_STEP,
    ST_WHEEL,
    SUP_MAX_F,
    SUP_MAX_Z,
    SUP_MIN_F,
    SUP_MIN_Z,
)
from vtirun.solver.shapes import element_at, weights
from vtirun.solver.structures import by_reference, compiled, inlined


@numba.njit(cache=True)
def run(track, vehicle, wheels, ctl, sup, nl, c3, out, ws, step_start, step_stop):
    """Steps step_start .. step_stop - 1 of a run, in place.

    track :class:`~vtirun.solver.structures.Track`, vehicle ``Vehicle``, wheels
    ``Wheels``, ctl ``Control``, sup ``Supports``, nl ``Nonlinear``, c3 ``Profile``,
    out ``Outputs``, ws ``Workspace``. The states, the contact forces, the nonlinear
    springs' corrections and the outputs are updated; on a failure out.status holds
    (code, wheel, step) and the loop returns.
    """
    # the stages get the structures by reference, one pointer each (see structures.by_reference)
    _steps(by_reference(track), by_reference(vehicle), by_reference(wheels), by_reference(ctl), by_reference(sup),
           by_reference(nl), by_reference(c3), by_reference(out), by_reference(ws), step_start, step_stop)


@inlined
def _steps(track, vehicle, wheels, ctl, sup, nl, c3, out, ws, step_start, step_stop):
    """The loop of :func:`run`: the five stages of each step."""
    _begin(track, vehicle, ctl, nl, ws)
    for step in range(step_start, step_stop):
        if not predict(step, track, vehicle, wheels, ctl, c3, out, ws):
            return
        locate_wheels(step, track, wheels, ctl, ws)
        na = contact_newton(step, track, vehicle, wheels, ctl, sup, nl, c3, out, ws)
        if na < 0:
            return
        if not advance(step, track, vehicle, wheels, ctl, nl, out, ws, na):
            return
        observe(step, track, vehicle, wheels, ctl, sup, nl, c3, out, ws, na)


@inlined
def _begin(track, vehicle, ctl, nl, ws):
    """What each call derives afresh: the Newmark history of the track state (then kept
    by :func:`_track_update`); the vehicle's response qv (n_v, n_w) to unit
    contact forces and its compliance hv (n_w, n_w) at the wheels; no element under
    any wheel yet (their DOFs and columns are rebuilt on entry); and whether each
    nonlinear spring touched, read from its correction (nonzero: out of its usual state)."""
    _history_vectors(track, ctl.nm, ws)
    qv = vehicle.kv_inv @ vehicle.bc.T
    hv = vehicle.bc @ qv
    _copy_2d(qv, ws.qv)
    _copy_2d(hv, ws.hv)
    elem, contact_j, kl, r = ws.elem, ws.contact_j, nl.kl, nl.r
    for w in range(elem.size):
        elem[w] = -1
    for j in range(contact_j.size):
        contact_j[j] = kl[j] > 0.0 if r[j] == 0.0 else kl[j] == 0.0


@compiled
def _copy(a, out):
    """out[:] = a, for two arrays of one shape (a loop compiles in a fraction of the
    time numba's broadcasting assignment takes, with its shape check)."""
    for i in range(a.size):
        out[i] = a[i]


@compiled
def _copy_2d(a, out):
    """out[:, :] = a, as :func:`_copy`."""
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i, j] = a[i, j]


@inlined
def _fail(status, code, who, step):
    """out.status = (code, wheel or wheelset or -1, step)."""
    status[ST_CODE] = code
    status[ST_WHEEL] = who
    status[ST_STEP] = step


@compiled
def _row(idx, coef, i, x):
    """Observed combination sum_k coef[i, k] x[idx[i, k]] of state x; -1 indices skipped."""
    s = 0.0
    for k in range(idx.shape[1]):
        d = idx[i, k]
        if d >= 0:
            s += coef[i, k] * x[d]
    return s


@compiled
def _row3(idx, coef, i, x, y, z):
    """:func:`_row` of three states at once (one pass over the row's indices; each sum
    in the same order)."""
    sx = sy = sz = 0.0
    for k in range(idx.shape[1]):
        d = idx[i, k]
        if d >= 0:
            c = coef[i, k]
            sx += c * x[d]
            sy += c * y[d]
            sz += c * z[d]
    return sx, sy, sz


# --- 1. predict ----------------------------------------------------------------------

@inlined
def predict(step, track, vehicle, wheels, ctl, c3, out, ws):
    """Stage 1, the known part of the step. In a 3-D run first the contact geometry and
    its explicit loads from the last state (the staggered part of the scheme, see
    :mod:`vtirun.solver.contact3d`); then the Newmark history terms, and the track
    state ws.p and vehicle state ws.pv they give without the unknown contact forces.
    Step 0 starts from the given state. False (out.status) when a wheelset finds no rail."""
    if c3.on:
        t = step * ctl.dt
        x, x0, speed = c3.x, wheels.x0, wheels.speed
        for w in range(x0.size):
            x[w] = x0[w] + speed * t
        step_contact(c3, x, wheels.force, vehicle.uv, vehicle.vv, track.u, track.nodes_x, track.shear_phi, speed,
                     ctl.dt if step > 0 else 0.0)
        if c3.status[0] != 0:
            _fail(out.status, CONTACT_LOST, c3.status[0] - 1, step)
            return False
    if step > 0:
        _track_history(track, ctl.nm, c3, ws)
        _vehicle_history(vehicle, ctl.nm, c3, ws)
    else:
        _copy(track.u, ws.p)
        _copy(vehicle.uv, ws.pv)
    return True


@inlined
def _track_history(track, nm, c3, ws):
    """ws.p = Kbar^-1 (M w1 + C w2 + the explicit contact loads on the rails)."""
    _history_terms(track, nm, ws)
    if c3.on:
        exi, exv, rhs = c3.exi, c3.exv, ws.rhs
        for i in range(exi.size):
            if exi[i] >= 0:
                rhs[exi[i]] += exv[i]
    band_solve(track.ut, track.urow, track.inv_diag, track.bw, ws.rhs, ws.p)


@compiled
def _history_terms(track, nm, ws):
    """ws.rhs = M w1 + C w2 (the Newmark history w1, w2 of the last state, see
    :func:`_history_vectors`)."""
    _history_force(track.m_data, track.c_data, track.mc_ind, track.mc_ptr, ws.w1, ws.w2, ws.rhs)


@compiled
def _history_vectors(track, nm, ws):
    """ws.w1 = a0 u + a2 v + a3 a and ws.w2 = a1 u + a4 v + a5 a of the track state;
    in the loop :func:`_track_update` forms them with the new state, in its pass."""
    a0, a1, a2, a3, a4, a5 = nm[0], nm[1], nm[2], nm[3], nm[4], nm[5]
    u, v, a, w1, w2 = track.u, track.v, track.a, ws.w1, ws.w2
    for i in range(u.size):
        w1[i] = a0 * u[i] + a2 * v[i] + a3 * a[i]
        w2[i] = a1 * u[i] + a4 * v[i] + a5 * a[i]


@compiled
def _history_force(m_data, c_data, indices, indptr, w1, w2, out):
    """out = M w1 + C w2, with M and C stored on one CSR pattern.

    Every index is read as unsigned: none is negative, and an unsigned index spares
    the inner loop numba's negative-index wraparound (12.7 -> 7.9 us on the bench's
    1,804 DOFs; the same products and sums in the same order)."""
    for ii in range(out.size):
        i = np.uint64(ii)
        s = 0.0
        for kk in range(indptr[i], indptr[i + np.uint64(1)]):
            k = np.uint64(kk)
            j = np.uint64(indices[k])
            s += m_data[k] * w1[j] + c_data[k] * w2[j]
        out[i] = s


@compiled
def _vehicle_history(vehicle, nm, c3, ws):
    """ws.pv = Kv_eff^-1 (fv + the explicit contact loads + Mv (history) + Cv (history))."""
    a0, a1, a2, a3, a4, a5 = nm[0], nm[1], nm[2], nm[3], nm[4], nm[5]
    uv, vv, av, mv, cv = vehicle.uv, vehicle.vv, vehicle.av, vehicle.mv, vehicle.cv
    fv, fv3, on, kv_inv, rv, pv = vehicle.fv, c3.fv, c3.on, vehicle.kv_inv, ws.rv, ws.pv
    nv = uv.size
    for i in range(nv):
        s = fv[i] + (fv3[i] if on else 0.0)
        for j in range(nv):
            s += mv[i, j] * (a0 * uv[j] + a2 * vv[j] + a3 * av[j])
            s += cv[i, j] * (a1 * uv[j] + a4 * vv[j] + a5 * av[j])
        rv[i] = s
    for i in range(nv):
        s = 0.0
        for j in range(nv):
            s += kv_inv[i, j] * rv[j]
        pv[i] = s


# --- 2. locate the wheels ------------------------------------------------------------

@inlined
def locate_wheels(step, track, wheels, ctl, ws):
    """Stage 2: the element under each wheel and the shape-function weights ws.herm
    (n_w, 4) of the rail deflection at the wheel (:mod:`vtirun.solver.shapes`); when a
    wheel enters a new element, its DOFs ws.dofs and their compliance columns ws.cols."""
    t = step * ctl.dt
    x0, speed, rail, elem, herm = wheels.x0, wheels.speed, wheels.rail, ws.elem, ws.herm
    nodes_x, shear_phi = track.nodes_x, track.shear_phi
    for w in range(x0.size):
        x = x0[w] + speed * t
        e = elem[w]
        if e < 0 or x < nodes_x[e] or x >= nodes_x[e + 1]:
            e = _enter_element(track, ws, w, rail[w], e, element_at(nodes_x, x))
        h0, h1, h2, h3 = weights(nodes_x, shear_phi, rail[w], e, x)
        herm[w, 0] = h0
        herm[w, 1] = h1
        herm[w, 2] = h2
        herm[w, 3] = h3


@inlined
def _enter_element(track, ws, w, r, e, e_new):
    """Wheel w on rail r moves from element e (-1: none) into e_new: the compliance
    columns of the DOFs z, phi of both its nodes (those of the first node are the last
    element's second when it comes from the element before) and its DOFs. Returns e_new."""
    first = 0
    if e >= 0 and e_new == e + 1:
        _move_column(ws, w, 2, 0)
        _move_column(ws, w, 3, 1)
        first = 2
    for k in range(first, 4):
        node = e_new + k // 2
        _fill_column(track, ws, w, k, track.rail_dof_z[r, node] if k % 2 == 0 else track.rail_dof_phi[r, node])
    ws.elem[w] = e_new
    ws.dofs[w, 0] = track.rail_dof_z[r, e_new]
    ws.dofs[w, 1] = track.rail_dof_phi[r, e_new]
    ws.dofs[w, 2] = track.rail_dof_z[r, e_new + 1]
    ws.dofs[w, 3] = track.rail_dof_phi[r, e_new + 1]
    return e_new


@compiled
def _clear_column(ws, w, k):
    """Column ws.cols[w, k] all zero again: only its window can hold anything."""
    c, window = ws.cols[w, k], ws.window
    for i in range(window[w, k, 0], window[w, k, 1]):
        c[i] = 0.0
    window[w, k, 0] = 0
    window[w, k, 1] = 0


@compiled
def _move_column(ws, w, k_from, k_to):
    """Column k_from of wheel w (its entries, window and span) into column k_to; only
    the windows are touched, not the whole length of the track."""
    cols, window, span = ws.cols, ws.window, ws.span
    _clear_column(ws, w, k_to)
    for i in range(window[w, k_from, 0], window[w, k_from, 1]):
        cols[w, k_to, i] = cols[w, k_from, i]
    for s in range(2):
        window[w, k_to, s] = window[w, k_from, s]
        span[w, k_to, s] = span[w, k_from, s]


@compiled
def _fill_column(track, ws, w, k, d):
    """The compliance column Kbar^-1 e_d of DOF d (-1: constrained, a zero column) into
    ws.cols[w, k].

    ws.span[w, k] = (lo, hi) bounds the entries above 1e-17 of the column's peak:
    the effective stiffness is dominated by M/(beta dt^2), so its inverse decays
    fast away from the loaded DOF and the state update only needs that window
    (the solve itself is local for the same reason, see banded.local_solve; its
    window, where the column is not zero, is ws.window[w, k]).
    """
    span, window = ws.span, ws.window
    _clear_column(ws, w, k)
    span[w, k, 0] = 0
    span[w, k, 1] = 0
    if d < 0:
        return
    c, unit = ws.cols[w, k], ws.unit
    unit[d] = 1.0
    lo, hi = local_solve(track.ut, track.urow, track.inv_diag, track.bw, unit, d, d, LOCAL_CUT, c)
    unit[d] = 0.0
    window[w, k, 0] = lo
    window[w, k, 1] = hi
    small = 1e-17 * abs(c[d])
    while abs(c[lo]) <= small:  # scanning from the ends keeps every entry above the threshold
        lo += 1
    while abs(c[hi - 1]) <= small:
        hi -= 1
    span[w, k, 0] = lo
    span[w, k, 1] = hi


# --- 3. contact Newton ---------------------------------------------------------------

@inlined
def contact_newton(step, track, vehicle, wheels, ctl, sup, nl, c3, out, ws):
    """Stage 3: the contact forces wheels.force and the nonlinear springs' corrections
    nl.r of the step. The reduced problem (delta = delta0 - H F + B r) is solved by
    Newton on the wheels and the springs in the active set; then the springs outside
    it are checked and any that changed state join it, and Newton runs again.

    Returns the number of springs in the active set (their indices in ws.act), or -1
    on a failure (out.status): a non-finite approach or a force over the limit."""
    if not _reduced_system(step, track, vehicle, wheels, sup, nl, c3, out, ws):
        return -1
    force, given_force = wheels.force, wheels.given_force
    nw = force.size
    na = _active_set(step, nl, ws)
    given = given_force.shape[0] > 0  # an applied load, not a wheel: no contact problem
    if given:
        for w in range(nw):
            force[w] = given_force[step, w]
    kh = c3.kh if c3.on else wheels.k_hertz
    it = 0
    sweeps = 0
    stuck = False
    while True:
        it_sweep = _newton(ctl, sup, nl, c3, force, kh, given, ws, na)
        it += it_sweep
        stuck = stuck or it_sweep == ctl.max_iter
        _trial_compressions(force, nl, ws, na)
        if step == 0:
            break
        na, joined = _join(ctl.nm, sup, nl, ws, na)
        sweeps += 1
        if joined == 0 or sweeps > nl.sup.size:
            break
    out.iterations[step] = ctl.max_iter if stuck else it
    if given:
        out.iterations[step] = 0
    for w in range(nw):
        if not force[w] <= ctl.force_limit:  # also true for NaN
            _fail(out.status, NON_FINITE, w, step)
            return -1
    return na


@compiled
def _active_set(step, nl, ws):
    """The nonlinear springs out of their usual state at the last step into ws.act (none
    at step 0); returns how many."""
    na = 0
    if step > 0:
        active, act = nl.active, ws.act
        for j in range(active.size):
            if active[j]:
                act[na] = j
                na += 1
    return na


@inlined
def _reduced_system(step, track, vehicle, wheels, sup, nl, c3, out, ws):
    """The contact problem reduced to the wheels and the nonlinear springs: the approach
    ws.delta0 (n_w,) [m] of each wheel without the unknown forces, the coupled
    compliance ws.ht (n_w, n_w) and ws.bw_j (n_w, n_j), and each spring's compression
    without the unknown forces (ws.z0) and its state at the last step (ws.zo, vo, ao).
    At step 0 the start state is in equilibrium: H = 0. False (out.status) when an
    approach is not finite (a NaN gap would read as lost contact)."""
    nw = wheels.force.size
    dofs, herm, p, pv, bc, delta0 = ws.dofs, ws.herm, ws.p, ws.pv, vehicle.bc, ws.delta0
    irregularity, on, irr = wheels.irregularity, c3.on, c3.irr
    for w in range(nw):
        zr = 0.0
        for k in range(4):
            d = dofs[w, k]
            if d >= 0:
                zr += herm[w, k] * p[d]
        zw = 0.0
        for j in range(pv.size):
            zw += bc[w, j] * pv[j]
        delta0[w] = zw - zr - irregularity[step, w] - (irr[w] if on else 0.0)
        if not np.isfinite(delta0[w]):
            _fail(out.status, NON_FINITE, w, step)
            return False
    _compliance(nl, ws)
    nl_sup, idx, coef, u, v, a = nl.sup, sup.idx, sup.coef, track.u, track.v, track.a
    z0, zo, vo, ao = ws.z0, ws.zo, ws.vo, ws.ao
    for j in range(nl_sup.size):
        i_s = nl_sup[j]
        z0[j] = _row(idx, coef, i_s, p)
        zo[j] = _row(idx, coef, i_s, u)
        vo[j] = _row(idx, coef, i_s, v)
        ao[j] = _row(idx, coef, i_s, a)
    if step == 0:
        ht = ws.ht
        for w in range(nw):
            for q in range(nw):
                ht[w, q] = 0.0  # the initial state is already in equilibrium
    return True


@compiled
def _compliance(nl, ws):
    """ws.ht[w, q]: rail deflection at wheel w per unit force of wheel q plus the
    vehicle's ws.hv; ws.bw_j[w, j]: at wheel w per unit upward force of spring j [m/N]."""
    dofs, herm, cols, ht, hv, bw_j, nl_cols = ws.dofs, ws.herm, ws.cols, ws.ht, ws.hv, ws.bw_j, nl.cols
    nw, nj = dofs.shape[0], nl_cols.shape[0]
    for w in range(nw):
        for q in range(nw):
            s = 0.0
            for k in range(4):
                d = dofs[w, k]
                if d >= 0:
                    g = 0.0
                    for l in range(4):
                        g += cols[q, l, d] * herm[q, l]
                    s += herm[w, k] * g
            ht[w, q] = s + hv[w, q]
        for j in range(nj):
            s = 0.0
            for k in range(4):
                d = dofs[w, k]
                if d >= 0:
                    s += herm[w, k] * nl_cols[j, d]
            bw_j[w, j] = s


@inlined
def _newton(ctl, sup, nl, c3, force, kh, given, ws, na):
    """Newton on the wheel forces and the na springs in ws.act until every residual is
    within ctl.tol_force or ctl.max_iter iterations; returns the iterations."""
    nw = force.size
    r, act, res, jac = nl.r, ws.act, ws.res, ws.jac
    max_iter, tol_force, nm = ctl.max_iter, ctl.tol_force, ctl.nm
    it_sweep = 0
    while it_sweep < max_iter:
        worst = _wheel_rows(force, kh, given, c3, nl, ws, na)
        worst = _spring_rows(force, nm, sup, nl, ws, na, worst)
        if worst <= tol_force:
            break
        n = nw + na
        _solve_small(jac[:n, :n], res[:n])
        for w in range(nw):
            force[w] = max(force[w] - res[w], 0.0)
        for m in range(na):
            r[act[m]] -= res[nw + m]
        it_sweep += 1
    return it_sweep


@compiled
def _wheel_rows(force, kh, given, c3, nl, ws, na):
    """The wheels' rows of the residual ws.res and the Jacobian ws.jac: F - (delta / K_H)^1.5
    (plus the second point's spring in a two-point contact), or F - given for an applied
    load. Returns the largest |residual|."""
    nw = force.size
    delta0, ht, bw_j, act, res, jac = ws.delta0, ws.ht, ws.bw_j, ws.act, ws.res, ws.jac
    r, on, kh2, irr2 = nl.r, c3.on, c3.kh2, c3.irr2
    worst = 0.0
    for w in range(nw):
        d = delta0[w]
        for q in range(nw):
            d -= ht[w, q] * force[q]
        for m in range(na):
            d += bw_j[w, act[m]] * r[act[m]]
        if given:
            g = force[w]
            dg = 0.0
        elif d > 0.0:
            g = (d / kh[w]) ** 1.5
            dg = 1.5 * np.sqrt(d) / kh[w] ** 1.5
            if on and kh2[w] > 0.0 and d > irr2[w]:
                d2 = d - irr2[w]  # the second point (nose and wing rail together)
                g += (d2 / kh2[w]) ** 1.5
                dg += 1.5 * np.sqrt(d2) / kh2[w] ** 1.5
        else:
            g = 0.0
            dg = 0.0
        res[w] = force[w] - g
        worst = max(worst, abs(res[w]))
        for q in range(nw):
            jac[w, q] = dg * ht[w, q]
        jac[w, w] += 1.0
        for m in range(na):
            jac[w, nw + m] = -dg * bw_j[w, act[m]]
    return worst


@compiled
def _spring_rows(force, nm, sup, nl, ws, na, worst):
    """The active springs' rows of ws.res and ws.jac: r_j - (true force - P0 - linear
    part) at the compression the forces give (see :mod:`vtirun.solver.supports`).
    Returns the largest |residual|, ``worst`` included."""
    a1, a4, a5 = nm[1], nm[4], nm[5]
    nw = force.size
    bw_j, act, res, jac, z0, zo, vo, ao = ws.bw_j, ws.act, ws.res, ws.jac, ws.z0, ws.zo, ws.vo, ws.ao
    g, r, nl_sup, g_eff, p0, kl, cl, k, c = nl.g, nl.r, nl.sup, nl.g_eff, nl.p0, nl.kl, nl.cl, sup.k, sup.c
    for m in range(na):
        j = act[m]
        z = z0[j]
        for w in range(nw):
            z += bw_j[w, j] * force[w]
        for mm in range(na):
            z -= g[j, act[mm]] * r[act[mm]]
        zd = a1 * (z - zo[j]) - a4 * vo[j] - a5 * ao[j]
        i_s = nl_sup[j]
        ftot = k[i_s] * (z - g_eff[j]) + c[i_s] * zd
        if z > g_eff[j] and ftot > 0.0:
            phi = ftot - p0[j] - kl[j] * z - cl[j] * zd
            kap = k[i_s] - kl[j] + a1 * (c[i_s] - cl[j])
        else:
            phi = -p0[j] - kl[j] * z - cl[j] * zd
            kap = -(kl[j] + a1 * cl[j])
        res[nw + m] = r[j] - phi
        worst = max(worst, abs(res[nw + m]))
        for w in range(nw):
            jac[nw + m, w] = -kap * bw_j[w, j]
        for mm in range(na):
            jac[nw + m, nw + mm] = kap * g[j, act[mm]]
        jac[nw + m, nw + m] += 1.0
    return worst


@compiled
def _solve_small(a, b):
    """Solve a x = b for a small dense system in place (x overwrites b, a is destroyed);
    Gaussian elimination with partial pivoting, so the Newton loop allocates nothing."""
    n = b.size
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(a[r, c]) > abs(a[piv, c]):
                piv = r
        if piv != c:
            for k in range(n):
                a[c, k], a[piv, k] = a[piv, k], a[c, k]
            b[c], b[piv] = b[piv], b[c]
        for r in range(c + 1, n):
            f = a[r, c] / a[c, c]
            for k in range(c, n):
                a[r, k] -= f * a[c, k]
            b[r] -= f * b[c]
    for c in range(n - 1, -1, -1):
        s = b[c]
        for k in range(c + 1, n):
            s -= a[c, k] * b[k]
        b[c] = s / a[c, c]


@compiled
def _trial_compressions(force, nl, ws, na):
    """ws.zs: the compression [m] of every nonlinear spring with these forces."""
    z0, bw_j, act, zs, g, r = ws.z0, ws.bw_j, ws.act, ws.zs, nl.g, nl.r
    for j in range(z0.size):
        z = z0[j]
        for w in range(force.size):
            z += bw_j[w, j] * force[w]
        for m in range(na):
            z -= g[j, act[m]] * r[act[m]]
        zs[j] = z


@compiled
def _join(nm, sup, nl, ws, na):
    """The springs outside the active set whose trial state is not their usual one join
    it. Returns (the new size of the active set, how many joined)."""
    a1, a4, a5 = nm[1], nm[4], nm[5]
    zs, zo, vo, ao, act = ws.zs, ws.zo, ws.vo, ws.ao, ws.act
    active, nl_sup, g_eff, kl, k, c = nl.active, nl.sup, nl.g_eff, nl.kl, sup.k, sup.c
    joined = 0
    for j in range(active.size):
        if active[j]:
            continue
        z = zs[j]
        zd = a1 * (z - zo[j]) - a4 * vo[j] - a5 * ao[j]
        i_s = nl_sup[j]
        ftot = k[i_s] * (z - g_eff[j]) + c[i_s] * zd
        touching = z > g_eff[j] and ftot > 0.0
        if touching != (kl[j] > 0.0):
            active[j] = True
            act[na] = j
            na += 1
            joined += 1
    return na, joined


# --- 4. advance ----------------------------------------------------------------------

@inlined
def advance(step, track, vehicle, wheels, ctl, nl, out, ws, na):
    """Stage 4: the new track state u = p + sum_w F_w G_w - sum_j r_j Kbar^-1 t_j (in ws.p), the
    vehicle's uv = pv - qv F, and their velocities and accelerations (Newmark). Step 0
    keeps the start state. False (out.status) when the new state is not finite."""
    if step == 0:
        return True
    _new_displacement(wheels.force, nl, ws, na)
    finite = _track_update(track, ctl.nm, ws)
    finite = _vehicle_update(vehicle, wheels.force, ctl.nm, ws, finite)
    if not finite:
        _fail(out.status, NON_FINITE, -1, step)
        return False
    return True


@compiled
def _new_displacement(force, nl, ws, na):
    """ws.p becomes the new displacement: p + the wheels' forces on their compliance
    columns - the active springs' corrections on theirs (each over the span of its
    column)."""
    p, cols, span, herm, act = ws.p, ws.cols, ws.span, ws.herm, ws.act
    r, nl_span, nl_cols = nl.r, nl.span, nl.cols
    for w in range(force.size):
        if force[w] != 0.0:
            for k in range(4):
                f = force[w] * herm[w, k]
                if f != 0.0:
                    c = cols[w, k]
                    for i in range(np.uint64(span[w, k, 0]), np.uint64(span[w, k, 1])):
                        p[i] += f * c[i]
    for m in range(na):
        j = act[m]
        f = r[j]
        if f != 0.0:
            for i in range(nl_span[j, 0], nl_span[j, 1]):
                p[i] -= f * nl_cols[j, i]


@compiled
def _track_update(track, nm, ws):
    """Newmark update of the track to the new displacement ws.p, and the next step's
    history ws.w1, ws.w2 of it (as :func:`_history_vectors`) in the same pass; returns
    whether every new acceleration is finite (acc - acc is 0 but for NaN and inf: a
    test per entry, where a running sum of them was a chain of dependent additions
    that set this loop's pace)."""
    a0, a1, a2, a3, a4, a5, a6, a7 = nm[0], nm[1], nm[2], nm[3], nm[4], nm[5], nm[6], nm[7]
    u, v, a, u_new, w1, w2 = track.u, track.v, track.a, ws.p, ws.w1, ws.w2
    finite = True
    for i in range(np.uint64(u.size)):
        acc = a0 * (u_new[i] - u[i]) - a2 * v[i] - a3 * a[i]
        vi = v[i] + (a6 * a[i] + a7 * acc)
        ui = u_new[i]
        v[i] = vi
        a[i] = acc
        u[i] = ui
        w1[i] = a0 * ui + a2 * vi + a3 * acc
        w2[i] = a1 * ui + a4 * vi + a5 * acc
        finite &= acc - acc == 0.0
    return finite


@compiled
def _vehicle_update(vehicle, force, nm, ws, finite):
    """Newmark update of the vehicle to pv - qv F; returns ``finite`` and whether every
    new acceleration is finite."""
    a0, a2, a3, a6, a7 = nm[0], nm[2], nm[3], nm[6], nm[7]
    uv, vv, av, pv, qv = vehicle.uv, vehicle.vv, vehicle.av, ws.pv, ws.qv
    for i in range(uv.size):
        s = pv[i]
        for w in range(force.size):
            s -= qv[i, w] * force[w]
        acc = a0 * (s - uv[i]) - a2 * vv[i] - a3 * av[i]
        vv[i] += a6 * av[i] + a7 * acc
        av[i] = acc
        uv[i] = s
        finite &= acc - acc == 0.0
    return finite


# --- 5. observe ----------------------------------------------------------------------

@inlined
def observe(step, track, vehicle, wheels, ctl, sup, nl, c3, out, ws, na):
    """Stage 5: the step's wheel and contact histories, the trackbed springs' envelopes
    and events, the sleeper ends' and pads' histories and envelopes, the observed rows'
    envelopes; then the springs the observation finds back in their usual state, with
    no correction left, leave the Newton system."""
    if c3.on:
        finish_outputs(wheels.force, c3.theta, c3.out, out.contact[step])
    _wheel_outputs(step, track, vehicle, wheels, out, ws)
    hist = step % ctl.decimation == 0
    row = step // ctl.decimation
    enveloped = step >= ctl.env_start
    _trackbed(step, track, ctl, sup, nl, out, ws)
    _sleeper_ends(step, ctl, out, ws, hist, row, enveloped)
    _pads_observed(track, sup, out, hist, row, enveloped)
    act, contact_j, kl, r, active, tol_force = ws.act, ws.contact_j, nl.kl, nl.r, nl.active, ctl.tol_force
    for m in range(na):
        j = act[m]
        if contact_j[j] == (kl[j] > 0.0) and abs(r[j]) <= tol_force:
            r[j] = 0.0
            active[j] = False


@compiled
def _wheel_outputs(step, track, vehicle, wheels, out, ws):
    """Contact force, wheel displacement and rail deflection under each wheel."""
    force, bc, uv, dofs, herm, u = wheels.force, vehicle.bc, vehicle.uv, ws.dofs, ws.herm, track.u
    out_force, wheel_z, rail_z = out.force, out.wheel_z, out.rail_z
    for w in range(force.size):
        out_force[step, w] = force[w]
        zw = 0.0
        for j in range(uv.size):
            zw += bc[w, j] * uv[j]
        wheel_z[step, w] = zw
        zr = 0.0
        for k in range(4):
            d = dofs[w, k]
            if d >= 0:
                zr += herm[w, k] * u[d]
        rail_z[step, w] = zr


@inlined
def _trackbed(step, track, ctl, sup, nl, out, ws):
    """Each trackbed spring's compression and force: its envelopes, its share of its
    sleeper end's compression, force and damper power (ws.e_*), and for a nonlinear
    one its contact state, lift-offs and closures."""
    e_z, e_zd, e_zdd, e_f, e_pw = ws.e_z, ws.e_zd, ws.e_zdd, ws.e_f, ws.e_pw
    for e in range(e_z.size):
        e_z[e] = 0.0
        e_zd[e] = 0.0
        e_zdd[e] = 0.0
        e_f[e] = 0.0
        e_pw[e] = 0.0
    idx, coef, k, c, end, weight, sup_nl = sup.idx, sup.coef, sup.k, sup.c, sup.end, sup.weight, sup.nl
    u, v, a, env, contact_j, events = track.u, track.v, track.a, out.env_sup, ws.contact_j, out.events
    kl, cl, r, g_eff = nl.kl, nl.cl, nl.r, nl.g_eff
    enveloped = step >= ctl.env_start
    for i_s in range(k.size):
        z, zd, zdd = _row3(idx, coef, i_s, u, v, a)
        j = sup_nl[i_s]
        if j < 0:
            f = k[i_s] * z + c[i_s] * zd
            fd = c[i_s] * zd
        else:
            f = kl[j] * z + cl[j] * zd + r[j]
            touching = z > g_eff[j] and k[i_s] * (z - g_eff[j]) + c[i_s] * zd > 0.0
            fd = c[i_s] * zd if touching else 0.0
            if step > 0 and touching != contact_j[j]:
                _count_event(events, j, touching, step)
            contact_j[j] = touching
        if enveloped:
            env[SUP_MAX_Z, i_s] = max(env[SUP_MAX_Z, i_s], z)
            env[SUP_MIN_Z, i_s] = min(env[SUP_MIN_Z, i_s], z)
            env[SUP_MAX_F, i_s] = max(env[SUP_MAX_F, i_s], f)
            env[SUP_MIN_F, i_s] = min(env[SUP_MIN_F, i_s], f)
        e = end[i_s]
        e_z[e] += weight[i_s] * z
        e_zd[e] += weight[i_s] * zd
        e_zdd[e] += weight[i_s] * zdd
        e_f[e] += f
        e_pw[e] += fd * zd


@compiled
def _count_event(events, j, touching, step):
    """Nonlinear spring j changed state at ``step``: a closure (the first one's step
    kept) when it touches now, else a lift-off."""
    if touching:
        events[j, EV_CLOSURES] += 1
        if events[j, EV_FIRST_CLOSURE] < 0:
            events[j, EV_FIRST_CLOSURE] = step
    else:
        events[j, EV_LIFT_OFFS] += 1


@compiled
def _sleeper_ends(step, ctl, out, ws, hist, row, enveloped):
    """The sleeper ends' envelopes (the dissipated energy by the trapezoidal rule on the
    damper power) and, every ctl.decimation steps, their histories."""
    env, end_z, end_f = out.env_end, out.end_z, out.end_f
    e_z, e_zd, e_zdd, e_f, e_pw, ez_prev = ws.e_z, ws.e_zd, ws.e_zdd, ws.e_f, ws.e_pw, ws.ez_prev
    integrate, dt = step > ctl.env_start, ctl.dt
    for e in range(e_z.size):
        z = e_z[e]
        zd = e_zd[e]
        f = e_f[e]
        if enveloped:
            env[END_MAX_Z, e] = max(env[END_MAX_Z, e], z)
            env[END_MAX_ZD, e] = max(env[END_MAX_ZD, e], abs(zd))
            env[END_MAX_ZDD, e] = max(env[END_MAX_ZDD, e], abs(e_zdd[e]))
            env[END_MAX_F, e] = max(env[END_MAX_F, e], f)
            env[END_MAX_ENERGY, e] = max(env[END_MAX_ENERGY, e], f * z)
            env[END_MAX_POWER, e] = max(env[END_MAX_POWER, e], f * zd)
            if integrate:
                env[END_DISSIPATED, e] += 0.5 * dt * (e_pw[e] + ez_prev[e])
        ez_prev[e] = e_pw[e]
        if hist:
            end_z[row, e] = z
            end_f[row, e] = f


@inlined
def _pads_observed(track, sup, out, hist, row, enveloped):
    """The rail pads' forces (envelope and history) and the observed rows' envelopes."""
    u, v = track.u, track.v
    pad_idx, pad_coef, pad_k, pad_c = sup.pad_idx, sup.pad_coef, sup.pad_k, sup.pad_c
    env_pad, pad_f = out.env_pad, out.pad_f
    for e in range(pad_k.size):
        f = pad_k[e] * _row(pad_idx, pad_coef, e, u) + pad_c[e] * _row(pad_idx, pad_coef, e, v)
        if enveloped:
            env_pad[PAD_MAX_F, e] = max(env_pad[PAD_MAX_F, e], f)
        if hist:
            pad_f[row, e] = f
    obs_idx, obs_coef, env_obs = sup.obs_idx, sup.obs_coef, out.env_obs
    for e in range(obs_idx.shape[0]):
        if enveloped:
            z = _row(obs_idx, obs_coef, e, u)
            env_obs[OBS_MAX, e] = max(env_obs[OBS_MAX, e], z)
            env_obs[OBS_MIN, e] = min(env_obs[OBS_MIN, e], z)
