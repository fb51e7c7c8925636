"""What the compiled step loop reads and writes, as named structures.

Each structure is a namedtuple of arrays and scalars of fixed dtype (numba compiles
the kernel once for them), declared once below: a field per line with its dtype
(f8 float64, i8 int64, b1 bool), its number of dimensions (0: a scalar), and its
shape and unit. :func:`make` builds a structure by keyword and checks every field
against the declaration; :func:`empty` gives the fields a caller has no use for as
zero-size arrays (the free response of the track has no wheels, the vertical model
no 3-D contact). All DOF numbers are in the permuted (banded) numbering; -1 marks
a constrained DOF. Shapes: n_t = n_steps + 1 steps, n_w wheels, n_v vehicle DOFs,
n_e = 2 n_s sleeper ends, n_sup trackbed springs, n_j of them nonlinear, n_p rail
pads, n_o further observed rows, n_h = n_steps // decimation + 1 history rows.
"""

from __future__ import annotations

import operator
from collections import namedtuple
from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from numba.core import cgutils, types
from numba.experimental import structref
from numba.experimental.jitclass.base import imp_dtor
from numba.extending import intrinsic

_DTYPES = {"f8": np.dtype(np.float64), "i8": np.dtype(np.int64), "b1": np.dtype(np.bool_)}
_SCALARS: dict[str, Callable[[Any], Any]] = {"f8": float, "i8": operator.index, "b1": bool}


def _struct(name: str, summary: str, fields: str):
    """A namedtuple class from a table of lines "name dtype ndim meaning"."""
    rows = [line.split(None, 3) for line in fields.strip().splitlines()]
    spec = {r[0]: (r[1], int(r[2])) for r in rows}
    cls = namedtuple(name, list(spec), module=__name__)  # type: ignore[misc]  # field names come from the table
    cls.__doc__ = summary + "\n\nFields (name, dtype, ndim, meaning):\n\n" + fields.strip("\n")
    cls.spec = spec  # type: ignore[attr-defined]  # extra class attribute on a dynamic namedtuple
    return cls


def _checked(cls, name: str, value):
    code, ndim = cls.spec[name]
    if ndim == 0:
        return _SCALARS[code](value)
    if not isinstance(value, np.ndarray) or value.dtype != _DTYPES[code] or value.ndim != ndim:
        got = f"{value.dtype} array of {value.ndim} dimensions" if isinstance(value, np.ndarray) else type(value)
        raise TypeError(f"{cls.__name__}.{name} must be a {_DTYPES[code]} array of {ndim} dimensions, not {got}")
    if not (value.flags.c_contiguous and value.flags.writeable):
        value = np.array(value, order="C")  # one layout, one compiled kernel
    return value


def make(cls, **fields):
    """The structure ``cls`` from its fields by keyword, each checked against the
    declaration. A scalar is converted to the declared type; an array of another
    dtype or number of dimensions is an error; one that is not C-contiguous and
    writable is copied: read results back from the structure's fields."""
    missing, extra = set(cls._fields) - fields.keys(), fields.keys() - set(cls._fields)
    if missing or extra:
        raise TypeError(f"{cls.__name__}: missing fields {sorted(missing)}, unknown fields {sorted(extra)}")
    return cls(**{n: _checked(cls, n, v) for n, v in fields.items()})


def empty(cls, **given):
    """The structure ``cls`` with the fields ``given`` and zero-size arrays (zero scalars)
    for all others."""
    fields = {n: (_SCALARS[c](0) if d == 0 else np.zeros((0,) * d, _DTYPES[c])) for n, (c, d) in cls.spec.items()}
    return make(cls, **{**fields, **given})


Track = _struct("Track", "The track's operators and state.", """
m_data        f8 1  (nnz,) mass matrix M on the shared CSR pattern of M and C [kg, kg*m, kg*m^2]
c_data        f8 1  (nnz,) damping matrix C on that pattern [N*s/m, ...]
mc_ind        i8 1  (nnz,) column index of each pattern entry
mc_ptr        i8 1  (ndof + 1,) start of each row in the pattern
ut            f8 2  (ndof, bw + 1) banded Cholesky factor of K + a0 M + a1 C by columns (vtirun.linalg.banded)
urow          f8 2  (ndof, bw + 1) the same factor by rows
inv_diag      f8 1  (ndof,) reciprocal of its diagonal
bw            i8 0  its half-bandwidth
nodes_x       f8 1  (n_nodes,) rail node positions [m], ascending
rail_dof_z    i8 2  (2, n_nodes) DOF of each rail node's vertical deflection
rail_dof_phi  i8 2  (2, n_nodes) DOF of its rotation in the vertical plane
shear_phi     f8 2  (2, n_el) Timoshenko shear parameter of each rail element in vertical bending
u             f8 1  (ndof,) displacement [m, rad], updated in place
v             f8 1  (ndof,) velocity [m/s, rad/s], updated in place
a             f8 1  (ndof,) acceleration [m/s^2, rad/s^2], updated in place
""")

Vehicle = _struct("Vehicle", "The vehicle's dense matrices and state.", """
kv_inv  f8 2  (n_v, n_v) inverse of the effective stiffness K_v + a0 M_v + a1 C_v [m/N, ...]
mv      f8 2  (n_v, n_v) mass [kg, kg*m^2]
cv      f8 2  (n_v, n_v) damping [N*s/m, ...]
fv      f8 1  (n_v,) constant load, the weights [N, N*m]
bc      f8 2  (n_w, n_v) contact rows: wheel w moves down by bc[w] . uv [m]
uv      f8 1  (n_v,) displacement [m, rad], updated in place
vv      f8 1  (n_v,) velocity, updated in place
av      f8 1  (n_v,) acceleration, updated in place
""")

Wheels = _struct("Wheels", "Where the wheels run and what they meet.", """
x0            f8 1  (n_w,) position of each wheel at t = 0 [m]; it moves at speed
speed         f8 0  [m/s]
rail          i8 1  (n_w,) the rail of each wheel (0 left, 1 right)
irregularity  f8 2  (n_t, n_w) vertical irregularity under each wheel at each step [m], positive = surface lower
k_hertz       f8 1  (n_w,) Hertz constant of the vertical contact [m/N^(2/3)] (3-D runs: Profile.kh)
given_force   f8 2  (n_t, n_w) applied forces [N] (loads, not wheels), or (0, n_w): solve the contact
force         f8 1  (n_w,) the contact forces [N] of the last step, updated in place
""")

Control = _struct("Control", "The time step, the Newton iteration and what the loop records.", """
dt           f8 0  time step [s]
nm           f8 1  (8,) Newmark constants a0..a7 (vtirun.solver.newmark.Newmark.constants)
tol_force    f8 0  [N] the Newton iteration stops when every residual is within it
max_iter     i8 0  Newton iterations per sweep at most
decimation   i8 0  the sleeper-end and pad histories keep every decimation-th step
env_start    i8 0  the first step that enters the envelopes (the end of the lead-in)
force_limit  f8 0  [N] a contact force above it has grown without bound: the run diverged
""")

Supports = _struct("Supports", "The trackbed springs, the rail pads and the further observed rows: "
                   "a row's value is sum_k coef[i, k] x[idx[i, k]] of a state x (-1 indices skipped).", """
idx       i8 2  (n_sup, m) DOFs of each trackbed spring's compression (down positive)
coef      f8 2  (n_sup, m) their coefficients
k         f8 1  (n_sup,) stiffness [N/m]
c         f8 1  (n_sup,) damping [N*s/m]
end       i8 1  (n_sup,) the sleeper end of each spring (2 sleeper + side)
weight    f8 1  (n_sup,) its share of that end's compression
nl        i8 1  (n_sup,) its index among the nonlinear springs (-1: linear)
pad_idx   i8 2  (n_p, 3) DOFs of each rail pad's compression
pad_coef  f8 2  (n_p, 3) their coefficients
pad_k     f8 1  (n_p,) pad stiffness [N/m]
pad_c     f8 1  (n_p,) pad damping [N*s/m]
obs_idx   i8 2  (n_o, m) further observed rows (the bearers'), envelopes only
obs_coef  f8 2  (n_o, m) their coefficients
""")

Nonlinear = _struct("Nonlinear", "The tensionless and voided trackbed springs (vtirun.solver.supports).", """
sup     i8 1  (n_j,) the index of each into Supports
cols    f8 2  (n_j, ndof) compliance columns Kbar^-1 t_j [m/N]
span    i8 2  (n_j, 2) [lo, hi) of their entries above 1e-17 of the peak
g       f8 2  (n_j, n_j) T Kbar^-1 T^T [m/N]
kl      f8 1  (n_j,) stiffness in the linear matrices [N/m] (k or 0)
cl      f8 1  (n_j,) damping in the linear matrices [N*s/m] (c or 0)
g_eff   f8 1  (n_j,) effective gap g - P0/k [m]
p0      f8 1  (n_j,) self-weight preload [N]
r       f8 1  (n_j,) correction forces [N], updated in place
active  b1 1  (n_j,) in the step's Newton system, updated in place
""")

Profile = _struct("Profile", "The 3-D wheel-rail contact (vtirun.solver.contact3d): the track contact "
                  "table, its parameters, and the arrays one step's contact writes.", """
on             b1 0  a 3-D run (False: every array is empty and unused)
two_point      b1 0  a wheel can touch at a second point (nose and wing rail)
spin           b1 0  each wheelset's rotation about its axle is free (else it turns at V / r0)
packed         f8 4  (n_f, 2, n_x, n_y) track contact table (vtirun.contact.track_table)
x_tab          f8 1  (n_x,) its positions [m]
y_start        f8 0  its lateral grid y_start + j y_step [m]
y_step         f8 0  [m]
r0             f8 0  nominal rolling radius [m]
mu             f8 0  friction coefficient [-]
shear_modulus  f8 0  Kalker's combined shear modulus G [Pa]
half_span      f8 0  [m] the lever of the wheelset roll in the vehicle's contact rows
fi             i8 1  (N_FIELDS,) the row of packed of each of contact_outputs.FIELDS
ws_dofs        i8 2  (n_ws, 4) the vehicle DOFs z, y, roll, yaw of each wheelset
pitch_inertia  f8 1  (n_ws,) each wheelset's inertia about its axle [kg*m^2]
pitch_rate     f8 1  (n_ws,) its rotation rate about the axle beyond V / r0 [rad/s], carried from step to step
rail_dof       i8 3  (2, n_nodes, 4) rail DOFs z, y, phi, theta of each node
phi_lat        f8 2  (2, n_el) Timoshenko shear parameter of each rail element in lateral bending
x              f8 1  (n_w,) wheel positions of the step [m]
look           f8 2  (n_f, 2) the table at a wheelset (workspace)
theta          f8 1  (n_w,) contact-plane lean in the track frame [rad]
kh             f8 1  (n_w,) vertical Hertz constant K_H / cos(theta)^(5/3) [m/N^(2/3)]
irr            f8 1  (n_w,) the table's gap [m], an irregularity of the step
irr2           f8 1  (n_w,) how much further the wheel moves down to touch at its second point [m]
kh2            f8 1  (n_w,) the second point's vertical Hertz constant (0: none)
fv             f8 1  (n_v,) explicit contact loads on the vehicle [N, N*m]
exi            i8 1  (8 n_w,) DOFs of the explicit contact loads on the rails (-1: none)
exv            f8 1  (8 n_w,) their values [N, N*m]
out            f8 2  (n_w, N_OUT) the step's contact quantities (contact_outputs.OUTPUTS)
status         i8 1  (1,) 0, or 1 + the wheelset that found no rail surface under it
""")

Outputs = _struct("Outputs", "What the loop records; envelope rows as declared in vtirun.solver.rows.", """
force       f8 2  (n_t, n_w) contact forces [N]
wheel_z     f8 2  (n_t, n_w) wheel displacement [m]
rail_z      f8 2  (n_t, n_w) rail deflection under the wheel [m]
end_z       f8 2  (n_h, n_e) sleeper-end displacement [m]
end_f       f8 2  (n_h, n_e) ballast force under each end [N]
pad_f       f8 2  (n_h, n_p) rail pad force [N]
env_end     f8 2  (len(rows.ENVELOPES), n_e) running envelopes per sleeper end
env_pad     f8 2  (len(rows.PAD_ENVELOPES), n_p) per pad
env_sup     f8 2  (len(rows.SUPPORT_ENVELOPES), n_sup) per trackbed spring
env_obs     f8 2  (len(rows.OBSERVED_ENVELOPES), n_o) per observed row
events      i8 2  (n_j, len(rows.EVENTS)) per nonlinear spring
iterations  i8 1  (n_t,) Newton iterations of each step (max_iter: not converged)
contact     f8 3  (n_t, n_w, N_OUT) 3-D contact quantities, or (0, n_w, N_OUT)
status      i8 1  (len(rows.STATUS),) (code, wheel or wheelset, step) on failure, see rows.STATUS
""")

Workspace = _struct("Workspace", "Arrays the loop works in: the first five persist between calls, the "
                    "others are scratch, written before they are read in each step.", """
cols       f8 3  (n_w, 4, ndof) compliance columns Kbar^-1 e_d of the four DOFs of the element under each wheel
span       i8 3  (n_w, 4, 2) [lo, hi) of their entries above 1e-17 of the peak
window     i8 3  (n_w, 4, 2) [lo, hi) outside which they are zero
elem       i8 1  (n_w,) the element under each wheel (-1: none yet)
ez_prev    f8 1  (n_e,) trackbed damper power of each sleeper end at the last step [W]
w1         f8 1  (ndof,) Newmark history of the displacement (multiplies M), formed at a call's start, then by each update
w2         f8 1  (ndof,) ... and of the velocity (multiplies C)
rhs        f8 1  (ndof,) the step's known load
p          f8 1  (ndof,) the track state without the unknown forces, then the new displacement
unit       f8 1  (ndof,) a unit load vector (zero between uses)
dofs       i8 2  (n_w, 4) the DOFs of the element under each wheel
herm       f8 2  (n_w, 4) their shape-function weights at the wheel
rv         f8 1  (n_v,) the vehicle's known load
pv         f8 1  (n_v,) the vehicle state without the contact forces
qv         f8 2  (n_v, n_w) the vehicle's response to a unit contact force
hv         f8 2  (n_w, n_w) the vehicle's compliance at the wheels [m/N]
ht         f8 2  (n_w, n_w) the coupled compliance at the wheels [m/N]
delta0     f8 1  (n_w,) the wheel-rail approach without the unknown forces [m]
jac        f8 2  (n_w + n_j, n_w + n_j) the Newton system
res        f8 1  (n_w + n_j,) its residuals, then its solution
bw_j       f8 2  (n_w, n_j) rail deflection at wheel w per unit upward force of spring j [m/N]
z0         f8 1  (n_j,) compression of each nonlinear spring without the unknown forces [m]
zo         f8 1  (n_j,) its compression at the last step [m]
vo         f8 1  (n_j,) its compression rate at the last step [m/s]
ao         f8 1  (n_j,) its compression acceleration at the last step [m/s^2]
zs         f8 1  (n_j,) its trial compression [m]
act        i8 1  (n_j,) the springs in the Newton system
contact_j  b1 1  (n_j,) each spring touched at the last step
e_z        f8 1  (n_e,) the step's sleeper-end compression [m]
e_zd       f8 1  (n_e,) ... its rate [m/s]
e_zdd      f8 1  (n_e,) ... its acceleration [m/s^2]
e_f        f8 1  (n_e,) ... the ballast force [N]
e_pw       f8 1  (n_e,) ... the trackbed damper power [W]
""")


def workspace(
    n_wheels: int, ndof: int, n_ends: int, n_vehicle: int, n_nonlinear: int
) -> Workspace:  # type: ignore[valid-type]  # a dynamic namedtuple class
    """A :class:`Workspace` for these sizes."""
    nw, nv, nj = n_wheels, n_vehicle, n_nonlinear
    f = {n: np.zeros(ndof) for n in ("w1", "w2", "rhs", "p", "unit")}
    f.update({n: np.zeros(nj) for n in ("z0", "zo", "vo", "ao", "zs")})
    f.update({n: np.zeros(n_ends) for n in ("ez_prev", "e_z", "e_zd", "e_zdd", "e_f", "e_pw")})
    return make(Workspace, cols=np.zeros((nw, 4, ndof)), span=np.zeros((nw, 4, 2), np.int64),
                window=np.zeros((nw, 4, 2), np.int64),
                elem=-np.ones(nw, np.int64), dofs=np.zeros((nw, 4), np.int64), herm=np.zeros((nw, 4)),
                rv=np.zeros(nv), pv=np.zeros(nv), qv=np.zeros((nv, nw)), hv=np.zeros((nw, nw)),
                ht=np.zeros((nw, nw)), delta0=np.zeros(nw), jac=np.zeros((nw + nj, nw + nj)),
                res=np.zeros(nw + nj), bw_j=np.zeros((nw, nj)), act=np.zeros(nj, np.int64),
                contact_j=np.zeros(nj, np.bool_), **f)


# --- in compiled code ------------------------------------------------------------------

#: How the step loop's functions are compiled. numba compiles every jitted function
#: separately and then again, to machine code, inside each caller it is linked into;
#: so a function with callees of its own (a stage of the step, a helper that calls
#: others) is ``inlined``: numba copies it into its one caller before compiling. A
#: leaf called only from compiled code is ``compiled`` on its own, without the wrappers
#: that would let Python call it. Both keep the cold compile of the loop near what one
#: long function took; neither changes the arithmetic.
inlined = numba.njit(cache=True, inline="always")
compiled = numba.njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True)  # type: ignore[call-overload]  # not in stubs


@structref.register
class ByReference(types.StructRef):
    """The numba type of a structure's fields held by reference (see :func:`by_reference`)."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(t)) for name, t in fields)


@intrinsic
def by_reference(typingctx, tup):
    """In compiled code: the fields of the structure ``tup`` (a namedtuple) in a new
    struct held by reference, with the same attribute names. The arrays are the same
    (shared, not copied). Why: numba passes a namedtuple by value, every field a
    separate argument of every function it is given to; a struct of references is one
    pointer, which keeps the stage functions' signatures, and their compile time, small."""
    if not isinstance(tup, types.BaseNamedTuple):
        return None
    inst_type = ByReference(list(zip(tup.fields, tup.types)))

    def codegen(context, builder, signature, args):
        [value] = args
        model = context.data_model_manager[inst_type.get_data_type()]
        alloc_type = model.get_value_type()
        meminfo = context.nrt.meminfo_alloc_dtor(
            builder, context.get_constant(types.uintp, context.get_abi_sizeof(alloc_type)),
            imp_dtor(context, builder.module, inst_type))
        data_pointer = builder.bitcast(context.nrt.meminfo_data(builder, meminfo), alloc_type.as_pointer())
        builder.store(cgutils.get_null_value(alloc_type), data_pointer)
        data = cgutils.create_struct_proxy(inst_type.get_data_type())(context, builder, ref=data_pointer)
        for i, (name, ty) in enumerate(zip(tup.fields, tup.types)):
            field = builder.extract_value(value, i)
            context.nrt.incref(builder, ty, field)
            setattr(data, name, field)
        inst = context.make_helper(builder, inst_type)
        inst.meminfo = meminfo
        return inst._getvalue()

    return inst_type(tup), codegen
