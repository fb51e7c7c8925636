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
from vtirun.model.track import PHI, THETA, Y, Z
from vtirun.solver import structures
from vtirun.solver.contact_outputs import (  # noqa: F401  (FIELDS, N_OUT, OUTPUT_UNITS, OUTPUTS re-exported)
    CREEP_FIELDS,
    F_ANGLE,
    F_ANGLE2,
    F_CA,
    F_CB,
    F_GAP,
    F_GAP2,
    F_K_H,
    F_K_H2,
    F_RADIUS,
    F_RADIUS2,
    F_Y_RAIL,
    F_Y_RAIL2,
    F_Y_WHEEL,
    FIELDS,
    N_OUT,
    OUT_CONTACT_ANGLE,
    OUT_GAP,
    OUT_LATERAL_CREEP_FORCE,
    OUT_LATERAL_CREEPAGE,
    OUT_LATERAL_FORCE,
    OUT_LONGITUDINAL_CREEPAGE,
    OUT_LONGITUDINAL_FORCE,
    OUT_NORMAL_FORCE,
    OUT_PEAK_PRESSURE,
    OUT_PITCH_RATE,
    OUT_ROLLING_RADIUS,
    OUT_SEMI_AXIS_A,
    OUT_SEMI_AXIS_B,
    OUT_SPIN,
    OUT_SPIN_MOMENT,
    OUT_WHEELSET_Y,
    OUT_WHEELSET_YAW,
    OUT_Y_RAIL,
    OUT_Y_WHEEL,
    OUTPUT_UNITS,
    OUTPUTS,
)
from vtirun.solver.shapes import element_at, weights
from vtirun.solver.structures import Profile, by_reference, compiled, inlined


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
def explicit_loads(c3, wheel_x, force, uv, vv, u, nodes_x, phi_vert, speed):
    """:func:`step_contact` at the start of a run (dt = 0) for a caller in Python: c3 the
    :class:`~vtirun.solver.structures.Profile` (a namedtuple), the same arguments else."""
    step_contact(by_reference(c3), wheel_x, force, uv, vv, u, nodes_x, phi_vert, speed, 0.0)


@compiled
def step_contact(c3, wheel_x, force, uv, vv, u, nodes_x, phi_vert, speed, dt):
    """Contact geometry and explicit contact loads of every wheelset for one step.

    c3: the :class:`~vtirun.solver.structures.Profile` arrays (table, parameters, and
    what this writes) by reference (:func:`~vtirun.solver.structures.by_reference`;
    from Python, call :func:`explicit_loads`); wheel_x (n_w,) wheel positions [m]; force (n_w,) the last
    vertical contact forces [N]; uv, vv (n_v,) the vehicle's displacement and
    velocity; u (ndof,) the track displacement, in the numbering of c3.rail_dof;
    nodes_x (n_nodes,) [m]; phi_vert (2, n_el) the rail elements' shear parameters in
    vertical bending; speed [m/s]; dt [s] the step these loads act over (0: the start
    of the run). Writes c3.theta, c3.kh, c3.irr (the table gap, an
    irregularity), c3.irr2, c3.kh2, the explicit loads c3.fv on the vehicle and
    c3.exi, c3.exv on the rails, c3.pitch_rate, and c3.out (n_w, N_OUT); c3.status[0] is 0, or
    1 + the wheelset that found no rail under it (the others are then not done).

    With c3.two_point, a wheel's second contact (wing rail and nose together) adds a
    Hertz spring in parallel: irr2 how much further the wheel must move down to touch
    there, kh2 its vertical Hertz constant (0: no second point). The last vertical
    force is split over the two points by that parallel law; each point has its own
    normal, creep forces and lever arms. The outputs' geometry, creepages, creep forces
    and ellipse are the first point's (so that the damage indicators computed from them
    stay of one patch); lateral_force is the wheel's total.

    With c3.spin, each wheelset's rotation about its axle beyond V / r0 (the thesis's
    pitch DOF, Eq. 5.24-5.27) is carried in c3.pitch_rate: J d(rate)/dt = the moment of
    the creep forces about the axle, stepped by backward Euler in the linear creep
    law's slope (stable at any step; the saturated slope is smaller, so the fixed point,
    zero moment, is the same). At the start (dt = 0) it is set to free rolling.
    """
    fv, exi, exv = c3.fv, c3.exi, c3.exv
    for i in range(fv.size):
        fv[i] = 0.0
    for i in range(exi.size):
        exi[i] = -1
        exv[i] = 0.0
    for k in range(c3.ws_dofs.shape[0]):
        if not _wheelset(c3, k, wheel_x[2 * k], force, uv, vv, u, nodes_x, phi_vert, speed, dt):
            c3.status[0] = 1 + k
            return
        if dt <= 0.0 and c3.spin:
            # free rolling at the start: the linear slope's Newton steps under-relax where
            # the creep saturates, so they converge from one side; a wheelset's loads are
            # written, not added, so each pass replaces the last
            for _ in range(50):
                last = c3.pitch_rate[k]
                _wheelset(c3, k, wheel_x[2 * k], force, uv, vv, u, nodes_x, phi_vert, speed, dt)
                if abs(c3.pitch_rate[k] - last) <= 1e-12 * speed / c3.r0:
                    break
    c3.status[0] = 0


@inlined
def _wheelset(c3, k, x, force, uv, vv, u, nodes_x, phi_vert, speed, dt):
    """Both wheels of wheelset k at x [m]; their explicit loads on it into c3.fv, its
    pitch rate's update. False when a wheel finds no rail under it."""
    ws_dofs = c3.ws_dofs
    dz, dy, dr, dpsi = ws_dofs[k, 0], ws_dofs[k, 1], ws_dofs[k, 2], ws_dofs[k, 3]
    yw = uv[dy]
    phi = uv[dr]
    psi = uv[dpsi]
    yd = vv[dy]
    psid = vv[dpsi]
    rate = c3.pitch_rate[k] if c3.spin else 0.0
    mz = 0.0
    mx = 0.0
    my = 0.0
    slope = 0.0
    fy_sum = 0.0
    fz_sum = 0.0
    for side in range(2):
        ok, fy, fz, dmz, dmx, dmy, dslope = _wheel(c3, 2 * k + side, side, x, yw, phi, psi, yd, psid, rate, force,
                                                   u, nodes_x, phi_vert, speed)
        if not ok:
            return False
        fy_sum += fy
        fz_sum += fz
        mz += dmz
        mx += dmx
        my += dmy
        slope += dslope
        c3.out[2 * k + side, OUT_PITCH_RATE] = rate
    fv = c3.fv
    fv[dy] = fy_sum
    fv[dz] = fz_sum
    fv[dr] = mx
    fv[dpsi] = mz
    if c3.spin and slope > 0.0:
        if dt > 0.0:
            c3.pitch_rate[k] = rate + dt * my / (c3.pitch_inertia[k] + dt * slope)
        else:
            c3.pitch_rate[k] = rate + my / slope
    return True


@inlined
def _wheel(c3, w, side, x, yw, phi, psi, yd, psid, rate, force, u, nodes_x, phi_vert, speed):
    """Wheel w on rail ``side`` of a wheelset with lateral displacement yw [m], roll phi
    [rad], yaw psi [rad], rates yd, psid and pitch rate ``rate`` [rad/s]: its lookup,
    normal contact and creep forces at each of its contact points, its reactions on the
    rail. Returns (found a rail, lateral force, vertical creep force on the wheel [N],
    its yaw, roll and pitch moments about the wheelset centre [N*m], the pitch moment's
    slope -dM/d(rate) [N*m*s] in the linear creep law)."""
    s = -1.0 if side == 0 else 1.0
    # the rail's own lateral displacement under the wheel moves its contact: each
    # side is read at the wheelset's position relative to its own rail
    e = element_at(nodes_x, x)
    h = weights(nodes_x, c3.phi_lat, side, e, x)
    rail_dof, look, fi = c3.rail_dof, c3.look, c3.fi
    yr = 0.0
    for q in range(2):
        dof_y = rail_dof[side, e + q, Y]
        dof_t = rail_dof[side, e + q, THETA]
        if dof_y >= 0:
            yr += h[2 * q] * u[dof_y]
        if dof_t >= 0:
            yr += h[2 * q + 1] * u[dof_t]
    if lookup_track(c3.packed, c3.x_tab, c3.y_start, c3.y_step, c3.r0, x, yw - yr, phi, look) != 0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    th, c, sn = _normal(c3, w, side, s, phi)
    f1 = _first_share(c3, w, force[w])
    r = look[fi[F_RADIUS], side]
    y_c = look[fi[F_Y_RAIL], side] + yr - yw  # contact point from the wheelset centre [m]
    g1, g2, w3, fxi, feta, mphi, fy, fz, dmz, dmx, dmy, slope = _point(
        c3, side, s, c, sn, f1, r, y_c, yd, psi, psid, rate, speed, 0)
    if f1 < force[w]:  # the second point carries the rest
        th2 = look[fi[F_ANGLE2], side] - s * phi
        r2 = look[fi[F_RADIUS2], side]
        y_c2 = look[fi[F_Y_RAIL2], side] + yr - yw
        fy2, fz2, dmz2, dmx2, dmy2, slope2 = _point(
            c3, side, s, math.cos(th2), math.sin(th2), force[w] - f1, r2, y_c2, yd, psi, psid, rate, speed, 1)[6:]
        fy += fy2
        fz += fz2
        dmz += dmz2
        dmx += dmx2
        dmy += dmy2
        slope += slope2
    _rail_loads(c3, w, side, e, h, fy, fz, x, nodes_x, phi_vert)
    out = c3.out
    out[w, OUT_NORMAL_FORCE] = f1 / c if f1 > 0.0 else 0.0
    out[w, OUT_CONTACT_ANGLE] = th
    out[w, OUT_Y_RAIL] = look[fi[F_Y_RAIL], side]
    out[w, OUT_Y_WHEEL] = look[fi[F_Y_WHEEL], side]
    out[w, OUT_ROLLING_RADIUS] = r
    out[w, OUT_LONGITUDINAL_FORCE] = fxi
    out[w, OUT_LATERAL_FORCE] = fy
    out[w, OUT_LONGITUDINAL_CREEPAGE] = g1
    out[w, OUT_LATERAL_CREEPAGE] = g2
    out[w, OUT_SPIN] = w3
    out[w, OUT_LATERAL_CREEP_FORCE] = feta
    out[w, OUT_WHEELSET_Y] = yw
    out[w, OUT_WHEELSET_YAW] = psi
    out[w, OUT_GAP] = c3.irr[w]
    out[w, OUT_SEMI_AXIS_A] = look[fi[F_CA], side]  # semi-axis constants: finish_outputs scales them
    out[w, OUT_SEMI_AXIS_B] = look[fi[F_CB], side]
    out[w, OUT_SPIN_MOMENT] = mphi
    return True, fy, fz, dmz, dmx, dmy, slope


@inlined
def _point(c3, side, s, c, sn, f_vert, r, y_c, yd, psi, psid, rate, speed, p):
    """One contact point (p = 0 the first, 1 the second) of a wheel: its contact plane
    leaning by cosine c and sine sn, carrying the vertical force f_vert [N], at rolling
    radius r [m] and y_c [m] from the wheelset centre. Returns its creepages and creep
    forces (:func:`_creep`), then on the wheel in the track frame: the lateral force and
    the vertical creep force [N] (the normal's vertical part is implicit), the yaw, roll
    and pitch moments about the wheelset centre [N*m] and the pitch moment's slope."""
    n_force = f_vert / c if f_vert > 0.0 else 0.0
    g1, g2, w3, fxi, feta, mphi, f11, f33 = _creep(c3, side, s, r, c, sn, n_force, y_c, yd, psi, psid, rate, speed,
                                                   p)
    fy = -s * n_force * sn + feta * c
    fz = -s * feta * sn
    # moments of the point's force at (-y_c psi, y_c, r) from the centre: yawed by psi,
    # the contact point stands -y_c psi ahead (Eq. 5.27's a_w psi (F_y + N_y) in yaw);
    # the vertical force sits at s h in the vehicle's contact rows, hence the roll correction
    dmz = -y_c * fxi - psi * y_c * fy + mphi * c
    dmx = y_c * fz - r * fy - (y_c - s * c3.half_span) * f_vert
    # about the yawed axle: r F_x + psi r F_y (the psi y_c F_z parts of the x and y
    # moments cancel), and the spin moment's part along it
    dmy = r * fxi + psi * r * fy + s * mphi * sn
    # the linear law's -dM_y/d(rate): through the longitudinal creepage and the spin's
    return g1, g2, w3, fxi, feta, mphi, fy, fz, dmz, dmx, dmy, (r * r * f11 + f33 * sn * sn) / speed


@compiled
def _normal(c3, w, side, s, phi):
    """The normal contact of wheel w from the lookup in c3.look: the contact plane's lean
    theta [rad] in the track frame (with its cosine and sine) into c3.theta, the vertical
    Hertz constant into c3.kh, the gap into c3.irr, and the second point's into c3.irr2,
    c3.kh2."""
    look, fi = c3.look, c3.fi
    th = look[fi[F_ANGLE], side] - s * phi
    c = math.cos(th)
    sn = math.sin(th)
    c3.theta[w] = th
    c3.kh[w] = look[fi[F_K_H], side] / c ** (5.0 / 3.0)
    # the table's gap includes the wheel moving down by y_c roll at its real contact;
    # the vehicle's contact rows move it by s h roll: the difference stays in the gap,
    # and the roll moment of the vertical force is corrected (_point)
    c3.irr[w] = look[fi[F_GAP], side] + s * c3.half_span * phi
    c3.kh2[w] = 0.0
    if c3.two_point:
        g2 = look[fi[F_GAP2], side] + s * c3.half_span * phi
        if g2 == g2:  # not NaN: a second point within the two-point tolerance
            c3.irr2[w] = max(g2 - c3.irr[w], 0.0)
            c3.kh2[w] = look[fi[F_K_H2], side] / math.cos(look[fi[F_ANGLE2], side] - s * phi) ** (5.0 / 3.0)
    return th, c, sn


@inlined
def _first_share(c3, w, force):
    """The first contact point's share [N] of wheel w's last vertical force ``force``
    [N]: all of it but where a second point touches (c3.kh2 > 0)."""
    if c3.kh2[w] > 0.0 and force > 0.0:
        return split_two_point(force, c3.kh[w], c3.kh2[w], c3.irr2[w])
    return force


@inlined
def _creep(c3, side, s, r, c, sn, n_force, y_c, yd, psi, psid, rate, speed, p):
    """Creepages (Eq. 5.37-5.39 in SI; one frame for both wheels, see contact.creep) and
    the creep forces of contact point p (0, 1: its table fields CREEP_FIELDS[p]):
    (longitudinal, lateral creepage [-], spin [1/m], F_xi, F_eta [N], M_phi [N*m], and
    Kalker's f11 [N] and f33 [N*m^2]) at rolling radius r [m], contact-plane
    lean cosine c and sine sn, normal force n_force [N], contact point y_c [m] from the
    wheelset centre, pitch rate ``rate`` [rad/s]."""
    look = c3.look
    fi = c3.fi
    if p == 0:
        i_a, i_b, i11, i22, i23, i33 = CREEP_FIELDS[0]
    else:
        i_a, i_b, i11, i22, i23, i33 = CREEP_FIELDS[1]
    side_c = -s  # +1 left, -1 right as in contact.creep
    turn = 1.0 / c3.r0 - rate / speed  # the wheelset's turning rate over V [1/m]
    g1 = 1.0 - r * turn + side_c * abs(y_c) * psid / speed
    g2 = (yd / speed - r * psi * turn) / c
    w3 = side_c * sn * turn + psid / speed
    ab = look[fi[i_a], side] * look[fi[i_b], side] * n_force ** (2.0 / 3.0)
    f11 = c3.shear_modulus * ab * look[fi[i11], side]
    f22 = c3.shear_modulus * ab * look[fi[i22], side]
    f23 = c3.shear_modulus * ab ** 1.5 * look[fi[i23], side]
    f33 = c3.shear_modulus * ab * ab * look[fi[i33], side]
    fxi, feta, mphi = creep_forces_nb(g1, g2, w3, f11, f22, f23, f33, n_force, c3.mu)
    return g1, g2, w3, fxi, feta, mphi, f11, f33


@inlined
def _rail_loads(c3, w, side, e, h, fy, fz, x, nodes_x, phi_vert):
    """The reactions -fy, -fz [N] of wheel w on its rail at x [m] as nodal loads into
    c3.exi, c3.exv (8 per wheel): lateral on the DOFs y, theta of element e with the
    lateral shape-function weights h, vertical on z, phi with the vertical ones."""
    exi, exv, rail_dof = c3.exi, c3.exv, c3.rail_dof
    base = 8 * w
    for q in range(2):
        exi[base + 2 * q] = rail_dof[side, e + q, Y]
        exv[base + 2 * q] = -fy * h[2 * q]
        exi[base + 2 * q + 1] = rail_dof[side, e + q, THETA]
        exv[base + 2 * q + 1] = -fy * h[2 * q + 1]
    e = element_at(nodes_x, x)
    h = weights(nodes_x, phi_vert, side, e, x)
    for q in range(2):
        exi[base + 4 + 2 * q] = rail_dof[side, e + q, Z]
        exv[base + 4 + 2 * q] = -fz * h[2 * q]
        exi[base + 4 + 2 * q + 1] = rail_dof[side, e + q, PHI]
        exv[base + 4 + 2 * q + 1] = -fz * h[2 * q + 1]


@compiled
def finish_outputs(force, theta, out, row):
    """The step's normal force N = F / cos(theta) [N], Hertz semi-axes [m] and peak
    pressure p0 = 3N / (2 pi a b) [Pa] into out (n_w, N_OUT), then out into ``row``
    (n_w, N_OUT); force (n_w,) the vertical contact forces [N], theta (n_w,) [rad]."""
    for w in range(out.shape[0]):
        n = force[w] / math.cos(theta[w]) if force[w] > 0.0 else 0.0
        c = n ** (1.0 / 3.0)
        a = out[w, OUT_SEMI_AXIS_A] * c
        b = out[w, OUT_SEMI_AXIS_B] * c
        for q in range(out.shape[1]):
            row[w, q] = out[w, q]
        row[w, OUT_NORMAL_FORCE] = n
        row[w, OUT_SEMI_AXIS_A] = a
        row[w, OUT_SEMI_AXIS_B] = b
        row[w, OUT_PEAK_PRESSURE] = 1.5 * n / (math.pi * a * b) if a * b > 0.0 else 0.0


def profile(c3, track, vehicle, pidx) -> Profile:
    """The :class:`~vtirun.solver.structures.Profile` of a run: the contact ``c3``
    (:class:`vtirun.solver.problem.Contact3D`) of the vehicle on the track, the rail
    DOFs renumbered by pidx (DOF indices -> the kernel's numbering, -1 kept); with
    c3 None an empty one (a vertical run)."""
    if c3 is None:
        return structures.empty(Profile)
    nw, nv = vehicle.n_wheels, vehicle.n_dof
    return structures.make(
        Profile, on=True, two_point=bool(c3.two_point), spin=bool(c3.wheelset_spin),
        packed=np.ascontiguousarray(c3.packed, float),
        x_tab=np.ascontiguousarray(c3.x_tab, float), y_start=c3.y_start, y_step=c3.y_step, r0=c3.nominal_radius,
        mu=c3.friction, shear_modulus=c3.shear_modulus,
        half_span=abs(vehicle.contact_rows[0, vehicle.wheelset_dofs[0, 2]]),
        fi=np.asarray(c3.fields, np.int64), ws_dofs=np.ascontiguousarray(vehicle.wheelset_dofs, np.int64),
        pitch_inertia=np.ascontiguousarray(vehicle.pitch_inertia, float),
        pitch_rate=np.zeros(vehicle.wheelset_dofs.shape[0]),
        rail_dof=np.ascontiguousarray(pidx(track.rail_dof)),
        phi_lat=np.ascontiguousarray(track.lateral_shear_parameter), x=np.zeros(nw),
        look=np.zeros((c3.packed.shape[0], 2)), theta=np.zeros(nw), kh=np.zeros(nw), irr=np.zeros(nw),
        irr2=np.zeros(nw), kh2=np.zeros(nw), fv=np.zeros(nv), exi=-np.ones(8 * nw, np.int64),
        exv=np.zeros(8 * nw), out=np.zeros((nw, N_OUT)), status=np.zeros(1, np.int64))
