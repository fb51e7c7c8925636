"""A single bearer as a 2-D Timoshenko beam on a Winkler support (thesis §6.2.1).

The bearer (length L, free ends) is divided into equal elements; the trackbed is
a support modulus k(y) [N/m per m of bearer] lumped into nodal springs. Loads
are vertical forces at the rail seats. A tensionless support lets the bearer
lift: springs in tension are removed until the set of lifted nodes is stable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from vtirun.model import beam
from vtirun.model.patterns import PATTERNS
from vtirun.model.track import BeamBearer

#: Table 6.1: concrete bearer
CONCRETE = {"e": 43e9, "g": 18.7e9, "density": 2500.0, "shear_factor": 0.84, "width": 0.295, "height": 0.165,
            "i": 1.104e-4}


@dataclass(frozen=True)
class Bearer:
    """length [m]; e, g [Pa]; density [kg/m^3]; shear_factor [-]; width, height [m];
    i [m^4] second moment (vertical bending)."""

    length: float
    e: float = CONCRETE["e"]
    g: float = CONCRETE["g"]
    density: float = CONCRETE["density"]
    shear_factor: float = CONCRETE["shear_factor"]
    width: float = CONCRETE["width"]
    height: float = CONCRETE["height"]
    i: float = CONCRETE["i"]

    @property
    def area(self) -> float:
        return self.width * self.height


@dataclass(frozen=True)
class BearerMesh:
    """Node positions y (n + 1,) [m] from the left end, stiffness and mass matrices
    (2(n + 1), 2(n + 1)) with DOFs (w, rotation) per node."""

    y: np.ndarray
    stiffness: np.ndarray
    mass: np.ndarray


def segment_nodes(edges: np.ndarray, n_elements: int) -> np.ndarray:
    """Nodes over consecutive segments [edges[i], edges[i+1]], with elements shared
    in proportion to their lengths and at least one per segment."""
    lengths = np.diff(edges)
    n = np.maximum(1, np.round(n_elements * lengths / lengths.sum()).astype(int))
    return np.unique(np.concatenate([np.linspace(a, b, k + 1) for a, b, k in zip(edges, edges[1:], n)]))


def track_bearer(kind: str, length: float, gauge: float, mass: float, section: dict, pattern="constant",
                 six_foot_overhang: float | None = None, six_foot_right: bool = True, elements: int = 12,
                 seat_width: float = 0.3) -> BeamBearer:
    """A bearer of the dynamic track as a beam (track.BeamBearer), thesis §6.2.1 and §6.5.

    kind "semi-flexible": four elements, ends - seat - centre - seat - end, and five
    equal springs scaled by the five pattern multipliers (the thesis's K_end / 2.5
    each for the constant pattern); "flexible": ``elements`` elements, each node
    carrying the support over its tributary length times the pattern multiplier
    of its region (the seat regions ``seat_width`` [m] wide). Either way each
    end's springs are scaled to carry that end's trackbed stiffness, so the rigid
    and beam models share one trackbed. length, gauge, six_foot_overhang [m];
    mass [kg] of the whole bearer, spread uniformly; section: e, g [Pa],
    shear_factor, width, height [m], i [m^4].
    """
    half = gauge / 2
    six = (length - gauge) / 2 if six_foot_overhang is None else six_foot_overhang
    cess = length - gauge - six
    y0, y1 = (-half - cess, half + six) if six_foot_right else (-half - six, half + cess)
    mult = np.asarray(PATTERNS[pattern] if isinstance(pattern, str) else pattern, float)
    if kind == "semi-flexible":
        y = np.array([y0, -half, 0.0, half, y1])
        raw = mult.copy()
    else:
        y = segment_nodes(np.array([y0, -half, 0.0, half, y1]), elements)
        h = np.diff(y)
        tributary = np.concatenate([[h[0] / 2], (h[:-1] + h[1:]) / 2, [h[-1] / 2]])
        regions = np.searchsorted([-half - seat_width / 2, -half + seat_width / 2, half - seat_width / 2,
                                   half + seat_width / 2], y, side="right")
        raw = tributary * mult[regions]
    # each end's trackbed: the nodes on its side, the centre node shared half and half
    left = np.where(y < -1e-12, raw, np.where(np.abs(y) <= 1e-12, raw / 2, 0.0))
    right = raw - left
    weights = np.column_stack([left / left.sum(), right / right.sum()])
    area = section["width"] * section["height"]
    per_length = mass / length
    return BeamBearer(nodes_y=y, ei=section["e"] * section["i"], kga=section["shear_factor"] * section["g"] * area,
                      mass=per_length, rot_inertia=per_length / area * section["i"], weights=weights,
                      stress_per_moment=section["height"] / 2 / section["i"])


def mesh(b: Bearer, n_elements: int = 60) -> BearerMesh:
    """``n_elements`` equal elements over the bearer."""
    return mesh_at(b, np.linspace(0.0, b.length, n_elements + 1))


def mesh_at(b: Bearer, y: np.ndarray) -> BearerMesh:
    """The bearer's section on nodes y (n + 1,) [m], increasing (any spacing, e.g. the
    ends, seats and centre of the semi-flexible model)."""
    y = np.asarray(y, float)
    if y.ndim != 1 or y.size < 2 or np.any(np.diff(y) <= 0):
        raise ValueError("bearer nodes must increase")
    n_elements = y.size - 1
    le = np.diff(y)
    ei, kga = np.full(n_elements, b.e * b.i), np.full(n_elements, b.shear_factor * b.g * b.area)
    ke = beam.stiffness(le, ei, kga)
    me = beam.mass(le, np.full(n_elements, b.density * b.area), np.full(n_elements, b.density * b.i), ei, kga)
    n = 2 * (n_elements + 1)
    k, m = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_elements):
        s = slice(2 * e, 2 * e + 4)
        k[s, s] += ke[e]
        m[s, s] += me[e]
    return BearerMesh(y, k, m)


def support_springs(y: np.ndarray, modulus, length: float) -> np.ndarray:
    """Nodal spring stiffness (n + 1,) [N/m] of a support modulus k(y) [N/m^2]: each
    node carries the modulus over half of each adjacent element (trapezoidal rule).
    ``modulus`` is a number or a callable of y."""
    k = np.asarray(modulus(y) if callable(modulus) else np.full(y.size, float(modulus)), float)
    h = np.diff(y)
    tributary = np.zeros(y.size)
    tributary[:-1] += h / 2
    tributary[1:] += h / 2
    return k * tributary


def pattern_modulus(modulus: float, pattern, seats: tuple[float, float], seat_width: float = 0.3):
    """k(y) [N/m^2] of a five-region pattern (a name of PATTERNS or five multipliers);
    the seat regions are ``seat_width`` [m] wide, centred on the rail seats [m]."""
    mult = PATTERNS[pattern] if isinstance(pattern, str) else tuple(pattern)
    if len(mult) != 5:
        raise ValueError("a support pattern has five regions")
    a, b = seats
    edges = np.array([a - seat_width / 2, a + seat_width / 2, b - seat_width / 2, b + seat_width / 2])

    def k(y):
        return modulus * np.asarray(mult)[np.searchsorted(edges, y, side="right")]

    return k


@dataclass(frozen=True)
class StaticBearer:
    """Deflection w (n + 1,) [m, down], bending moment (n_el,) [N m] at element centres
    (sagging positive), support force per node (n + 1,) [N] (the trackbed springs only,
    not the extra springs of a :class:`NodeSpring`), lifted nodes (n + 1,) bool, and
    the cross-section rotation (n + 1,) [rad, sign of dw/dy]."""

    y: np.ndarray
    deflection: np.ndarray
    moment: np.ndarray
    support_force: np.ndarray
    lifted: np.ndarray
    rotation: np.ndarray | None = None


@dataclass(frozen=True)
class NodeSpring:
    """Springs added at the point y [m] of a bearer: a vertical one [N/m] on its
    deflection and a rotational (roll) one [N m/rad] on its cross-section rotation,
    e.g. the adjacent track at the 6ft end of the through-route part (Fig. 6.13).
    The two are uncoupled, as the thesis adds them."""

    y: float
    vertical: float = 0.0
    roll: float = 0.0


def _node_of(y: np.ndarray, at: float) -> int:
    """Index of the node at position ``at`` [m]; extra springs sit on nodes."""
    i = int(np.argmin(np.abs(y - at)))
    if abs(y[i] - at) > 1e-9 * max(1.0, abs(at)):
        raise ValueError(f"no bearer node at y = {at:g} m for the extra springs")
    return i


def static(b: Bearer, springs: np.ndarray, loads: list[tuple[float, float]], n_elements: int = 60,
           tensionless: bool = False) -> StaticBearer:
    """Static solution under point loads [(position y [m], force [N, down])] on
    ``n_elements`` equal elements with nodal springs (n_elements + 1,) [N/m]."""
    return static_at(b, np.linspace(0.0, b.length, n_elements + 1), springs, loads, tensionless=tensionless)


def static_at(b: Bearer, y: np.ndarray, springs: np.ndarray, loads: list[tuple[float, float]],
              extra: tuple[NodeSpring, ...] | list[NodeSpring] = (), tensionless: bool = False) -> StaticBearer:
    """Static solution of the bearer on nodes y (n + 1,) [m] (increasing, any spacing)
    with trackbed springs (n + 1,) [N/m] (or one for all) at the nodes, ``extra`` springs at nodes, under
    point loads [(y [m], force [N, down])] anywhere on the bearer (shear-consistent
    shape functions, so a load between nodes is placed exactly). ``tensionless``: the
    trackbed springs cannot pull (the extra springs always act)."""
    m_ = mesh_at(b, y)
    n = m_.y.size
    n_elements = n - 1
    springs = np.broadcast_to(np.asarray(springs, float), (n,))  # one value for all nodes, as static() took
    f = np.zeros(2 * n)
    for pos, force in loads:
        e = int(np.clip(np.searchsorted(m_.y, pos, side="right") - 1, 0, n_elements - 1))
        le = m_.y[e + 1] - m_.y[e]
        phi = beam.shear_parameter(le, b.e * b.i, b.shear_factor * b.g * b.area)
        f[2 * e:2 * e + 4] += force * beam.hermite((pos - m_.y[e]) / le, le, phi)
    k0 = m_.stiffness.copy()
    for sp in extra:
        i = _node_of(m_.y, sp.y)
        k0[2 * i, 2 * i] += sp.vertical
        k0[2 * i + 1, 2 * i + 1] += sp.roll
    active = np.ones(n, bool)
    for _ in range(n + 2):
        k = k0.copy()
        k[np.arange(0, 2 * n, 2), np.arange(0, 2 * n, 2)] += springs * active
        u = np.linalg.solve(k, f)
        w = u[0::2]
        if not tensionless:
            break
        now = w > 0  # a spring only pushes: where the bearer lifts off, it carries nothing
        if np.array_equal(now, active):
            break
        active = now
    else:
        raise RuntimeError("the lift-off of the tensionless support did not settle")
    ke = beam.stiffness(np.diff(m_.y), np.full(n_elements, b.e * b.i),
                        np.full(n_elements, b.shear_factor * b.g * b.area))
    end_forces = np.einsum("eij,ej->ei", ke, np.stack([u[2 * e:2 * e + 4] for e in range(n_elements)]))
    # the element's end forces give EI w'' at its centre; with w down, sagging is -EI w''
    moment = 0.5 * (end_forces[:, 1] - end_forces[:, 3])
    return StaticBearer(m_.y, w, moment, springs * active * w, ~active, u[1::2])


@dataclass(frozen=True)
class RigidStatic:
    """A rigid bearer's static state: deflection ``bounce`` [m, down] at y = 0 and
    ``roll`` [rad] = dw/dy; springs at y (n,) [m] carrying support_force (n,) [N]."""

    bounce: float
    roll: float
    y: np.ndarray
    support_force: np.ndarray

    def deflection(self, y) -> np.ndarray:
        """w [m, down] at the positions y [m] (any shape)."""
        return self.bounce + self.roll * np.asarray(y, float)


def rigid_static(y: np.ndarray, springs: ArrayLike, loads: list[tuple[float, float]],
                 extra: tuple[NodeSpring, ...] | list[NodeSpring] = ()) -> RigidStatic:
    """A rigid bearer (bounce and roll) on vertical springs (n,) [N/m] at y (n,) [m],
    plus ``extra`` springs (a vertical one at its y, a roll one on the body's roll),
    under point loads [(y [m], force [N, down])]. Positions in one frame, any origin."""
    y, springs = np.asarray(y, float), np.asarray(springs, float)
    ev = np.array([[sp.y, sp.vertical] for sp in extra]).reshape(-1, 2)
    yk, kk = np.concatenate([y, ev[:, 0]]), np.concatenate([springs, ev[:, 1]])
    # w(y) = bounce + roll y, so a spring k at y adds k [1, y; y, y^2]
    k = np.array([[kk.sum(), kk @ yk], [kk @ yk, kk @ yk**2 + sum(sp.roll for sp in extra)]])
    p = np.array([[force, force * pos] for pos, force in loads]).reshape(-1, 2).sum(axis=0)
    bounce, roll = np.linalg.solve(k, p)
    return RigidStatic(float(bounce), float(roll), y, springs * (bounce + roll * y))


def modes(b: Bearer, n_modes: int = 4, n_elements: int = 60, springs: np.ndarray | None = None) -> np.ndarray:
    """Natural frequencies [Hz] of the bearer, free-free (or on ``springs``), excluding
    the rigid-body modes of a free bearer."""
    m_ = mesh(b, n_elements)
    k = m_.stiffness.copy()
    if springs is not None:
        k[np.arange(0, k.shape[0], 2), np.arange(0, k.shape[0], 2)] += springs
    import scipy.linalg  # lazily: only the bearer study needs its modes

    w2 = scipy.linalg.eigh(k, m_.mass, eigvals_only=True)
    f = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)
    if springs is None:
        f = f[2:]  # bounce and pitch of the free bearer
    return f[:n_modes]


def region_springs(y: np.ndarray, edges, modulus) -> np.ndarray:
    """Nodal springs (n + 1,) [N/m] at nodes y (n + 1,) [m] of a piecewise-constant
    support modulus: ``modulus`` (m + 1,) [N/m^2] before, between and after the
    increasing ``edges`` (m,) [m], integrated exactly over each node's tributary
    length (half of each adjacent element), so the springs add up to the modulus's
    integral whatever the mesh."""
    y = np.asarray(y, float)
    breaks = np.concatenate([[y[0]], np.asarray(edges, float), [y[-1]]])
    cumulative = np.concatenate([[0.0], np.cumsum(np.diff(breaks) * np.asarray(modulus, float))])
    bounds = np.concatenate([[y[0]], (y[1:] + y[:-1]) / 2, [y[-1]]])
    return np.diff(np.interp(bounds, breaks, cumulative))


def adjacent_stiffness(k_ends, distances, roll: str = "k d^2") -> tuple[float, float]:
    """The adjacent track as springs at the joint (Fig. 6.13): its supports k_ends (n,)
    [N/m] at ``distances`` (n,) [m] from the joint give vertical = sum k_i [N/m] and,
    with ``roll`` "k d^2", roll = sum k_i d_i^2 [N m/rad] (a spring k at a lever arm d
    resists a rotation theta with the moment k d^2 theta). "k d" is the thesis's words
    taken literally, sum k_i d_i [N], used as N m/rad with d in metres; it is the
    vertical-roll coupling term of a rigid adjacent part, not a roll stiffness."""
    k, d = np.asarray(k_ends, float), np.asarray(distances, float)
    if roll == "k d^2":
        return float(k.sum()), float(k @ d**2)
    if roll == "k d":
        return float(k.sum()), float(k @ d)
    raise ValueError(f"roll reading {roll!r}: 'k d^2' or 'k d'")
