"""Finite-element model of a discretely supported two-rail track (thesis §5.1).

Axes (Fig. 5.2): x forward, y to the right of the direction of travel, z down.
Rail 0 is the left rail (y = -gauge/2), rail 1 the right rail (y = +gauge/2).

Each rail node owns four DOFs in the order of Eq. 5.1: z, y, phi, theta, where
phi and theta are the cross-section rotations of the vertical and the lateral
plane, signed like the slopes dz/dx and dy/dx (equal to them without shear).
Each sleeper owns z, y and roll (Eq. 5.15); roll is the right-hand rotation about
x, so a point at lateral offset y on the sleeper moves down by z + y*roll.
DOFs that are not modelled (here: the lateral plane) or are constrained by the
boundary have the index -1, so that adding them later only switches them on.

A sleeper is rigid (bounce and roll) or a beam bearer: a Timoshenko beam
across the track whose nodes own a deflection and a rotation dz/dy (§6.2, §6.5).
Rail pads connect each rail node at a sleeper to the sleeper's rail seat (direct
fixing) or to a baseplate on a baseplate pad on the seat (indirect fixing,
:mod:`vtirun.model.fixing`); a baseplate owns z, y and roll like a rigid sleeper.
Trackbed spring-dampers connect the sleeper to the rigid ground: on a rigid
sleeper one per end at lateral offset +-a (a the support offset); on a beam
bearer one per node, each carrying its share of the end's stiffness.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from vtirun.model import beam, fixing

Z, Y, PHI, THETA = 0, 1, 2, 3
ROLL = 2
LEFT, RIGHT = 0, 1


@dataclass(frozen=True)
class RailSections:
    """Section properties per rail and element, each shape (2, n_el).

    e [Pa], g [Pa], area [m^2], mass [kg/m], i_vertical [m^4] (vertical bending,
    about the horizontal axis), i_lateral [m^4], shear_factor [-] (Timoshenko kappa).
    """

    e: np.ndarray
    g: np.ndarray
    area: np.ndarray
    mass: np.ndarray
    i_vertical: np.ndarray
    i_lateral: np.ndarray
    shear_factor: np.ndarray


@dataclass(frozen=True)
class BeamBearer:
    """A sleeper or bearer modelled as a vertical Timoshenko beam across the track.

    nodes_y (m,) [m]: node positions from the track centre, increasing, holding
    both rail seats; ei [N*m^2], kga [N] (kappa*G*A), mass [kg/m] and rot_inertia
    [kg*m] (rho*I) per length; weights (m, 2): the share of the left and of the
    right sleeper end's trackbed carried at each node, each column summing to 1
    (the centre node may carry both). Node DOFs are the deflection z and the
    rotation dz/dy, which on a rigid sleeper is its roll.
    """

    nodes_y: np.ndarray
    ei: float
    kga: float
    mass: float
    rot_inertia: float
    weights: np.ndarray
    stress_per_moment: float = 0.0  # extreme-fibre bending stress per moment, (h/2)/I [1/m^3]


@dataclass(frozen=True)
class Supports:
    """The trackbed spring-dampers, one per (sleeper end, node carrying it).

    idx, coef (n_sup, 2): DOF rows of the spring compression (-1 padded); k [N/m],
    c [N*s/m], y [m] (n_sup,); end (n_sup,): the sleeper end (2 s + side) whose
    trackbed the spring is part of; weight (n_sup,): its share k / k_end of it;
    gap (n_sup,) [m]: gap under the sleeper at rest (0: seated); tensionless
    (n_sup,) bool: the spring cannot pull. A spring with a gap cannot pull either
    and is left out of the linear matrices (see :mod:`vtirun.solver.supports`).
    """

    idx: np.ndarray
    coef: np.ndarray
    k: np.ndarray
    c: np.ndarray
    y: np.ndarray
    end: np.ndarray
    weight: np.ndarray
    gap: np.ndarray
    tensionless: np.ndarray

    @property
    def nonlinear(self) -> np.ndarray:
        """Indices of the springs that may lift off or hang over a gap."""
        return np.flatnonzero(self.tensionless | (self.gap > 0))

    @property
    def in_matrix(self) -> np.ndarray:
        """(n_sup,) bool: the spring is part of the linear stiffness and damping."""
        return ~(self.gap > 0)


@dataclass(frozen=True)
class TrackModel:
    """Assembled track: mesh, DOF numbering, support data and sparse matrices.

    Shapes: nodes_x (n_nodes,); rail_dof (2, n_nodes, 4); sleeper_dof (n_s, 3)
    (rigid sleepers; rows of -1 for beam bearers); bearer_dof (n_bn, 2): z and
    rotation of every beam-bearer node, bearer_sleeper and bearer_y (n_bn,) its
    sleeper and lateral position [m]; bearer_elements (n_be, 4) the DOFs of each
    bearer element and bearer_element_k (n_be, 4, 4) its stiffness (for the
    bending moments); sleeper_x, sleeper_node (n_s,); pad and trackbed arrays
    (n_s, 2) indexed [sleeper, rail side: 0 left, 1 right], the trackbed ones per
    sleeper end (the sum over its springs). Matrices are CSR of shape
    (ndof, ndof) in [kg], [N*s/m], [N/m] (and the matching rotational units).
    bearer_element_stress (n_be,) [1/m^3]: extreme-fibre stress per bending moment.
    baseplates: the indirect fixings (none: every seat direct), baseplate_dof (n_b, 3)
    the z, y and roll DOFs of each (-1 where not modelled).
    """

    nodes_x: np.ndarray
    rail_dof: np.ndarray
    sleeper_dof: np.ndarray
    sleeper_x: np.ndarray
    sleeper_node: np.ndarray
    seat_y: np.ndarray          # (2,) lateral position of the rail seats [m]
    pad_k: np.ndarray
    pad_c: np.ndarray
    bed_k: np.ndarray
    bed_c: np.ndarray
    sections: RailSections
    supports: Supports
    bearer_dof: np.ndarray
    bearer_sleeper: np.ndarray
    bearer_y: np.ndarray
    bearer_elements: np.ndarray
    bearer_element_k: np.ndarray
    bearer_element_stress: np.ndarray
    mass: sp.csr_matrix
    damping: sp.csr_matrix
    stiffness: sp.csr_matrix
    baseplates: fixing.Baseplates = field(default_factory=fixing.none)
    baseplate_dof: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int64))

    @property
    def ndof(self) -> int:
        return self.mass.shape[0]

    @property
    def element_length(self) -> np.ndarray:
        return np.diff(self.nodes_x)

    def locate(self, x: float) -> tuple[int, float]:
        """Element index and local coordinate xi in [0, 1] of position x [m]."""
        e = int(np.clip(np.searchsorted(self.nodes_x, x, side="right") - 1, 0, self.nodes_x.size - 2))
        return e, (x - self.nodes_x[e]) / (self.nodes_x[e + 1] - self.nodes_x[e])

    @property
    def shear_parameter(self) -> np.ndarray:
        """Timoshenko shear parameter Phi of each rail element for vertical bending, (2, n_el)."""
        s = self.sections
        return beam.shear_parameter(self.element_length[None, :], s.e * s.i_vertical,
                                    s.shear_factor * s.g * s.area)

    @property
    def lateral(self) -> bool:
        """Whether the lateral plane (rail y, theta; sleeper y) is modelled."""
        return bool(np.any(self.rail_dof[:, :, Y] >= 0))

    @property
    def lateral_shear_parameter(self) -> np.ndarray:
        """Timoshenko shear parameter Phi of each rail element for lateral bending, (2, n_el)."""
        s = self.sections
        return beam.shear_parameter(self.element_length[None, :], s.e * s.i_lateral,
                                    s.shear_factor * s.g * s.area)

    def contact_vector(self, rail: int, x: float) -> tuple[np.ndarray, np.ndarray]:
        """DOF indices (4,) and shape-function weights (4,) of the vertical rail deflection at x.

        Constrained DOFs come with index -1; callers skip them.
        """
        e, xi = self.locate(x)
        idx = np.array([self.rail_dof[rail, e, Z], self.rail_dof[rail, e, PHI],
                        self.rail_dof[rail, e + 1, Z], self.rail_dof[rail, e + 1, PHI]])
        return idx, beam.hermite(xi, self.nodes_x[e + 1] - self.nodes_x[e], self.shear_parameter[rail, e])

    def contact_vectors(self, rail: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`contact_vector` for arrays of rails (n,) and positions (n,): (n, 4) each."""
        rail = np.asarray(rail, np.int64)
        x = np.asarray(x, float)
        e = np.clip(np.searchsorted(self.nodes_x, x, side="right") - 1, 0, self.nodes_x.size - 2)
        le = self.nodes_x[e + 1] - self.nodes_x[e]
        idx = np.stack([self.rail_dof[rail, e, Z], self.rail_dof[rail, e, PHI],
                        self.rail_dof[rail, e + 1, Z], self.rail_dof[rail, e + 1, PHI]], axis=-1)
        return idx, beam.hermite((x - self.nodes_x[e]) / le, le, self.shear_parameter[rail, e])

    def sleeper_end_map(self) -> tuple[np.ndarray, np.ndarray]:
        """Observation rows (2 n_s, m) of the sleeper-end trackbed compressions.

        Row 2 s + side is the stiffness-weighted mean compression of that end's
        springs, so that bed_k times it is their total elastic force; for a rigid
        sleeper it is its single spring z_s + y_b * roll. Indices are -1 padded.
        """
        sup = self.supports
        keep = sup.idx >= 0
        ends = np.broadcast_to(sup.end[:, None], keep.shape)
        rows = sp.coo_matrix(((sup.weight[:, None] * sup.coef)[keep], (ends[keep], sup.idx[keep])),
                             shape=(2 * self.sleeper_x.size, self.ndof)).tocsr()
        rows.sum_duplicates()
        return padded_rows(rows)

    def pad_map(self) -> tuple[np.ndarray, np.ndarray]:
        """Observation rows (2 n_s, 3) of the rail pad compressions z_rail - z_seat (z_rail
        - z_baseplate on an indirect fixing), ordered [sleeper 0 left, sleeper 0 right,
        sleeper 1 left, ...]."""
        rail_z = self.rail_dof[:, self.sleeper_node, Z].T.reshape(-1)
        seat_idx, seat_coef = fixing.on_rail_pads(self._seats(), self.baseplates, self.baseplate_dof[:, Z])
        return np.column_stack([rail_z, seat_idx]), np.column_stack([np.ones(rail_z.size), -seat_coef])

    def _seats(self) -> tuple[np.ndarray, np.ndarray]:
        return _seat_points(self.sleeper_dof, self.bearer_dof, self.bearer_sleeper, self.bearer_y, self.seat_y)

    def pad_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every vertical pad the step kernel observes: DOF indices and coefficients
        (n_p, 3) of its compression, stiffness [N/m] and damping [N*s/m] (n_p,). The
        rail pads (2 n_s, as :meth:`pad_map`), then the baseplate pads (n_b, in the
        order of ``baseplates``): z_baseplate - z_seat."""
        idx, coef = self.pad_map()
        bp = self.baseplates
        if not bp.size:
            return idx, coef, self.pad_k.ravel().copy(), self.pad_c.ravel().copy()
        b_idx, b_coef = fixing.pad_rows(bp, self.baseplate_dof[:, Z], self._seats())
        return (np.concatenate([idx, b_idx]), np.concatenate([coef, b_coef]),
                np.concatenate([self.pad_k.ravel(), bp.k]), np.concatenate([self.pad_c.ravel(), bp.c]))

    @property
    def fixing_stiffness(self) -> np.ndarray:
        """(n_s, 2) [N/m] static stiffness between the rail and the seat: the rail pad's,
        in series with the baseplate pad's on an indirect fixing."""
        k = self.pad_k.copy()
        bp = self.baseplates
        k.reshape(-1)[bp.seat] = fixing.series(k.reshape(-1)[bp.seat], bp.k)
        return k

    def bearer_observations(self) -> tuple[np.ndarray, np.ndarray]:
        """Rows (n_bn + 2 n_be, 4) of the beam bearers' node deflections [m], then their
        element-centre bending moments [N*m] (sagging positive), then the bottom-fibre
        stresses [Pa] (tension positive), -1 padded."""
        n_bn, n_be = self.bearer_dof.shape[0], self.bearer_elements.shape[0]
        idx = -np.ones((n_bn + 2 * n_be, 4), np.int64)
        coef = np.zeros((n_bn + 2 * n_be, 4))
        idx[:n_bn, 0] = self.bearer_dof[:, 0]
        coef[:n_bn, 0] = 1.0
        # the element's end moments give EI w'' at its centre; with w down, sagging is -EI w''
        moment = 0.5 * (self.bearer_element_k[:, 1, :] - self.bearer_element_k[:, 3, :])
        idx[n_bn:] = np.tile(self.bearer_elements, (2, 1))
        coef[n_bn:n_bn + n_be] = moment
        coef[n_bn + n_be:] = moment * self.bearer_element_stress[:, None]
        return idx, coef

    def vertical_translation(self) -> np.ndarray:
        """(ndof,): 1 on every vertical translation DOF, else 0; g M times it is the
        track's own weight as a consistent load."""
        r = np.zeros(self.ndof)
        for d in (self.rail_dof[:, :, Z].ravel(), self.sleeper_dof[:, Z], self.bearer_dof[:, 0],
                  self.baseplate_dof[:, Z]):
            r[d[d >= 0]] = 1.0
        return r


def padded_rows(rows: sp.csr_matrix) -> tuple[np.ndarray, np.ndarray]:
    """Sparse observation rows -> indices and coefficients (n, m), padded with -1 / 0."""
    counts = np.diff(rows.indptr)
    n = rows.shape[0]
    idx = -np.ones((n, max(1, int(counts.max(initial=0)))), np.int64)
    coef = np.zeros(idx.shape)
    r = np.repeat(np.arange(n), counts)
    pos = np.arange(rows.nnz) - np.repeat(rows.indptr[:-1], counts)
    idx[r, pos] = rows.indices
    coef[r, pos] = rows.data
    return idx, coef


def sleeper_points(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, sleeper, y) -> tuple[np.ndarray, np.ndarray]:
    """DOF indices and coefficients (n, 2) of the vertical displacement of the points
    at lateral positions y (n,) [m] on sleepers ``sleeper`` (n,): z + y * roll on a
    rigid sleeper, the deflection of the node there on a beam bearer."""
    sleeper = np.asarray(sleeper, np.int64)
    y = np.asarray(y, float)
    idx = sleeper_dof[sleeper][:, [Z, ROLL]].copy()
    coef = np.stack([np.ones(y.size), y], axis=-1)
    for i in np.flatnonzero(np.isin(sleeper, bearer_sleeper)):
        nodes = np.flatnonzero(bearer_sleeper == sleeper[i])
        n = nodes[np.argmin(np.abs(bearer_y[nodes] - y[i]))]
        if abs(bearer_y[n] - y[i]) > 1e-9:
            raise ValueError(f"sleeper {sleeper[i]}: no bearer node at y = {y[i]:.4f} m")
        idx[i] = (bearer_dof[n, 0], -1)
        coef[i] = (1.0, 0.0)
    return idx, coef


def _seat_points(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, seat_y):
    """sleeper_points of both rail seats of every sleeper, shape (n_s * 2, 2)."""
    n_s = sleeper_dof.shape[0]
    return sleeper_points(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, np.repeat(np.arange(n_s), 2),
                          np.tile(seat_y, n_s))


def mesh(sleeper_x: np.ndarray, elements_per_bay: int, overhang_elements: int) -> tuple[np.ndarray, np.ndarray]:
    """Rail node positions [m] and the node index of each sleeper.

    Each bay is divided into ``elements_per_bay`` equal elements; the rails run
    on past the end sleepers by ``overhang_elements`` elements of the end bays.
    """
    bays = np.diff(sleeper_x)
    t = np.arange(elements_per_bay) / elements_per_bay
    inner = (sleeper_x[:-1, None] + bays[:, None] * t[None, :]).ravel()
    h0, h1 = bays[0] / elements_per_bay, bays[-1] / elements_per_bay
    head = sleeper_x[0] - h0 * np.arange(overhang_elements, 0, -1)
    tail = sleeper_x[-1] + h1 * np.arange(1, overhang_elements + 1)
    nodes = np.concatenate([head, inner, [sleeper_x[-1]], tail])
    sleeper_node = overhang_elements + elements_per_bay * np.arange(sleeper_x.size)
    return nodes, sleeper_node


def number_dofs(n_nodes: int, sleeper_node: np.ndarray, rail_components, sleeper_components,
                constrained: list[tuple[int, int]], rigid: np.ndarray | None = None,
                bearer_sleeper: np.ndarray | None = None, baseplate_seat: np.ndarray | None = None):
    """Global DOF numbers ordered along the track (which keeps the matrices banded).

    ``rail_components`` / ``sleeper_components``: the active component indices of
    the rails and of the rigid sleepers (``rigid`` (n_s,) bool, default all), which
    the baseplates (at the seats ``baseplate_seat`` (n_b,), 2 sleeper + side) own too;
    ``constrained``: (node, component) pairs fixed on both rails;
    ``bearer_sleeper`` (n_bn,): the sleeper of each beam-bearer node, in
    increasing lateral position per sleeper; each gets a deflection and a rotation.
    Returns rail_dof (2, n_nodes, 4), sleeper_dof (n_s, 3), bearer_dof (n_bn, 2),
    baseplate_dof (n_b, 3), ndof.
    """
    n_s = sleeper_node.size
    rigid = np.ones(n_s, bool) if rigid is None else np.asarray(rigid, bool)
    bearer_sleeper = np.zeros(0, np.int64) if bearer_sleeper is None else np.asarray(bearer_sleeper, np.int64)
    seat = np.zeros(0, np.int64) if baseplate_seat is None else np.asarray(baseplate_seat, np.int64)
    rail_active = np.zeros((2, n_nodes, 4), bool)
    rail_active[:, :, list(rail_components)] = True
    for node, comp in constrained:
        rail_active[:, node, comp] = False
    sleeper_active = np.zeros((n_s, 3), bool)
    sleeper_active[np.ix_(rigid, list(sleeper_components))] = True
    if Y in sleeper_components:
        sleeper_active[:, Y] = True  # a beam bearer moves sideways as one body
    plate_active = np.zeros((seat.size, 3), bool)
    plate_active[:, list(sleeper_components)] = True
    # sort key: position along the track first, then rail / baseplate / sleeper / bearer
    # node and component (a model without baseplates keeps the numbering it had before them)
    slot = 1 << 16
    rail_key = (np.arange(n_nodes)[None, :, None] * slot + np.arange(2)[:, None, None] * 4
                + np.arange(4)[None, None, :])
    plate_key = sleeper_node[seat // 2][:, None] * slot + 8 + 3 * (seat % 2)[:, None] + np.arange(3)[None, :]
    sleeper_key = sleeper_node[:, None] * slot + 16 + np.arange(3)[None, :]
    rank = np.arange(bearer_sleeper.size) - np.searchsorted(bearer_sleeper, bearer_sleeper)
    bearer_key = (sleeper_node[bearer_sleeper][:, None] * slot + 24 + 2 * rank[:, None] + np.arange(2)[None, :])
    keys = np.concatenate([rail_key[rail_active], sleeper_key[sleeper_active], bearer_key.ravel(),
                           plate_key[plate_active]])
    order = np.empty(keys.size, np.int64)
    order[np.argsort(keys, kind="stable")] = np.arange(keys.size)
    rail_dof = -np.ones((2, n_nodes, 4), np.int64)
    sleeper_dof = -np.ones((n_s, 3), np.int64)
    plate_dof = -np.ones((seat.size, 3), np.int64)
    n_rail, n_sl, n_bn = int(rail_active.sum()), int(sleeper_active.sum()), bearer_key.size
    rail_dof[rail_active] = order[:n_rail]
    sleeper_dof[sleeper_active] = order[n_rail:n_rail + n_sl]
    bearer_dof = order[n_rail + n_sl:n_rail + n_sl + n_bn].reshape(-1, 2)
    plate_dof[plate_active] = order[n_rail + n_sl + n_bn:]
    return rail_dof, sleeper_dof, bearer_dof, plate_dof, keys.size


def _scatter(idx: np.ndarray, blocks: np.ndarray, ndof: int) -> sp.csr_matrix:
    """Sum element blocks (n, m, m) at DOF indices (n, m) into a CSR matrix; -1 skipped."""
    rows = np.broadcast_to(idx[:, :, None], blocks.shape)
    cols = np.broadcast_to(idx[:, None, :], blocks.shape)
    keep = (rows >= 0) & (cols >= 0) & (blocks != 0)
    return sp.coo_matrix((blocks[keep], (rows[keep], cols[keep])), shape=(ndof, ndof)).tocsr()


def _links(idx: np.ndarray, coef: np.ndarray, value: np.ndarray, ndof: int) -> sp.csr_matrix:
    """Matrix of discrete links sum_i value_i t_i t_i^T, t_i = coef_i at idx_i; shapes (n, m)."""
    blocks = value[:, None, None] * coef[:, :, None] * coef[:, None, :]
    return _scatter(idx, blocks, ndof)


def _supports(sleeper_dof, bearers, bearer_dof, bearer_sleeper, bearer_y, support_offset, bed_k, bed_c,
              gap, tensionless) -> Supports:
    """One spring per rigid sleeper end at +-support_offset; one per (end, node) of a
    beam bearer with the node's share of the end."""
    rows = []  # (sleeper, side, y, weight)
    for s, b in enumerate(bearers):
        if b is None:
            rows += [(s, 0, -support_offset[s], 1.0), (s, 1, support_offset[s], 1.0)]
        else:
            rows += [(s, side, y, w) for side in (0, 1) for y, w in zip(b.nodes_y, b.weights[:, side]) if w > 0]
    s_, side, y, w = (np.array(c) for c in zip(*rows))
    s_, side = s_.astype(np.int64), side.astype(np.int64)
    idx, coef = sleeper_points(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, s_, y)
    return Supports(idx=idx, coef=coef, k=w * bed_k[s_, side], c=w * bed_c[s_, side], y=y,
                    end=2 * s_ + side, weight=w, gap=gap[s_, side], tensionless=tensionless[s_, side] | (gap[s_, side] > 0))


def assemble(
    sleeper_x: np.ndarray,
    sections_fn,
    *,
    gauge: float,
    sleeper_mass: np.ndarray,
    sleeper_roll_inertia: np.ndarray,
    support_offset: np.ndarray,
    pad_k: np.ndarray,
    pad_c: np.ndarray,
    bed_k: np.ndarray,
    bed_c: np.ndarray,
    bearers=None,
    adjacent: np.ndarray | None = None,
    gap: np.ndarray | None = None,
    tensionless: np.ndarray | None = None,
    lateral: dict | None = None,
    baseplates: fixing.Baseplates | None = None,
    rayleigh: tuple[float, float] = (0.0, 0.0),
    elements_per_bay: int = 4,
    overhang_elements: int | None = None,
    boundary: str = "free",
) -> TrackModel:
    """Assemble the vertical track model.

    sleeper_x (n_s,) [m], increasing; ``sections_fn(x_mid) -> RailSections`` gives
    the section properties at element midpoints x_mid (n_el,) for both rails;
    gauge: lateral distance between the rail seats [m]; sleeper_mass [kg],
    sleeper_roll_inertia [kg*m^2], support_offset (lateral distance of each
    trackbed spring of a rigid sleeper from the track centre [m]) shape (n_s,);
    pad_k [N/m], pad_c [N*s/m], bed_k [N/m], bed_c [N*s/m] shape (n_s, 2) per
    sleeper and side (left, right); ``bearers`` (n_s,): a :class:`BeamBearer` or
    None (rigid) per sleeper; ``adjacent`` (n_s, 3): lateral position [m], vertical
    stiffness [N/m] and roll stiffness [N*m/rad] of the adjacent track a long
    bearer also carries, acting at that point (zero stiffness: none); ``gap``
    (n_s, 2) [m] and ``tensionless`` (n_s, 2) bool per sleeper end; ``lateral``:
    None for the vertical model, else the lateral plane's pad_k, pad_c (n_s, 2)
    [N/m, N*s/m] per rail seat and bed_k, bed_c (n_s,) per sleeper; ``baseplates``:
    the indirect fixings (None: every seat direct), whose rail pads are pad_k,
    pad_c (and lateral pad_k, pad_c) of their seats; rayleigh =
    (alpha [1/s], beta [s]) for the rails' own damping (Eq. 5.12); boundary at
    the rail ends: "free", "pinned" (z fixed) or "clamped" (z and slope fixed).
    """
    sleeper_x = np.asarray(sleeper_x, float)
    n_s = sleeper_x.size
    bearers = [None] * n_s if bearers is None else list(bearers)
    gap = np.zeros((n_s, 2)) if gap is None else np.asarray(gap, float)
    tensionless = np.zeros((n_s, 2), bool) if tensionless is None else np.asarray(tensionless, bool)
    if overhang_elements is None:
        overhang_elements = max(1, elements_per_bay // 2)
    nodes, sleeper_node = mesh(sleeper_x, elements_per_bay, overhang_elements)
    rigid = np.array([b is None for b in bearers])
    beam_of = [s for s in range(n_s) if bearers[s] is not None]
    bearer_sleeper = np.concatenate([np.full(bearers[s].nodes_y.size, s) for s in beam_of] or [np.zeros(0, int)])
    bearer_y = np.concatenate([bearers[s].nodes_y for s in beam_of] or [np.zeros(0)])
    bp = fixing.none() if baseplates is None else baseplates
    rail_dof, sleeper_dof, bearer_dof, bp_dof, ndof = _numbering(nodes.size, sleeper_node, boundary,
                                                                 lateral is not None, rigid, bearer_sleeper, bp.seat)
    sec = sections_fn(0.5 * (nodes[:-1] + nodes[1:]))
    k_rail, m_rail = _rail_matrices(np.diff(nodes), sec, rail_dof, lateral is not None, ndof)
    b_idx, b_k, b_m, prop = _bearer_elements(bearers, bearer_dof, bearer_sleeper, bearer_y)
    m_sleeper = sp.coo_matrix(
        (np.concatenate([sleeper_mass[rigid], sleeper_roll_inertia[rigid]]),
         (np.concatenate([sleeper_dof[rigid, Z], sleeper_dof[rigid, ROLL]]),) * 2),
        shape=(ndof, ndof)).tocsr()
    k_lat = c_lat = sp.csr_matrix((ndof, ndof))
    if lateral is not None:
        m_sleeper = m_sleeper + sp.coo_matrix((sleeper_mass, (sleeper_dof[:, Y], sleeper_dof[:, Y])),
                                              shape=(ndof, ndof)).tocsr()
        k_lat, c_lat = _lateral_links(lateral, rail_dof, sleeper_dof, sleeper_node, bp, bp_dof[:, Y], ndof)
    seat_y = np.array([-0.5 * gauge, 0.5 * gauge])
    sup = _supports(sleeper_dof, bearers, bearer_dof, bearer_sleeper, bearer_y, support_offset, bed_k, bed_c,
                    gap, tensionless)
    seats = _seat_points(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, seat_y)
    k_pad, c_pad = _pad_links(pad_k, pad_c, rail_dof[:, sleeper_node, Z].T.reshape(-1),
                              fixing.on_rail_pads(seats, bp, bp_dof[:, Z]), ndof)
    if bp.size:
        rot = _seat_rotations(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, bp.sleeper, seat_y[bp.side])
        m_bp, k_bp, c_bp = _baseplate_links(bp, bp_dof, seats, rot, sleeper_dof[bp.sleeper, Y], ndof)
        m_sleeper, k_pad, c_pad = m_sleeper + m_bp, k_pad + k_bp, c_pad + c_bp
    lin = sup.in_matrix
    k_bed = _links(sup.idx[lin], sup.coef[lin], sup.k[lin], ndof)
    c_bed = _links(sup.idx[lin], sup.coef[lin], sup.c[lin], ndof)
    k_adj = sp.csr_matrix((ndof, ndof))
    if adjacent is not None and np.any(adjacent[:, 1:] > 0):
        k_adj = _adjacent_track(np.asarray(adjacent, float), rigid, sleeper_dof, bearer_dof, bearer_sleeper,
                                bearer_y, ndof)
    alpha, beta = rayleigh
    return TrackModel(
        nodes, rail_dof, sleeper_dof, sleeper_x, sleeper_node, seat_y,
        pad_k, pad_c, bed_k, bed_c, sec, sup, bearer_dof, bearer_sleeper, bearer_y, b_idx, b_k, prop[:, 4],
        mass=(m_rail + m_sleeper + _scatter(b_idx, b_m, ndof)).tocsr(),
        damping=(alpha * m_rail + beta * k_rail + c_pad + c_bed + c_lat).tocsr(),
        stiffness=(k_rail + _scatter(b_idx, b_k, ndof) + k_pad + k_bed + k_adj + k_lat).tocsr(),
        baseplates=bp, baseplate_dof=bp_dof,
    )


def _numbering(n_nodes: int, sleeper_node: np.ndarray, boundary: str, lateral: bool, rigid: np.ndarray,
               bearer_sleeper: np.ndarray, baseplate_seat: np.ndarray):
    """:func:`number_dofs` for the planes of the model (vertical, or vertical and
    lateral) with the rail ends held as ``boundary`` says ("free", "pinned",
    "clamped"); Y and THETA are held with Z and PHI."""
    fixed = {"free": [], "pinned": [Z], "clamped": [Z, PHI]}[boundary]
    if lateral:
        fixed = fixed + [c + 1 for c in fixed]  # Y, THETA follow Z, PHI
    constrained = [(node, c) for node in (0, n_nodes - 1) for c in fixed]
    return number_dofs(n_nodes, sleeper_node, (Z, PHI) if not lateral else (Z, Y, PHI, THETA),
                       (Z, ROLL) if not lateral else (Z, Y, ROLL), constrained, rigid, bearer_sleeper,
                       baseplate_seat)


def _pad_links(pad_k: np.ndarray, pad_c: np.ndarray, rail_z: np.ndarray, seats, ndof: int):
    """Stiffness and damping (ndof, ndof) of the rail pads: ``pad_k``, ``pad_c``
    (n_s, 2) [N/m, N*s/m] between the rail's z DOF above each seat ``rail_z`` (2 n_s,)
    and the seat point ``seats`` = (DOF indices, coefficients) on the sleeper."""
    seat_idx, seat_coef = seats
    pad_idx = np.column_stack([rail_z, seat_idx])
    pad_coef = np.column_stack([np.ones(rail_z.size), -seat_coef])
    return _links(pad_idx, pad_coef, pad_k.ravel(), ndof), _links(pad_idx, pad_coef, pad_c.ravel(), ndof)


def _rail_matrices(length: np.ndarray, sec, rail_dof: np.ndarray, lateral: bool, ndof: int):
    """Stiffness and mass (ndof, ndof) of both rails' Timoshenko elements of lengths
    ``length`` (n_el,) [m], in the vertical plane and, if ``lateral``, the lateral one."""
    n_el = length.size
    m_blocks, k_blocks, idx = [], [], []
    planes = ((Z, PHI, sec.i_vertical),) if not lateral else ((Z, PHI, sec.i_vertical), (Y, THETA, sec.i_lateral))
    for r in (LEFT, RIGHT):
        for w_, s_, inertia in planes:
            ei = sec.e[r] * inertia[r]
            kga = sec.shear_factor[r] * sec.g[r] * sec.area[r]
            rho_i = sec.mass[r] / sec.area[r] * inertia[r]
            k_blocks.append(beam.stiffness(length, ei, kga))
            m_blocks.append(beam.mass(length, sec.mass[r], rho_i, ei, kga))
            e = np.arange(n_el)
            idx.append(np.stack([rail_dof[r, e, w_], rail_dof[r, e, s_],
                                 rail_dof[r, e + 1, w_], rail_dof[r, e + 1, s_]], axis=1))
    rail_idx = np.concatenate(idx)
    return _scatter(rail_idx, np.concatenate(k_blocks), ndof), _scatter(rail_idx, np.concatenate(m_blocks), ndof)


def _bearer_elements(bearers, bearer_dof: np.ndarray, bearer_sleeper: np.ndarray, bearer_y: np.ndarray):
    """The beam bearers' elements: DOF indices (n_be, 4), stiffness and mass blocks
    (n_be, 4, 4) and the properties (n_be, 5) ei, kga, mass, rot_inertia,
    stress_per_moment of each. Consecutive nodes of the same sleeper form an element."""
    first = np.flatnonzero(np.diff(bearer_sleeper) == 0) if bearer_sleeper.size else np.zeros(0, int)
    b_idx = np.column_stack([bearer_dof[first, 0], bearer_dof[first, 1], bearer_dof[first + 1, 0],
                             bearer_dof[first + 1, 1]]) if first.size else np.zeros((0, 4), np.int64)
    prop = np.array([[bearers[s].ei, bearers[s].kga, bearers[s].mass, bearers[s].rot_inertia,
                      bearers[s].stress_per_moment] for s in bearer_sleeper[first]]).reshape(-1, 5)
    b_len = bearer_y[first + 1] - bearer_y[first] if first.size else np.zeros(0)
    b_k = beam.stiffness(b_len, prop[:, 0], prop[:, 1]) if first.size else np.zeros((0, 4, 4))
    b_m = beam.mass(b_len, prop[:, 2], prop[:, 3], prop[:, 0], prop[:, 1]) if first.size else np.zeros((0, 4, 4))
    return b_idx, b_k, b_m, prop


def _lateral_links(lateral: dict, rail_dof: np.ndarray, sleeper_dof: np.ndarray, sleeper_node: np.ndarray,
                   bp: fixing.Baseplates, bp_y: np.ndarray, ndof: int):
    """Stiffness and damping (ndof, ndof) of the lateral pads (rail y at the sleeper
    to the sleeper's y, or to the baseplate's ``bp_y`` (n_b,) on an indirect fixing)
    and the lateral trackbed (sleeper y to ground)."""
    n_s = sleeper_dof.shape[0]
    under = np.repeat(sleeper_dof[:, Y], 2)
    under[bp.seat] = bp_y
    lat_idx = np.column_stack([rail_dof[:, sleeper_node, Y].T.reshape(-1), under])
    lat_coef = np.tile([1.0, -1.0], (lat_idx.shape[0], 1))
    bed_idx = sleeper_dof[:, [Y]]
    k_lat = (_links(lat_idx, lat_coef, np.asarray(lateral["pad_k"], float).ravel(), ndof)
             + _links(bed_idx, np.ones((n_s, 1)), np.asarray(lateral["bed_k"], float), ndof))
    c_lat = (_links(lat_idx, lat_coef, np.asarray(lateral["pad_c"], float).ravel(), ndof)
             + _links(bed_idx, np.ones((n_s, 1)), np.asarray(lateral["bed_c"], float), ndof))
    return k_lat, c_lat


def _seat_rotations(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, sleeper, y) -> np.ndarray:
    """(n,) the DOF of the seat's roll at lateral positions y (n,) [m] on sleepers
    ``sleeper`` (n,): a rigid sleeper's roll, or the rotation dz/dy of the beam
    bearer's node there (the node exists: :func:`sleeper_points` checked it)."""
    rot = sleeper_dof[np.asarray(sleeper, np.int64), ROLL].copy()
    for i in np.flatnonzero(np.isin(sleeper, bearer_sleeper)):
        nodes = np.flatnonzero(bearer_sleeper == sleeper[i])
        rot[i] = bearer_dof[nodes[np.argmin(np.abs(bearer_y[nodes] - y[i]))], 1]
    return rot


def _baseplate_links(bp: fixing.Baseplates, bp_dof: np.ndarray, seats, seat_rot: np.ndarray,
                     sleeper_y: np.ndarray, ndof: int):
    """Mass, stiffness and damping (ndof, ndof) of the baseplates (bp_dof (n_b, 3): z,
    y, roll) and their pads: z to the seat point (``seats`` (2 n_s, m) of all seats),
    roll to the seat's roll DOF ``seat_rot`` (n_b,), y (3-D) to the sleeper's y
    ``sleeper_y`` (n_b,). The rail pads on them are the rail pads' links."""
    dz, dy, dr = bp_dof[:, Z], bp_dof[:, Y], bp_dof[:, ROLL]
    dofs, inertia = np.concatenate([dz, dy, dr]), np.concatenate([bp.mass, bp.mass, bp.roll_inertia])
    keep = dofs >= 0  # no y in the vertical model
    m = sp.coo_matrix((inertia[keep], (dofs[keep], dofs[keep])), shape=(ndof, ndof)).tocsr()
    z_idx, z_coef = fixing.pad_rows(bp, dz, seats)
    pair = np.tile([1.0, -1.0], (bp.size, 1))
    r_idx, y_idx = np.column_stack([dr, seat_rot]), np.column_stack([dy, sleeper_y])
    k = _links(z_idx, z_coef, bp.k, ndof) + _links(r_idx, pair, bp.roll_k, ndof)
    c = _links(z_idx, z_coef, bp.c, ndof) + _links(r_idx, pair, bp.roll_c, ndof)
    if np.any(dy >= 0):
        k, c = k + _links(y_idx, pair, bp.lateral_k, ndof), c + _links(y_idx, pair, bp.lateral_c, ndof)
    return m, k, c


def _adjacent_track(adjacent: np.ndarray, rigid: np.ndarray, sleeper_dof: np.ndarray, bearer_dof: np.ndarray,
                    bearer_sleeper: np.ndarray, bearer_y: np.ndarray, ndof: int):
    """Stiffness (ndof, ndof) of the adjacent track a long bearer also carries:
    ``adjacent`` (n_s, 3) lateral position [m], vertical [N/m] and roll [N*m/rad]
    stiffness, acting on the sleeper (rigid) or the bearer node nearest that point."""
    n_s = adjacent.shape[0]
    pts = sleeper_points(sleeper_dof, bearer_dof, bearer_sleeper, bearer_y, np.arange(n_s), adjacent[:, 0])
    rot = np.where(rigid, sleeper_dof[:, ROLL], -1)
    for s in np.flatnonzero(~rigid):
        rot[s] = bearer_dof[np.flatnonzero(bearer_sleeper == s)[np.argmin(
            np.abs(bearer_y[bearer_sleeper == s] - adjacent[s, 0]))], 1]
    return (_links(pts[0], pts[1], adjacent[:, 1], ndof)
            + _links(rot[:, None], np.ones((n_s, 1)), adjacent[:, 2], ndof))
