"""Bearer studies: the 2-D bearer on its trackbed under given rail-seat loads (the
``vtirun bearer`` study files, Table 6.2 cases) and the comparison of the fully flexible,
semi-flexible and rigid bearer models of Table 6.6 (thesis §6.2-6.5)."""

from __future__ import annotations

import numpy as np

from vtirun.config.bearer_schema import BearerStudy
from vtirun.errors import NumericalFailure, Problem, ScenarioError
from vtirun.model.bearer import (
    PATTERNS,
    Bearer,
    NodeSpring,
    adjacent_stiffness,
    mesh,
    modes,
    pattern_modulus,
    region_springs,
    rigid_static,
    segment_nodes,
    static,
    static_at,
    support_springs,
)
from vtirun.post.table import Table


class BearerCaseFailed(NumericalFailure):
    """A bearer case whose static solution failed (e.g. every spring lifted off)."""


def study_tables(st_: BearerStudy, file: str | None = None) -> list[Table]:
    """The study's cases (displacements at the ends, seats and centre [mm], bending
    moments [kN m], the largest bottom-fibre stress [MPa], lifted nodes) and the
    bearer's first four free-free bending frequencies [Hz]."""
    b = Bearer(**st_.bearer.model_dump())
    m = mesh(b, st_.elements)
    seats = st_.seats
    rows = []
    for i, c in enumerate(st_.cases):
        if isinstance(c.support, str) and c.support not in PATTERNS:
            raise ScenarioError([Problem(file, ("cases", i, "support"), None,
                                         f"unknown support pattern {c.support!r} (known: {', '.join(PATTERNS)})")])
        modulus = (pattern_modulus(st_.modulus, c.support, (seats[0], seats[-1]), st_.seat_width)
                   if len(seats) == 2 else st_.modulus)
        k = support_springs(m.y, modulus, b.length)
        try:
            res = static(b, k, list(zip(seats, c.loads)), st_.elements, st_.tensionless)
        except (RuntimeError, np.linalg.LinAlgError) as exc:
            raise BearerCaseFailed(f"{file}: case {c.name!r}: {exc}") from None
        deflection = np.interp([0.0, *seats, b.length / 2, b.length], res.y, res.deflection)
        stress = np.abs(res.moment).max() * b.height / 2 / b.i
        rows.append((c.name, str(c.support), *deflection, float(res.moment.max()), float(res.moment.min()), stress,
                     int(res.lifted.sum())))
    seat_cols = [f"seat {i + 1}" for i in range(len(seats))]
    names = ["case", "support", "left end", *seat_cols, "centre", "right end", "max moment", "min moment",
             "max stress", "lifted nodes"]
    cols = {n: np.array([r[j] for r in rows], dtype=object if j < 2 else float) for j, n in enumerate(names)}
    disp = ["left end", *seat_cols, "centre", "right end"]
    units = {**{d: "mm" for d in disp}, "max moment": "kN m", "min moment": "kN m", "max stress": "MPa"}
    scale = {**{d: 1e3 for d in disp}, "max moment": 1e-3, "min moment": 1e-3, "max stress": 1e-6}
    f = modes(b, 4, st_.elements)
    modes_t = Table(f"Free-free bending frequencies of the {b.length:g} m bearer",
                    {"mode": np.arange(1, f.size + 1), "frequency": f}, {"frequency": "Hz"}, {})
    return [Table(f"{st_.name}: displacement (down) and bending moment (sagging +)", cols, units, scale), modes_t]


#: Table 6.6 as printed [m]: under the cess load, under the 6ft load, at the 6ft end of
#: the through-route part; passenger loads (29 kN per seat), "variable 2" trackbed.
TABLE_6_6_THESIS = {
    "fully flexible": (0.45e-3, 0.42e-3, 0.22e-3),
    "semi-flexible none": (0.47e-3, 0.51e-3, 0.25e-3),
    "semi-flexible V": (0.47e-3, 0.51e-3, 0.25e-3),
    "semi-flexible R": (0.45e-3, 0.48e-3, 0.37e-3),
    "semi-flexible V+R": (0.43e-3, 0.39e-3, 0.21e-3),
    "rigid none": (0.42e-3, 0.42e-3, 0.42e-3),
    "rigid V": (0.42e-3, 0.41e-3, 0.41e-3),
    "rigid R": (0.44e-3, 0.41e-3, 0.39e-3),
    "rigid V+R": (0.43e-3, 0.41e-3, 0.38e-3),
}
#: Table 6.6's printed differences w.r.t. the fully flexible model [%]; they come from
#: unrounded values, so they are not always those of the rounded millimetres above.
TABLE_6_6_THESIS_PERCENT = {
    "semi-flexible none": (5, 22, 16), "semi-flexible V": (5, 22, 16), "semi-flexible R": (1, 14, 70),
    "semi-flexible V+R": (-3, -6, -5), "rigid none": (-5, 0, 93), "rigid V": (-5, -1, 87),
    "rigid R": (-1, -2, 78), "rigid V+R": (-3, -3, 76),
}
#: the additional adjacent-track springs of each Table 6.6 variant: (vertical, roll)
ADDITIONS = {"none": (False, False), "V": (True, False), "R": (False, True), "V+R": (True, True)}

#: Table 6.6 geometry [m]: the through-route part from the cess end (y = 0) to the joint,
#: its rail seats (Fig. 6.7), the adjacent part beyond the joint, rail spacing, seat-region width
THROUGH, ADJACENT, SEATS_6_6, GAUGE, SEAT_REGION = 2.75, 3.24, (0.625, 2.125), 1.5, 0.3


def table_6_6(modulus: float = 50e6, load: float = 29e3, roll: str = "k d^2", semi_scaled: bool = True,
              element: float = 0.02) -> dict[str, np.ndarray]:
    """Table 6.6: the fully flexible, semi-flexible and rigid bearer under the passenger
    loads on a "variable 2" trackbed (thesis §6.2.3). modulus [N/m^2] (Table 6.1: 50
    kN/mm/m), load [N] per rail seat (Pa = Pb), ``roll``: the reading of the roll
    stiffness (see :func:`adjacent_stiffness`), ``semi_scaled``: the semi-flexible
    springs on the scaled pattern (below; False: vtirun's multipliers as they are),
    element [m]: the flexible model's element length (the result is converged to
    1e-4 mm at 0.05 m).

    Returns {name: (3,) [m, down]}: the deflection under the cess load (y = 0.625 m),
    under the 6ft load (y = 2.125 m) and at the 6ft end of the through-route part
    (y = 2.75 m, the joint), for "fully flexible" and "semi-flexible X" / "rigid X"
    with X in :data:`ADDITIONS` (none, V, R, V+R).

    Assumptions (the thesis gives Table 6.1, Fig. 6.7 and the words of §6.2.3 and
    §6.5; the rest is ours):

    - Bearer: the Table 6.1 concrete section (:data:`CONCRETE`), Timoshenko beam,
      the connection neglected (Table 6.1), so the 5.99 m bearer is one continuous
      beam: the through-route part 2.75 m from the cess end to the joint, the
      adjacent part 3.24 m beyond it.
    - Adjacent track: the through route mirrored, rail spacing 1.5 m and a 0.625 m
      overhang at the far (its cess) end, so its seats are at 3.865 and 5.365 m and
      its 6ft side reaches 1.115 m from the joint to its 6ft seat. Centring the
      adjacent track in its part (seats 3.62 and 5.12 m) instead moves the flexible
      results by < 0.01 mm.
    - "variable 2" on each track: the five regions of Fig. 6.8 with vtirun's
      multipliers (:data:`PATTERNS`, 0.5/1.5/0.5/1.5/0.5), 0.3 m seat regions centred
      on the seats; the adjacent track's pattern is mirrored, so the two 6ft outer
      regions meet at the joint. The multipliers are scaled so that each track
      part's mean modulus is the Table 6.1 modulus (the pattern redistributes the
      bed, it does not remove 28 % of it): the through part's ends then carry
      exactly the rigid model's K_end each, one trackbed for all three models as in
      :func:`track_bearer`. The thesis supports the scaling: its rigid bearer's
      0.42 mm is 29 kN / (50 kN/mm/m x 2.75 m / 2), its fully flexible one is within
      5 % of that, and §6.2.1 finds "variable 2" similar to the constant bed.
      Unscaled (as the ``vtirun bearer`` Table 6.2 study uses them) the fully
      flexible bearer gives 0.62 / 0.53 / 0.32 mm.
    - The flexible bed is linear: the bearer's own weight (1.19 kN/m) presses it
      by 0.022 mm or more, more than the 0.017 mm that the adjacent part rises
      (around y = 4.6 m) under the loads, so no spring goes slack and the response
      to the loads superposes on the dead-weight state.
    - Rigid bearer (the through-route part): K_end = modulus x 2.75 m / 2 = 68.75
      MN/m per end, at the centre +- L / sqrt(12) (vtirun's rigid sleeper: the
      vertical and the roll stiffness of a uniformly supported rigid body).
    - Semi-flexible bearer (§6.5, Fig. 6.20): four elements, nodes at the ends, the
      seats and the centre (0, 0.625, 1.375, 2.125, 2.75 m), five springs K_end /
      2.5 x the pattern multipliers, the multipliers scaled to a mean of 1 as for
      the flexible bearer (x 5 / 4.5: 15.28 / 45.83 / 15.28 / 45.83 / 15.28 MN/m):
      "divided by 2.5" keeps the bed, 2 K_end, only for multipliers that sum to 5,
      and vtirun's sum to 4.5. Each end then carries K_end, as in
      :func:`track_bearer`. Unscaled (``semi_scaled=False``, 13.75 / 41.25 / 13.75
      MN/m, 0.9 x 2 K_end) the semi-flexible bearer sinks 6-14 % more.
    - Adjacent-track springs (Fig. 6.13), at the 6ft end node of the semi-flexible
      bearer (on its deflection and its cross-section rotation) and at y = 2.75 m of
      the rigid one: the adjacent track's two supports have the considered track's
      K_end (footnote 5) and sit where the rigid model puts them, at its centre +-
      3.24 m / sqrt(12), 0.685 and 2.555 m from the joint. Vertical = 2 K_end =
      137.5 MN/m; roll = K_end (0.685^2 + 2.555^2) = 481 MN m/rad ("k d^2"; the "k d"
      reading gives 223). The two act uncoupled, as the thesis adds them; a rigid
      adjacent part would also couple them (sum K_end d = 223 MN).
    """
    mult = np.asarray(PATTERNS["variable 2"], float)
    b_full, b_through = Bearer(length=THROUGH + ADJACENT), Bearer(length=THROUGH)
    adjacent_seats = (THROUGH + ADJACENT - SEATS_6_6[0] - GAUGE, THROUGH + ADJACENT - SEATS_6_6[0])
    loads = [(SEATS_6_6[0], load), (SEATS_6_6[1], load)]
    at = np.array([SEATS_6_6[0], SEATS_6_6[1], THROUGH])

    def pattern_edges(seats):
        a, c = seats
        return [a - SEAT_REGION / 2, a + SEAT_REGION / 2, c - SEAT_REGION / 2, c + SEAT_REGION / 2]

    def scaled(start, end, edges, m):  # multipliers scaled to a mean of 1 over [start, end]
        return m * (end - start) / (np.diff([start, *edges, end]) @ m)

    e1, e2 = pattern_edges(SEATS_6_6), pattern_edges(adjacent_seats)
    edges = np.array([*e1, THROUGH, *e2])
    bed = modulus * np.concatenate([scaled(0.0, THROUGH, e1, mult),
                                    scaled(THROUGH, THROUGH + ADJACENT, e2, mult[::-1])])
    keys = np.unique(np.concatenate([[0.0, b_full.length], edges, SEATS_6_6, adjacent_seats]))
    y = segment_nodes(keys, int(round(b_full.length / element)))
    full = static_at(b_full, y, region_springs(y, edges, bed), loads)
    out = {"fully flexible": np.interp(at, full.y, full.deflection)}

    k_end = modulus * THROUGH / 2
    offset = ADJACENT / np.sqrt(12)
    vertical, roll_k = adjacent_stiffness([k_end, k_end], [ADJACENT / 2 - offset, ADJACENT / 2 + offset], roll)
    semi_y = np.array([0.0, SEATS_6_6[0], THROUGH / 2, SEATS_6_6[1], THROUGH])
    semi_k = k_end / 2.5 * mult * (mult.size / mult.sum() if semi_scaled else 1.0)
    rigid_y = THROUGH / 2 + np.array([-1.0, 1.0]) * THROUGH / np.sqrt(12)
    extras = {name: [NodeSpring(THROUGH, vertical if v else 0.0, roll_k if r else 0.0)]
              for name, (v, r) in ADDITIONS.items()}
    for name, extra in extras.items():
        semi = static_at(b_through, semi_y, semi_k, loads, extra)
        out[f"semi-flexible {name}"] = np.interp(at, semi.y, semi.deflection)
    for name, extra in extras.items():
        out[f"rigid {name}"] = rigid_static(rigid_y, [k_end, k_end], loads, extra).deflection(at)
    return out
