"""Tables of the track alone: its receptance at a point with the peaks and the
characteristic modes (Table 5.2), and its static stiffness along the rails (Fig. 5.8)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vtirun.model import fixing, modes
from vtirun.model import receptance as rc
from vtirun.model.track import TrackModel
from vtirun.post.table import Table


@dataclass(frozen=True)
class Receptance:
    """A receptance curve and the track's modes: frequencies (n_f,) [Hz], receptance
    (n_f,) complex [m/N], the first track mode and the pinned-pinned mode as
    {name: (frequency [Hz], shape (ndof,))}, and the summary table."""

    freqs: np.ndarray
    h: np.ndarray
    modes: dict
    table: Table


def receptance(tr: TrackModel, at: float, rail: int, rail_name: str, cross: bool, freqs: np.ndarray) -> Receptance:
    """Direct (or, ``cross``, the other rail's) receptance of rail ``rail`` loaded at x =
    ``at`` [m]; the pinned-pinned frequency by Euler-Bernoulli and Timoshenko beams on
    the median sleeper spacing, as a check of the mesh's."""
    h = rc.receptance(tr, at, freqs, (rail,), response=(1 - rail if cross else rail, at))
    mag = np.abs(h)
    found = rc.peaks(freqs, mag)
    sec = tr.sections
    spacing = float(np.median(np.diff(tr.sleeper_x)))
    ei = sec.e[rail, 0] * sec.i_vertical[rail, 0]
    kga = sec.shear_factor[rail, 0] * sec.g[rail, 0] * sec.area[rail, 0]
    rho_i = sec.mass[rail, 0] / sec.area[rail, 0] * sec.i_vertical[rail, 0]
    f_eb = modes.pinned_pinned_euler(ei, sec.mass[rail, 0], spacing)
    f_t = modes.pinned_pinned_timoshenko(ei, kga, sec.mass[rail, 0], rho_i, spacing)
    f1, shape1 = modes.first_track_mode(tr)
    fpp, shape_pp = modes.pinned_pinned_mode(tr, 0.5 * (f_eb + f_t))
    kind = "cross" if cross else "direct"
    rows = [(f"magnitude at {freqs[0]:g} Hz", freqs[0], mag[0])]
    rows += [(f"peak {i + 1}", p.frequency, p.magnitude) for i, p in enumerate(found)]
    rows += [("first track mode", f1, np.nan), ("pinned-pinned mode", fpp, np.nan),
             ("pinned-pinned, Euler-Bernoulli", f_eb, np.nan), ("pinned-pinned, Timoshenko", f_t, np.nan)]
    rows += _baseplate_rows(tr, at, rail)
    table = Table(f"{kind.capitalize()} receptance, {rail_name} rail at x = {at:g} m",
                  {"what": np.array([r_[0] for r_ in rows], dtype=object),
                   "frequency": np.array([r_[1] for r_ in rows]), "magnitude": np.array([r_[2] for r_ in rows])},
                  {"frequency": "Hz", "magnitude": "1e-9 m/N"}, {"magnitude": 1e9})
    return Receptance(freqs, h, {"first_track": (f1, shape1), "pinned_pinned": (fpp, shape_pp)}, table)


def _baseplate_rows(tr: TrackModel, at: float, rail: int) -> list[tuple[str, float, float]]:
    """With baseplates on the loaded rail: the nearest one's bounce between its pads
    with the rail and the seat held, sqrt((k_rail_pad + k_baseplate_pad) / m) / 2 pi,
    near which the receptance has its baseplate antiresonance and resonance."""
    bp = tr.baseplates
    on = np.flatnonzero(bp.side == rail)
    if not on.size:
        return []
    b = on[np.argmin(np.abs(tr.sleeper_x[bp.sleeper[on]] - at))]
    f = fixing.plate_frequency(tr.pad_k.reshape(-1)[bp.seat[b]], bp)[b]
    return [(f"baseplate on its pads, sleeper {bp.sleeper[b]}", float(f), np.nan)]


def stiffness_table(tr: TrackModel, ref: float) -> Table:
    """Static stiffness of each rail [kN/mm] at every sleeper and mid-bay, and its ratio
    to the stiffness at x = ``ref`` [m]."""
    from vtirun.model.receptance import static_stiffness

    xs = np.sort(np.concatenate([tr.sleeper_x, 0.5 * (tr.sleeper_x[1:] + tr.sleeper_x[:-1])]))
    at_sleeper = set(tr.sleeper_x)
    cols = {"x": xs, "where": np.array(["sleeper" if x in at_sleeper else "mid-bay" for x in xs], dtype=object)}
    units, scale = {"x": "m"}, {}
    for r, name in ((0, "left"), (1, "right")):
        k = static_stiffness(tr, r, np.append(xs, ref))
        cols[f"{name} k"], units[f"{name} k"], scale[f"{name} k"] = k[:-1], "kN/mm", 1e-6
        cols[f"{name} k/k_ref"], units[f"{name} k/k_ref"] = k[:-1] / k[-1], "1"
    return Table(f"Static track stiffness, normalised at x = {ref:g} m", cols, units, scale)
