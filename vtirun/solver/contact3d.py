"""The three-dimensional wheel-rail contact of one time step (thesis §5.3.2), compiled.

Per wheelset, from the state at the end of the last step: the lateral position
of the wheelset relative to the rails and its roll give the rigid contact of
each wheel from the precomputed track contact table (contact angle, rolling
radius, contact positions, the vertical wheel-rail gap, Hertz constant and
ellipse, Kalker coefficients). Then:

* normal contact stays implicit in the step's Newton system: the table gap
  enters as an irregularity, and with the normal penetration cos(theta) times
  the vertical one (Eq. 5.29-5.30, theta the contact plane's lean in the track
  frame), the vertical force N cos(theta) is a Hertz law in the vertical
  penetration with K_H / cos(theta)^(5/3);
* the tangential forces (creepages from the wheelset DOFs, Eq. 5.37-5.39;
  Kalker's linear law with Shen-Hedrick-Elkins saturation, Eq. 5.34-5.43)
  and the lateral component of the normal force are explicit: computed from
  the last step's normal force and velocities and applied as known loads on
  the vehicle and the rails during this step (the staggered scheme of the
  thesis, one step behind; at dt = 2e-5 s the lag is a small fraction of the
  fastest lateral period, a few milliseconds).

Frames: track axes x forward, y right, z down. ``side`` s = -1 for the left,
+1 for the right wheel; the contact angle delta leans the normal toward the
track centre; in the track frame the contact plane leans by theta = delta - s
phi (phi the wheelset roll). On the wheel: normal force N n with
n = (-s sin(theta), -cos(theta)) in (y, z); the lateral creep force F_eta
along t = (cos(theta), -s sin(theta)); the longitudinal one F_xi along x; the
spin moment M_phi about the (downward) normal.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vtirun.contact.creep import creep_forces_nb
from vtirun.contact.track_table import lookup_track

from vtirun.solver.contact_outputs import FIELDS, N_OUT, OUTPUT_UNITS, OUTPUTS  # noqa: F401  (re-exported)


@numba.njit(cache=True)
def _shape_functions(nodes_x, phi, rail, x, out):
    """Element index under x [m] and the shear-consistent shape-function weights (4,)
    there, for the bending plane whose shear parameters are phi (2, n_el)."""
    e = np.searchsorted(nodes_x, x, side="right") - 1
    e = min(max(e, 0), nodes_x.size - 2)
    le = nodes_x[e + 1] - nodes_x[e]
    xi = (x - nodes_x[e]) / le
    x2 = xi * xi
    x3 = x2 * xi
    ph = phi[rail, e]
    b = 0.5 * ph * (xi - x2)
    s = 1.0 / (1.0 + ph)
    out[0] = (1.0 - 3.0 * x2 + 2.0 * x3 + ph * (1.0 - xi)) * s
    out[1] = le * (xi - 2.0 * x2 + x3 + b) * s
    out[2] = (3.0 * x2 - 2.0 * x3 + ph * xi) * s
    out[3] = le * (x3 - x2 - b) * s
    return e


@numba.njit(cache=True)
def split_two_point(force, k1, k2, offset):
    """The share [N] of a vertical force ``force`` [N] that the first of two parallel
    Hertz springs carries: F = (d/k1)^1.5 + ((d - offset)/k2)^1.5, d the common
    approach [m], the second touching ``offset`` [m] later. Newton from above (the
    function is convex and increasing), so it converges monotonically."""
    d = k1 * force ** (2.0 / 3.0)  # the first spring alone: an upper bound
    for _ in range(30):
        e = d - offset
        g = (d / k1) ** 1.5 + ((e / k2) ** 1.5 if e > 0.0 else 0.0) - force
        dg = 1.5 * math.sqrt(d) / k1 ** 1.5 + (1.5 * math.sqrt(e) / k2 ** 1.5 if e > 0.0 else 0.0)
        step = g / dg
        d -= step
        if abs(step) <= 1e-15 + 1e-12 * d:
            break
    return (d / k1) ** 1.5


@numba.njit(cache=True)
def step_contact(packed, x_tab, y_start, y_step, r0, fi, mu, shear_modulus, speed, half_span,
                 wheel_x, force, theta, ws_dofs, uv, vv, u, nodes_x, rail_dof, phi_lat, phi_vert,
                 look, herm, k_hertz_eff, irr_geo, fv_extra, ex_idx, ex_val, out, status,
                 two_point, irr2, k_hertz2):
    """Contact geometry and explicit contact loads of every wheelset for one step.

    packed (n_f, 2, n_x, n_y) track contact table (:mod:`vtirun.contact.track_table`); fi (12,) the indices of FIELDS
    in it; mu [-]; shear_modulus [Pa] (Kalker's combined G); speed [m/s];
    wheel_x (n_w,) positions [m]; force (n_w,) last vertical contact forces [N];
    theta (n_w,) last contact-plane leans [rad], updated; ws_dofs (n_ws, 4)
    vehicle DOFs z, y, roll, yaw; uv, vv vehicle state; u track displacement
    (permuted numbering); rail_dof (2, n_nodes, 4) permuted DOF numbers (-1 off);
    phi_lat, phi_vert (2, n_el) shear parameters. Workspaces: look (n_f, 2),
    herm (4,). Outputs: k_hertz_eff, irr_geo (n_w,); fv_extra (n_v,) vehicle loads;
    ex_idx, ex_val (8 n_w,) track loads (-1: none); out (n_w, N_OUT); status[0] set to
    1 + wheelset index when a wheelset finds no rail under it. With ``two_point``,
    a wheel's second contact (wing rail and nose together) adds a Hertz spring in
    parallel: irr2 (n_w,) [m] how much further it must move down to touch there,
    k_hertz2 (n_w,) its vertical Hertz constant (0: no second point). The last
    vertical force is split over the two points by that parallel law, and both
    normal forces push sideways; the creep forces act at the first point only.
    """
    for i in range(fv_extra.size):
        fv_extra[i] = 0.0
    for i in range(ex_idx.size):
        ex_idx[i] = -1
        ex_val[i] = 0.0
    n_ws = ws_dofs.shape[0]
    for k in range(n_ws):
        wl = 2 * k
        x = wheel_x[wl]
        dz, dy, dr, dpsi = ws_dofs[k, 0], ws_dofs[k, 1], ws_dofs[k, 2], ws_dofs[k, 3]
        yw = uv[dy]
        phi = uv[dr]
        psi = uv[dpsi]
        yd = vv[dy]
        psid = vv[dpsi]
        mz = 0.0
        mx = 0.0
        fy_sum = 0.0
        fz_sum = 0.0
        for side_i in range(2):
            w = wl + side_i
            s = -1.0 if side_i == 0 else 1.0
            # the rail's own lateral displacement under the wheel moves its contact: each
            # side is read at the wheelset's position relative to its own rail
            e = _shape_functions(nodes_x, phi_lat, side_i, x, herm)
            yr = 0.0
            for q in range(2):
                dof_y = rail_dof[side_i, e + q, 1]
                dof_t = rail_dof[side_i, e + q, 3]
                if dof_y >= 0:
                    yr += herm[2 * q] * u[dof_y]
                if dof_t >= 0:
                    yr += herm[2 * q + 1] * u[dof_t]
            y_rel = yw - yr
            st = lookup_track(packed, x_tab, y_start, y_step, r0, x, y_rel, phi, look)
            if st != 0:
                status[0] = 1 + k
                return
            delta = look[fi[1], side_i]
            th = delta - s * phi
            c = math.cos(th)
            sn = math.sin(th)
            theta[w] = th
            k_hertz_eff[w] = look[fi[5], side_i] / c ** (5.0 / 3.0)
            # the table's gap includes the wheel moving down by y_c roll at its real contact;
            # the vehicle's contact rows move it by s h roll: the difference stays in the gap,
            # and the roll moment of the vertical force is corrected below
            irr_geo[w] = look[fi[0], side_i] + s * half_span * phi
            k_hertz2[w] = 0.0
            if two_point:
                g2 = look[fi[12], side_i] + s * half_span * phi
                if g2 == g2:  # not NaN: a second point within the two-point tolerance
                    irr2[w] = max(g2 - irr_geo[w], 0.0)
                    k_hertz2[w] = look[fi[14], side_i] / math.cos(look[fi[13], side_i] - s * phi) ** (5.0 / 3.0)
            r = look[fi[2], side_i]
            f1 = force[w]
            n2 = 0.0
            sn2 = 0.0
            if k_hertz2[w] > 0.0 and force[w] > 0.0:
                f1 = split_two_point(force[w], k_hertz_eff[w], k_hertz2[w], irr2[w])
                th2 = look[fi[13], side_i] - s * phi
                n2 = (force[w] - f1) / math.cos(th2)
                sn2 = math.sin(th2)
            n_force = f1 / c if f1 > 0.0 else 0.0
            y_c = look[fi[3], side_i] + yr - yw  # contact point from the wheelset centre [m]
            # creepages (Eq. 5.37-5.39 in SI; one frame for both wheels, see contact.creep)
            side_c = -s  # +1 left, -1 right as in contact.creep
            g1 = 1.0 - r / r0 + side_c * abs(y_c) * psid / speed
            g2 = (yd / speed - r * psi / r0) / c
            w3 = side_c * sn / r0 + psid / speed
            ab = look[fi[6], side_i] * look[fi[7], side_i] * n_force ** (2.0 / 3.0)
            f11 = shear_modulus * ab * look[fi[8], side_i]
            f22 = shear_modulus * ab * look[fi[9], side_i]
            f23 = shear_modulus * ab ** 1.5 * look[fi[10], side_i]
            f33 = shear_modulus * ab * ab * look[fi[11], side_i]
            fxi, feta, mphi = creep_forces_nb(g1, g2, w3, f11, f22, f23, f33, n_force, mu)
            # on the wheel, track frame; the creep forces act at the first point only
            fy = -s * (n_force * sn + n2 * sn2) + feta * c
            fz = -s * feta * sn                  # downward; the normal's vertical part is implicit
            fy_sum += fy
            fz_sum += fz
            mz += -y_c * fxi + mphi * c
            mx += y_c * fz - r * fy - (y_c - s * half_span) * force[w]
            # reactions on the rail, lateral (y, theta) and vertical (z, phi)
            base = 8 * w  # herm and e still hold this side's lateral shape functions
            for q in range(2):
                ex_idx[base + 2 * q] = rail_dof[side_i, e + q, 1]
                ex_val[base + 2 * q] = -fy * herm[2 * q]
                ex_idx[base + 2 * q + 1] = rail_dof[side_i, e + q, 3]
                ex_val[base + 2 * q + 1] = -fy * herm[2 * q + 1]
            e = _shape_functions(nodes_x, phi_vert, side_i, x, herm)
            for q in range(2):
                ex_idx[base + 4 + 2 * q] = rail_dof[side_i, e + q, 0]
                ex_val[base + 4 + 2 * q] = -fz * herm[2 * q]
                ex_idx[base + 4 + 2 * q + 1] = rail_dof[side_i, e + q, 2]
                ex_val[base + 4 + 2 * q + 1] = -fz * herm[2 * q + 1]
            out[w, 0] = n_force
            out[w, 1] = th
            out[w, 2] = look[fi[3], side_i]
            out[w, 3] = look[fi[4], side_i]
            out[w, 4] = r
            out[w, 5] = fxi
            out[w, 6] = fy
            out[w, 7] = g1
            out[w, 8] = g2
            out[w, 9] = w3
            out[w, 10] = feta
            out[w, 12] = yw
            out[w, 13] = psi
            out[w, 14] = irr_geo[w]
            out[w, 15] = look[fi[6], side_i]  # semi-axis constants: finish_outputs scales them
            out[w, 16] = look[fi[7], side_i]
            out[w, 17] = mphi
        fv_extra[dy] += fy_sum
        fv_extra[dz] += fz_sum
        fv_extra[dr] += mx
        fv_extra[dpsi] += mz
    status[0] = 0


@numba.njit(cache=True)
def finish_outputs(force, theta, out, row):
    """The step's normal force N = F / cos(theta) [N], Hertz semi-axes [m] and peak
    pressure p0 = 3N / (2 pi a b) [Pa] into out, then out into ``row`` (n_w, N_OUT)."""
    for w in range(out.shape[0]):
        n = force[w] / math.cos(theta[w]) if force[w] > 0.0 else 0.0
        c = n ** (1.0 / 3.0)
        a = out[w, 15] * c
        b = out[w, 16] * c
        for q in range(out.shape[1]):
            row[w, q] = out[w, q]
        row[w, 0] = n
        row[w, 15] = a
        row[w, 16] = b
        row[w, 11] = 1.5 * n / (math.pi * a * b) if a * b > 0.0 else 0.0


def workspace(n_fields: int, n_wheels: int, n_vehicle: int):
    """Arrays :func:`step_contact` writes: look (n_f, 2), herm (4,), k_hertz_eff, irr_geo,
    theta (n_w,), fv_extra (n_v,), ex_idx, ex_val (8 n_w,), out (n_w, N_OUT), status (1,),
    irr2, k_hertz2 (n_w,)."""
    return (np.zeros((n_fields, 2)), np.zeros(4), np.zeros(n_wheels), np.zeros(n_wheels), np.zeros(n_wheels),
            np.zeros(n_vehicle), -np.ones(8 * n_wheels, np.int64), np.zeros(8 * n_wheels),
            np.zeros((n_wheels, N_OUT)), np.zeros(1, np.int64), np.zeros(n_wheels), np.zeros(n_wheels))
