"""Linear multibody vehicle for vertical dynamics (thesis §5.2, Fig. 5.9 and 5.21).

Bodies are rigid with up to three vertical-plane DOFs: bounce z (down), roll
(right-hand about x) and pitch (right-hand about y). A point at (x, y) relative
to a body's centre moves down by ``z + y*roll - x*pitch``. With the lateral
plane (3-D contact) every body also has a lateral y (to the right) and a yaw
(right-hand about z, i.e. the front turning to the right): the point moves
sideways by ``y + x*yaw`` and forwards by ``-y*yaw`` (suspension heights are
neglected). Suspensions are spring-dampers between two such points. Wheelsets have bounce and roll; a bogie
gets pitch when it carries wheelsets at two or more positions; a car body gets
pitch when it rests on two or more bogies.

Without a car body, the load it would bring is applied as a constant force
("the sprung mass is applied as external force", §5.2.1): on the bogies if there
are any, otherwise on the wheelsets.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import cast

import numpy as np

G = 9.80665  # standard gravity [m/s^2]


@dataclass(frozen=True)
class Wheelset:
    """x [m] axle position relative to the vehicle reference (forward positive);
    mass [kg] unsprung mass; roll_inertia [kg*m^2]; contact_half_span [m] lateral
    distance of each wheel's contact point from the wheelset centre; yaw_inertia and
    pitch_inertia (about the axle, for the 3-D contact's spin) [kg*m^2]."""

    x: float
    mass: float
    roll_inertia: float
    contact_half_span: float = 0.75
    yaw_inertia: float = 700.0
    pitch_inertia: float = 112.0


@dataclass(frozen=True)
class Lateral:
    """Lateral k [N/m], c [N*s/m] and longitudinal kx [N/m], cx [N*s/m] of a
    suspension, per side (the longitudinal ones at the side's lateral offset)."""

    k: float = 0.0
    c: float = 0.0
    kx: float = 0.0
    cx: float = 0.0


@dataclass(frozen=True)
class Bogie:
    """x [m] bogie centre; wheelsets: indices of the wheelsets it carries;
    primary k [N/m] and c [N*s/m] per axle box at lateral offset +-primary_half_span."""

    x: float
    mass: float
    roll_inertia: float
    pitch_inertia: float
    wheelsets: tuple[int, ...]
    primary_k: float
    primary_c: float
    primary_half_span: float = 1.0
    yaw_inertia: float = 2000.0
    primary_lateral: Lateral = Lateral()


@dataclass(frozen=True)
class CarBody:
    """The (half) car body carried by the modelled bogies; secondary k [N/m] and
    c [N*s/m] per side at lateral offset +-secondary_half_span, over each bogie."""

    mass: float
    roll_inertia: float
    pitch_inertia: float
    secondary_k: float
    secondary_c: float
    secondary_half_span: float = 1.0
    yaw_inertia: float = 1.0e6
    secondary_lateral: Lateral = Lateral()


@dataclass(frozen=True)
class VehicleModel:
    """Assembled vehicle. Dense matrices (n_v, n_v) in SI units; ``load`` (n_v,)
    constant generalised forces [N, N*m] (gravity and applied sprung loads);
    ``contact_rows`` (n_w, n_v) map the coordinates to the downward displacement
    of each wheel's contact point; ``wheel_x`` (n_w,) longitudinal offsets [m];
    ``wheel_rail`` (n_w,) 0 left, 1 right; ``wheel_set`` (n_w,) wheelset index."""

    dof_names: tuple[str, ...]
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    load: np.ndarray
    contact_rows: np.ndarray
    wheel_x: np.ndarray
    wheel_rail: np.ndarray
    wheel_set: np.ndarray
    axle_loads: np.ndarray = field(default=None)  # type: ignore[arg-type]  # (n_ws,) static axle load [N]; set by assemble
    #: (n_ws, 4) the DOF indices of each wheelset's z, y, roll, yaw (-1: not modelled)
    wheelset_dofs: np.ndarray = field(default=None)  # type: ignore[arg-type]  # None: the one-DOF placeholder
    #: (n_ws,) [kg*m^2] each wheelset's inertia about its axle (the 3-D contact's spin)
    pitch_inertia: np.ndarray = field(default=None)  # type: ignore[arg-type]

    @property
    def n_dof(self) -> int:
        return self.mass.shape[0]

    @property
    def n_wheels(self) -> int:
        return self.wheel_x.size


class _Builder:
    """Collects bodies and springs; each body has its DOFs in a dict."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self.inertia: list[float] = []
        self.springs: list[tuple[dict[int, float], dict[int, float], float, float]] = []

    def body(self, name: str, comps: dict[str, float]) -> dict[str, int]:
        dofs = {}
        for comp, inertia in comps.items():
            dofs[comp] = len(self.names)
            self.names.append(f"{name}.{comp}")
            self.inertia.append(inertia)
        return dofs

    def point(self, dofs: dict[str, int], x: float, y: float, direction: str = "z") -> dict[int, float]:
        """Displacement of the body point (x, y) along z (down), y (right) or x (forward)."""
        if direction == "y":
            return {dofs["y"]: 1.0, dofs["yaw"]: x}
        if direction == "x":
            return {dofs["yaw"]: -y}
        row = {dofs["z"]: 1.0}
        if "roll" in dofs:
            row[dofs["roll"]] = y
        if "pitch" in dofs:
            row[dofs["pitch"]] = -x
        return row

    def suspension(self, d_upper, x_upper: float, d_lower, x_lower: float, half_span: float,
                   k: float, c: float, lat: Lateral | None):
        """Both sides' vertical springs, and with the lateral plane the lateral and
        longitudinal ones, between the upper body at x_upper and the lower at x_lower."""
        for y in (-half_span, half_span):
            self.spring(self.point(d_upper, x_upper, y), self.point(d_lower, x_lower, y), k, c)
            if lat is not None:
                self.spring(self.point(d_upper, x_upper, y, "y"), self.point(d_lower, x_lower, y, "y"), lat.k, lat.c)
                self.spring(self.point(d_upper, x_upper, y, "x"), self.point(d_lower, x_lower, y, "x"), lat.kx, lat.cx)

    def spring(self, p: dict[int, float], q: dict[int, float], k: float, c: float):
        self.springs.append((p, q, k, c))

    def matrices(self):
        n = len(self.names)
        k_mat, c_mat = np.zeros((n, n)), np.zeros((n, n))
        for p, q, k, c in self.springs:
            t = np.zeros(n)
            for i, v in p.items():
                t[i] += v
            for i, v in q.items():
                t[i] -= v
            k_mat += k * np.outer(t, t)
            c_mat += c * np.outer(t, t)
        return np.diag(self.inertia), c_mat, k_mat


def assemble(wheelsets: list[Wheelset], bogies: Sequence[Bogie] = (), car_body: CarBody | None = None,
             axle_load: float | None = None, lateral: bool = False) -> VehicleModel:
    """Assemble the vehicle; ``axle_load`` [N] is required unless a car body is given;
    ``lateral`` adds every body's lateral and yaw DOFs."""
    if car_body is None and axle_load is None:
        raise ValueError("a vehicle without a car body needs a static axle load")
    if car_body is not None and not bogies:
        raise ValueError("a car body needs at least one bogie to rest on")
    b = _Builder()

    def comps(mass, roll, yaw):
        return {"z": mass, "y": mass, "roll": roll, "yaw": yaw} if lateral else {"z": mass, "roll": roll}

    ws_dofs = [b.body(f"wheelset{i}", comps(w.mass, w.roll_inertia, w.yaw_inertia)) for i, w in enumerate(wheelsets)]
    bogie_dofs = []
    for j, bg in enumerate(bogies):
        c_ = comps(bg.mass, bg.roll_inertia, bg.yaw_inertia)
        if len({wheelsets[i].x for i in bg.wheelsets}) > 1:
            c_["pitch"] = bg.pitch_inertia
        d = b.body(f"bogie{j}", c_)
        bogie_dofs.append(d)
        for i in bg.wheelsets:
            b.suspension(d, wheelsets[i].x - bg.x, ws_dofs[i], 0.0, bg.primary_half_span, bg.primary_k,
                         bg.primary_c, bg.primary_lateral if lateral else None)
    if car_body is not None:
        c_ = comps(car_body.mass, car_body.roll_inertia, car_body.yaw_inertia)
        xc = cast(float, np.mean([bg.x for bg in bogies]))  # a numpy float64
        if len({bg.x for bg in bogies}) > 1:
            c_["pitch"] = car_body.pitch_inertia
        d = b.body("car_body", c_)
        for j, bg in enumerate(bogies):
            b.suspension(d, bg.x - xc, bogie_dofs[j], 0.0, car_body.secondary_half_span, car_body.secondary_k,
                         car_body.secondary_c, car_body.secondary_lateral if lateral else None)
    m, c, k = b.matrices()
    f = np.zeros(len(b.names))
    for i, name in enumerate(b.names):  # gravity on every translational DOF
        if name.endswith(".z"):
            f[i] = m[i, i] * G
    if car_body is None:
        assert axle_load is not None  # checked above
        carried = [set(bg.wheelsets) for bg in bogies]
        for j, bg in enumerate(bogies):
            own = bg.mass + sum(wheelsets[i].mass for i in bg.wheelsets)
            f[bogie_dofs[j]["z"]] += len(bg.wheelsets) * axle_load - own * G
        for i, w in enumerate(wheelsets):
            if not any(i in s for s in carried):
                f[ws_dofs[i]["z"]] += axle_load - w.mass * G
        if np.any(f[[i for i, n in enumerate(b.names) if n.endswith(".z")]] < 0):
            raise ValueError("the static axle load is smaller than the weight of the modelled masses")
    rows, wx, wr, wsi = [], [], [], []
    for i, w in enumerate(wheelsets):
        for rail, y in ((0, -w.contact_half_span), (1, w.contact_half_span)):
            row = np.zeros(len(b.names))
            for dof, v in b.point(ws_dofs[i], 0.0, y).items():
                row[dof] = v
            rows.append(row)
            wx.append(w.x)
            wr.append(rail)
            wsi.append(i)
    ws_idx = np.array([[d.get(c, -1) for c in ("z", "y", "roll", "yaw")] for d in ws_dofs], np.int64)
    vm = VehicleModel(tuple(b.names), m, c, k, f, np.array(rows), np.array(wx, float),
                      np.array(wr, np.int64), np.array(wsi, np.int64), wheelset_dofs=ws_idx,
                      pitch_inertia=np.array([w.pitch_inertia for w in wheelsets], float))
    return VehicleModel(**{**vm.__dict__, "axle_loads": static_axle_loads(vm, len(wheelsets))})


def static_axle_loads(vm: VehicleModel, n_wheelsets: int) -> np.ndarray:
    """Static axle loads [N] of the vehicle on a rigid, level track, shape (n_ws,).

    Solves the vehicle's equilibrium with every wheel held at zero displacement
    (the contact reactions are the Lagrange multipliers of that constraint).
    """
    n, nw = vm.n_dof, vm.n_wheels
    a = np.zeros((n + nw, n + nw))
    a[:n, :n] = vm.stiffness
    a[:n, n:] = vm.contact_rows.T
    a[n:, :n] = vm.contact_rows
    rhs = np.concatenate([vm.load, np.zeros(nw)])
    sol = np.linalg.lstsq(a, rhs, rcond=None)[0]
    wheel = sol[n:]
    return np.bincount(vm.wheel_set, weights=wheel, minlength=n_wheelsets)
