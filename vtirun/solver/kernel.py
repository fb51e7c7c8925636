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

All arrays are in the permuted (banded) DOF numbering; -1 marks a constrained DOF.
"""

from __future__ import annotations

import numba
import numpy as np

from vtirun.linalg.banded import band_solve
from vtirun.solver.contact3d import finish_outputs, step_contact


#: status[0] after a run: no failure, a wheelset found no rail surface (status[1] is the
#: wheelset), or a non-finite state (status[1] the wheel whose force it reached, or -1)
OK, CONTACT_LOST, NON_FINITE = 0, 1, 2


@numba.njit(cache=True)
def _history_force(m_data, c_data, indices, indptr, w1, w2, out):
    """out = M w1 + C w2, with M and C stored on one CSR pattern."""
    for i in range(out.size):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            s += m_data[k] * w1[j] + c_data[k] * w2[j]
        out[i] = s


@numba.njit(cache=True)
def _row(idx, coef, i, x):
    """Observed combination sum_k coef[i, k] x[idx[i, k]] of state x; -1 indices skipped."""
    s = 0.0
    for k in range(idx.shape[1]):
        d = idx[i, k]
        if d >= 0:
            s += coef[i, k] * x[d]
    return s


@numba.njit(cache=True)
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


@numba.njit(cache=True)
def _fill_columns(cols, span, w, slot0, dof_z, dof_phi, node, ut, urow, inv_diag, bw, unit):
    """Compliance columns of the z and slope DOFs of ``node`` into cols[w, slot0:slot0+2].

    span[w, k] = (lo, hi) bounds the entries above 1e-17 of the column's peak:
    the effective stiffness is dominated by M/(beta dt^2), so its inverse decays
    fast away from the loaded DOF and the state update only needs that window.
    """
    n = unit.size
    for k in range(slot0, slot0 + 2):
        d = dof_z[node] if k == slot0 else dof_phi[node]
        if d < 0:
            cols[w, k, :] = 0.0
            span[w, k, 0] = 0
            span[w, k, 1] = 0
            continue
        unit[d] = 1.0
        band_solve(ut, urow, inv_diag, bw, unit, cols[w, k])
        unit[d] = 0.0
        c = cols[w, k]
        small = 1e-17 * abs(c[d])
        lo = 0
        while abs(c[lo]) <= small:  # scanning from the ends keeps every entry above the threshold
            lo += 1
        hi = n
        while abs(c[hi - 1]) <= small:
            hi -= 1
        span[w, k, 0] = lo
        span[w, k, 1] = hi


@numba.njit(cache=True)
def run(
    # track: mass and damping (CSR), factor of the effective stiffness
    m_data, c_data, mc_ind, mc_ptr, ut, urow, inv_diag, bw,
    dt, nm,                  # time step [s], Newmark constants a0..a7 (8,)
    u, v, a,                 # track state (ndof,), updated in place
    # vehicle (dense): effective inverse, mass, damping, load, contact rows
    kv_inv, mv, cv, fv, bc, uv, vv, av,
    # wheels
    wheel_x0, speed, wheel_rail, nodes_x, rail_dof_z, rail_dof_phi,
    shear_phi,               # (2, n_el) Timoshenko shear parameter of each rail element
    irregularity,            # (n_steps + 1, n_w) [m], positive = rail surface lower
    k_hertz,                 # (n_w,) [m/N^(2/3)]
    given_force,             # (n_steps + 1, n_w) applied forces [N], or (0, n_w) to solve the contact
    force,                   # (n_w,) initial contact forces [N], updated in place
    tol_force, max_iter,
    # trackbed springs (n_sup): rows (n_sup, 2), stiffness and damping, sleeper end, share of it,
    # and the index among the nonlinear springs (-1: linear)
    sup_idx, sup_coef, sup_k, sup_c, sup_end, sup_w, sup_nl,
    # nonlinear springs (n_j): see :mod:`vtirun.solver.supports`
    nl_sup, nl_cols, nl_span, nl_g, nl_kl, nl_cl, nl_geff, nl_p0, nl_r, nl_active, nl_events,
    pad_idx, pad_coef, pad_k, pad_c,        # rail pads (n_p, 3)
    obs_idx, obs_coef,                      # further observed combinations (n_o, m), envelopes only
    # 3-D contact (see vtirun.solver.contact3d; empty arrays when lat_on is False)
    lat_on, c3_packed, c3_xtab, c3_par, c3_fi, ws_dofs, rail_dof_all, phi_lat,
    c3_look, c3_herm, c3_kh, c3_irr, c3_theta, c3_fv, c3_exi, c3_exv, c3_out, c3_status, c3_irr2, c3_kh2,
    c3_two, out_contact,
    decimation,
    env_start,               # first step that enters the envelopes (the end of the lead-in)
    force_limit,             # [N] a contact force above it has grown without bound: the run diverged
    status,                  # (3,) int64 set on failure: (code, wheel or wheelset, step), see STATUS
    # outputs
    out_force, out_wheel_z, out_rail_z,     # (n_steps + 1, n_w)
    out_end_z, out_end_f, out_pad_f,        # (n_hist, n_e), (n_hist, n_e), (n_hist, n_p)
    env_end, env_pad,                       # (7, n_e), (1, n_p) running envelopes
    env_sup, env_obs,                       # (4, n_sup): max/min compression, max/min force; (2, n_o) max/min
    out_iter,                               # (n_steps + 1,) Newton iterations
    cols, span, elem, ez_prev,              # persistent workspace, see :func:`workspace`
    step_start, step_stop,                  # run steps step_start .. step_stop - 1
):
    ndof = u.size
    nw = wheel_x0.size
    nv = uv.size
    nj = nl_sup.size
    nx = nw + nj
    a0, a1, a2, a3, a4, a5, a6, a7 = nm[0], nm[1], nm[2], nm[3], nm[4], nm[5], nm[6], nm[7]

    # workspaces (allocated once per run, never inside the loop)
    w1 = np.empty(ndof)
    w2 = np.empty(ndof)
    rhs = np.empty(ndof)
    p = np.empty(ndof)
    unit = np.zeros(ndof)
    u_new = np.empty(ndof)
    dofs = np.empty((nw, 4), np.int64)
    herm = np.empty((nw, 4))
    rv = np.empty(nv)
    pv = np.empty(nv)
    qv = kv_inv @ bc.T                   # (nv, nw)
    hv = bc @ qv                         # (nw, nw)
    ht = np.empty((nw, nw))
    delta0 = np.empty(nw)
    jac = np.empty((nx, nx))
    res = np.empty(nx)
    bw_j = np.empty((nw, nj))            # rail deflection at wheel w per unit upward force of spring j
    z0_j = np.empty(nj)                  # compression of spring j without the unknown forces
    zo_j = np.empty(nj)                  # ... and its compression, velocity, acceleration at the last step
    vo_j = np.empty(nj)
    ao_j = np.empty(nj)
    zs_j = np.empty(nj)                  # trial compression
    act = np.empty(nj, np.int64)         # the springs in the Newton system
    contact_j = np.empty(nj, np.bool_)
    n_e = env_end.shape[1]
    n_sup = sup_k.size
    n_p = pad_k.size
    n_o = obs_idx.shape[0]
    e_z = np.empty(n_e)
    e_zd = np.empty(n_e)
    e_zdd = np.empty(n_e)
    e_f = np.empty(n_e)
    e_pw = np.empty(n_e)
    c3_x = np.empty(nw)
    for w in range(nw):
        elem[w] = -1  # the DOF list of each wheel is rebuilt on entry
    for j in range(nj):
        contact_j[j] = nl_kl[j] > 0.0 if nl_r[j] == 0.0 else nl_kl[j] == 0.0

    kh = c3_kh if lat_on else k_hertz
    for step in range(step_start, step_stop):
        t = step * dt
        if lat_on:
            for w in range(nw):
                c3_x[w] = wheel_x0[w] + speed * t
            step_contact(c3_packed, c3_xtab, c3_par[0], c3_par[1], c3_par[2], c3_fi, c3_par[3], c3_par[4], speed,
                         c3_par[5],
                         c3_x, force, c3_theta, ws_dofs, uv, vv, u, nodes_x, rail_dof_all, phi_lat, shear_phi,
                         c3_look, c3_herm, c3_kh, c3_irr, c3_fv, c3_exi, c3_exv, c3_out, c3_status,
                         c3_two, c3_irr2, c3_kh2)
            if c3_status[0] != 0:
                status[0] = CONTACT_LOST
                status[1] = c3_status[0] - 1
                status[2] = step
                return
        if step > 0:
            # --- predictors: the known (history) part of the new state
            for i in range(ndof):
                w1[i] = a0 * u[i] + a2 * v[i] + a3 * a[i]
                w2[i] = a1 * u[i] + a4 * v[i] + a5 * a[i]
            _history_force(m_data, c_data, mc_ind, mc_ptr, w1, w2, rhs)
            if lat_on:
                for i in range(c3_exi.size):
                    if c3_exi[i] >= 0:
                        rhs[c3_exi[i]] += c3_exv[i]
            band_solve(ut, urow, inv_diag, bw, rhs, p)
            for i in range(nv):
                s = fv[i] + (c3_fv[i] if lat_on else 0.0)
                for j in range(nv):
                    s += mv[i, j] * (a0 * uv[j] + a2 * vv[j] + a3 * av[j])
                    s += cv[i, j] * (a1 * uv[j] + a4 * vv[j] + a5 * av[j])
                rv[i] = s
            for i in range(nv):
                s = 0.0
                for j in range(nv):
                    s += kv_inv[i, j] * rv[j]
                pv[i] = s
        else:
            p[:] = u
            pv[:] = uv

        # --- where the wheels are: element, shape-function weights, compliance columns
        for w in range(nw):
            x = wheel_x0[w] + speed * t
            e = elem[w]
            if e < 0 or x < nodes_x[e] or x >= nodes_x[e + 1]:
                e_new = np.searchsorted(nodes_x, x, side="right") - 1
                e_new = min(max(e_new, 0), nodes_x.size - 2)
                r = wheel_rail[w]
                if e >= 0 and e_new == e + 1:
                    cols[w, 0] = cols[w, 2]
                    cols[w, 1] = cols[w, 3]
                    span[w, 0] = span[w, 2]
                    span[w, 1] = span[w, 3]
                    _fill_columns(cols, span, w, 2, rail_dof_z[r], rail_dof_phi[r], e_new + 1, ut, urow, inv_diag, bw, unit)
                else:
                    _fill_columns(cols, span, w, 0, rail_dof_z[r], rail_dof_phi[r], e_new, ut, urow, inv_diag, bw, unit)
                    _fill_columns(cols, span, w, 2, rail_dof_z[r], rail_dof_phi[r], e_new + 1, ut, urow, inv_diag, bw, unit)
                e = e_new
                elem[w] = e
                dofs[w, 0] = rail_dof_z[r, e]
                dofs[w, 1] = rail_dof_phi[r, e]
                dofs[w, 2] = rail_dof_z[r, e + 1]
                dofs[w, 3] = rail_dof_phi[r, e + 1]
            le = nodes_x[e + 1] - nodes_x[e]
            xi = (x - nodes_x[e]) / le
            x2 = xi * xi
            x3 = x2 * xi
            ph = shear_phi[wheel_rail[w], e]
            b = 0.5 * ph * (xi - x2)
            s = 1.0 / (1.0 + ph)
            herm[w, 0] = (1.0 - 3.0 * x2 + 2.0 * x3 + ph * (1.0 - xi)) * s
            herm[w, 1] = le * (xi - 2.0 * x2 + x3 + b) * s
            herm[w, 2] = (3.0 * x2 - 2.0 * x3 + ph * xi) * s
            herm[w, 3] = le * (x3 - x2 - b) * s

        # --- reduced contact problem: delta = delta0 - H F + B r
        for w in range(nw):
            zr = 0.0
            for k in range(4):
                d = dofs[w, k]
                if d >= 0:
                    zr += herm[w, k] * p[d]
            zw = 0.0
            for j in range(nv):
                zw += bc[w, j] * pv[j]
            delta0[w] = zw - zr - irregularity[step, w] - (c3_irr[w] if lat_on else 0.0)
            if not np.isfinite(delta0[w]):  # a NaN gap would read as lost contact
                status[0] = NON_FINITE
                status[1] = w
                status[2] = step
                return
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
        for j in range(nj):
            i_s = nl_sup[j]
            z0_j[j] = _row(sup_idx, sup_coef, i_s, p)
            zo_j[j] = _row(sup_idx, sup_coef, i_s, u)
            vo_j[j] = _row(sup_idx, sup_coef, i_s, v)
            ao_j[j] = _row(sup_idx, sup_coef, i_s, a)
        if step == 0:
            for w in range(nw):
                for q in range(nw):
                    ht[w, q] = 0.0  # the initial state is already in equilibrium
        it = 0
        na = 0
        if step > 0:
            for j in range(nj):
                if nl_active[j]:
                    act[na] = j
                    na += 1
        if given_force.shape[0] > 0:  # an applied load, not a wheel: no contact problem
            for w in range(nw):
                force[w] = given_force[step, w]
        sweeps = 0
        stuck = False
        while True:
            # Newton on the wheel forces and the springs in the active set; then the
            # springs outside it are checked and any that changed state join it
            it_sweep = 0
            while it_sweep < max_iter:
                worst = 0.0
                n = nw + na
                for w in range(nw):
                    d = delta0[w]
                    for q in range(nw):
                        d -= ht[w, q] * force[q]
                    for m in range(na):
                        d += bw_j[w, act[m]] * nl_r[act[m]]
                    if given_force.shape[0] > 0:
                        g = force[w]
                        dg = 0.0
                    elif d > 0.0:
                        g = (d / kh[w]) ** 1.5
                        dg = 1.5 * np.sqrt(d) / kh[w] ** 1.5
                        if lat_on and c3_kh2[w] > 0.0 and d > c3_irr2[w]:
                            d2 = d - c3_irr2[w]  # the second point (nose and wing rail together)
                            g += (d2 / c3_kh2[w]) ** 1.5
                            dg += 1.5 * np.sqrt(d2) / c3_kh2[w] ** 1.5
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
                for m in range(na):
                    j = act[m]
                    z = z0_j[j]
                    for w in range(nw):
                        z += bw_j[w, j] * force[w]
                    for mm in range(na):
                        z -= nl_g[j, act[mm]] * nl_r[act[mm]]
                    zd = a1 * (z - zo_j[j]) - a4 * vo_j[j] - a5 * ao_j[j]
                    i_s = nl_sup[j]
                    ftot = sup_k[i_s] * (z - nl_geff[j]) + sup_c[i_s] * zd
                    if z > nl_geff[j] and ftot > 0.0:
                        phi = ftot - nl_p0[j] - nl_kl[j] * z - nl_cl[j] * zd
                        kap = sup_k[i_s] - nl_kl[j] + a1 * (sup_c[i_s] - nl_cl[j])
                    else:
                        phi = -nl_p0[j] - nl_kl[j] * z - nl_cl[j] * zd
                        kap = -(nl_kl[j] + a1 * nl_cl[j])
                    res[nw + m] = nl_r[j] - phi
                    worst = max(worst, abs(res[nw + m]))
                    for w in range(nw):
                        jac[nw + m, w] = -kap * bw_j[w, j]
                    for mm in range(na):
                        jac[nw + m, nw + mm] = kap * nl_g[j, act[mm]]
                    jac[nw + m, nw + m] += 1.0
                if worst <= tol_force:
                    break
                _solve_small(jac[:n, :n], res[:n])
                for w in range(nw):
                    force[w] = max(force[w] - res[w], 0.0)
                for m in range(na):
                    nl_r[act[m]] -= res[nw + m]
                it_sweep += 1
            it += it_sweep
            stuck = stuck or it_sweep == max_iter
            # trial compression of every nonlinear spring with these forces
            joined = 0
            for j in range(nj):
                z = z0_j[j]
                for w in range(nw):
                    z += bw_j[w, j] * force[w]
                for m in range(na):
                    z -= nl_g[j, act[m]] * nl_r[act[m]]
                zs_j[j] = z
            if step == 0:
                break
            for j in range(nj):
                if nl_active[j]:
                    continue
                z = zs_j[j]
                zd = a1 * (z - zo_j[j]) - a4 * vo_j[j] - a5 * ao_j[j]
                i_s = nl_sup[j]
                ftot = sup_k[i_s] * (z - nl_geff[j]) + sup_c[i_s] * zd
                touching = z > nl_geff[j] and ftot > 0.0
                if touching != (nl_kl[j] > 0.0):
                    nl_active[j] = True
                    act[na] = j
                    na += 1
                    joined += 1
            sweeps += 1
            if joined == 0 or sweeps > nj:
                break
        out_iter[step] = max_iter if stuck else it
        if given_force.shape[0] > 0:
            out_iter[step] = 0
        for w in range(nw):
            if not force[w] <= force_limit:  # also true for NaN
                status[0] = NON_FINITE
                status[1] = w
                status[2] = step
                return

        if step > 0:
            # --- new track and vehicle states
            for i in range(ndof):
                u_new[i] = p[i]
            for w in range(nw):
                if force[w] != 0.0:
                    for k in range(4):
                        f = force[w] * herm[w, k]
                        if f != 0.0:
                            for i in range(span[w, k, 0], span[w, k, 1]):
                                u_new[i] += f * cols[w, k, i]
            for m in range(na):
                j = act[m]
                f = nl_r[j]
                if f != 0.0:
                    for i in range(nl_span[j, 0], nl_span[j, 1]):
                        u_new[i] -= f * nl_cols[j, i]
            check = 0.0  # any NaN or inf in the new accelerations makes the sum non-finite
            for i in range(ndof):
                acc = a0 * (u_new[i] - u[i]) - a2 * v[i] - a3 * a[i]
                v[i] += a6 * a[i] + a7 * acc
                a[i] = acc
                u[i] = u_new[i]
                check += acc
            for i in range(nv):
                s = pv[i]
                for w in range(nw):
                    s -= qv[i, w] * force[w]
                acc = a0 * (s - uv[i]) - a2 * vv[i] - a3 * av[i]
                vv[i] += a6 * av[i] + a7 * acc
                av[i] = acc
                uv[i] = s
                check += acc
            if not np.isfinite(check):
                status[0] = NON_FINITE
                status[1] = -1
                status[2] = step
                return

        # --- observations
        if lat_on:
            finish_outputs(force, c3_theta, c3_out, out_contact[step])
        for w in range(nw):
            out_force[step, w] = force[w]
            zw = 0.0
            for j in range(nv):
                zw += bc[w, j] * uv[j]
            out_wheel_z[step, w] = zw
            zr = 0.0
            for k in range(4):
                d = dofs[w, k]
                if d >= 0:
                    zr += herm[w, k] * u[d]
            out_rail_z[step, w] = zr
        hist = step % decimation == 0
        row = step // decimation
        for e in range(n_e):
            e_z[e] = 0.0
            e_zd[e] = 0.0
            e_zdd[e] = 0.0
            e_f[e] = 0.0
            e_pw[e] = 0.0
        for i_s in range(n_sup):
            z = _row(sup_idx, sup_coef, i_s, u)
            zd = _row(sup_idx, sup_coef, i_s, v)
            zdd = _row(sup_idx, sup_coef, i_s, a)
            j = sup_nl[i_s]
            if j < 0:
                f = sup_k[i_s] * z + sup_c[i_s] * zd
                fd = sup_c[i_s] * zd
            else:
                f = nl_kl[j] * z + nl_cl[j] * zd + nl_r[j]
                touching = z > nl_geff[j] and sup_k[i_s] * (z - nl_geff[j]) + sup_c[i_s] * zd > 0.0
                fd = sup_c[i_s] * zd if touching else 0.0
                if step > 0 and touching != contact_j[j]:
                    if touching:
                        nl_events[j, 1] += 1
                        if nl_events[j, 2] < 0:
                            nl_events[j, 2] = step
                    else:
                        nl_events[j, 0] += 1
                contact_j[j] = touching
            if step >= env_start:
                env_sup[0, i_s] = max(env_sup[0, i_s], z)
                env_sup[1, i_s] = min(env_sup[1, i_s], z)
                env_sup[2, i_s] = max(env_sup[2, i_s], f)
                env_sup[3, i_s] = min(env_sup[3, i_s], f)
            e = sup_end[i_s]
            e_z[e] += sup_w[i_s] * z
            e_zd[e] += sup_w[i_s] * zd
            e_zdd[e] += sup_w[i_s] * zdd
            e_f[e] += f
            e_pw[e] += fd * zd
        enveloped = step >= env_start
        for e in range(n_e):
            z = e_z[e]
            zd = e_zd[e]
            f = e_f[e]
            if enveloped:
                env_end[0, e] = max(env_end[0, e], z)
                env_end[1, e] = max(env_end[1, e], abs(zd))
                env_end[2, e] = max(env_end[2, e], abs(e_zdd[e]))
                env_end[3, e] = max(env_end[3, e], f)
                env_end[4, e] = max(env_end[4, e], f * z)
                env_end[6, e] = max(env_end[6, e], f * zd)
                if step > env_start:
                    # trapezoidal rule on the damper power
                    env_end[5, e] += 0.5 * dt * (e_pw[e] + ez_prev[e])
            ez_prev[e] = e_pw[e]
            if hist:
                out_end_z[row, e] = z
                out_end_f[row, e] = f
        for e in range(n_p):
            f = pad_k[e] * _row(pad_idx, pad_coef, e, u) + pad_c[e] * _row(pad_idx, pad_coef, e, v)
            if enveloped:
                env_pad[0, e] = max(env_pad[0, e], f)
            if hist:
                out_pad_f[row, e] = f
        for e in range(n_o):
            if enveloped:
                z = _row(obs_idx, obs_coef, e, u)
                env_obs[0, e] = max(env_obs[0, e], z)
                env_obs[1, e] = min(env_obs[1, e], z)
        # springs back in their default state leave the Newton system
        for m in range(na):
            j = act[m]
            if contact_j[j] == (nl_kl[j] > 0.0) and abs(nl_r[j]) <= tol_force:
                nl_r[j] = 0.0
                nl_active[j] = False


def workspace(n_wheels: int, ndof: int, n_ends: int):
    """Arrays the kernel keeps between calls: compliance columns (n_w, 4, ndof) and
    their nonzero spans (n_w, 4, 2), element under each wheel (n_w,), previous
    trackbed damper power per sleeper end (n_e,)."""
    return (np.zeros((n_wheels, 4, ndof)), np.zeros((n_wheels, 4, 2), np.int64),
            -np.ones(n_wheels, np.int64), np.zeros(n_ends))
