"""Direct and indirect rail fixings (thesis §3.2: "direct fastening", "indirect fastening").

Direct fixing: rail -> rail pad -> rail seat of the sleeper or bearer.
Indirect fixing: rail -> rail pad -> baseplate -> baseplate pad -> rail seat.

A baseplate is a rigid body of mass m [kg] and roll inertia I [kg*m^2]. It owns a
vertical deflection z (down), a roll about x (the sleepers' right-hand rotation, so a
point at lateral offset e from its centre moves down by z + e * roll) and, in the
3-D model, a lateral displacement y. The rail pad joins the rail's z above the seat
to the baseplate's z (3-D: the rail's y to its y), as it joins the seat point on a
direct fixing. The baseplate pad lies evenly over the baseplate's width w across
the track: its vertical spring-damper (k, c) joins the baseplate's z to the seat
point's, its roll spring-damper (k w^2 / 12, c w^2 / 12) the baseplate's roll to the
seat's (the sleeper's roll, or the rotation dz/dy of the bearer node under the
seat), and in 3-D a lateral one its y to the sleeper's y. Like the sleepers', the
lateral forces act without a lever arm, so roll and sway do not couple.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Baseplates:
    """The baseplates of a track, one per (sleeper, rail seat) that has one, each
    array (n_b,), ordered by sleeper then side: sleeper, side (0 left, 1 right);
    mass [kg], roll_inertia [kg*m^2]; the baseplate pad's k [N/m], c [N*s/m],
    roll_k [N*m/rad], roll_c [N*m*s/rad], and lateral_k [N/m], lateral_c [N*s/m]
    (used by the 3-D model only)."""

    sleeper: np.ndarray
    side: np.ndarray
    mass: np.ndarray
    roll_inertia: np.ndarray
    k: np.ndarray
    c: np.ndarray
    roll_k: np.ndarray
    roll_c: np.ndarray
    lateral_k: np.ndarray
    lateral_c: np.ndarray

    @property
    def size(self) -> int:
        return int(self.sleeper.size)

    @property
    def seat(self) -> np.ndarray:
        """(n_b,) the rail seat of each, 2 sleeper + side (the order of the pad rows)."""
        return 2 * self.sleeper + self.side


def none() -> Baseplates:
    """No baseplates: every seat has the direct fixing."""
    empty = np.zeros(0)
    return Baseplates(np.zeros(0, np.int64), np.zeros(0, np.int64), *([empty] * 8))


def baseplates(sleeper, side, *, mass, roll_inertia, k, c, width, lateral_k=None, lateral_c=None) -> Baseplates:
    """Baseplates at the seats (sleeper, side) (n_b,), with the pad's roll stiffness and
    damping of a pad spread evenly over ``width`` [m]: k w^2 / 12, c w^2 / 12. Every
    other argument is (n_b,) or a scalar in the units of :class:`Baseplates`."""
    sleeper, side = np.asarray(sleeper, np.int64), np.asarray(side, np.int64)
    order = np.lexsort((side, sleeper))

    def each(v):
        return np.broadcast_to(np.asarray(0.0 if v is None else v, float), sleeper.shape)[order].copy()

    k_, c_, w2 = each(k), each(c), each(width) ** 2 / 12
    return Baseplates(sleeper[order], side[order], each(mass), each(roll_inertia), k_, c_, k_ * w2, c_ * w2,
                      each(lateral_k), each(lateral_c))


def on_rail_pads(seats: tuple[np.ndarray, np.ndarray], bp: Baseplates, bp_z: np.ndarray):
    """The points (DOF indices, coefficients) (2 n_s, m) under the rail pads: the
    sleepers' seat points ``seats``, replaced by the baseplate's z (``bp_z`` (n_b,))
    where there is one."""
    idx, coef = seats[0].copy(), seats[1].copy()
    idx[bp.seat] = -1
    coef[bp.seat] = 0.0
    idx[bp.seat, 0] = bp_z
    coef[bp.seat, 0] = 1.0
    return idx, coef


def pad_rows(bp: Baseplates, bp_z: np.ndarray, seats: tuple[np.ndarray, np.ndarray]):
    """Observation rows (n_b, m + 1) of the baseplate pads' compressions z_baseplate -
    z_seat: DOF indices and coefficients, from the baseplates' z DOFs ``bp_z`` (n_b,)
    and all seat points ``seats`` (2 n_s, m)."""
    seat_idx, seat_coef = seats[0][bp.seat], seats[1][bp.seat]
    return (np.column_stack([bp_z, seat_idx]).astype(np.int64),
            np.column_stack([np.ones(bp.size), -seat_coef]))


def series(k1, k2):
    """Two springs (or dampers of the same c/k) in series: k1 k2 / (k1 + k2)."""
    k1, k2 = np.asarray(k1, float), np.asarray(k2, float)
    return k1 * k2 / (k1 + k2)


def plate_frequency(rail_pad_k, bp: Baseplates) -> np.ndarray:
    """(n_b,) [Hz] the baseplate bouncing between its two pads with the rail and the seat
    held: sqrt((k_rail_pad + k_baseplate_pad) / m) / 2 pi; rail_pad_k (n_b,) [N/m]."""
    return np.sqrt((np.asarray(rail_pad_k, float) + bp.k) / bp.mass) / (2 * np.pi)
