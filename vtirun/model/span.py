"""Which sleeper ends a run loaded fully: the span its settlement and statistics may use.

A sleeper end's envelopes are only the loading of a passage if every wheelset came
from far enough before it and went far enough past it: ends near where the vehicle
started or stopped saw part of a passage, ends beyond the run none (their ballast
force is rounding noise, and ratios of it are meaningless). "Far enough" is the
influence length of a wheel load on the track, taken from the Winkler beam on the
softest support of the track (Hetényi, *Beams on Elastic Foundation*, 1946):
the deflection and the support force of a point load P at distance d are
P beta / (2 k) e^(-beta d) (cos beta d + sin beta d), which changes sign at
beta d = 3 pi / 4 and stays below 7% of its peak beyond; beta = (k / (4 E I))^(1/4)
with k the support stiffness per metre of rail.
"""

from __future__ import annotations

import numpy as np


def influence_length(e_i: float, support_k: float, spacing: float) -> float:
    """Distance [m] from a wheel load at which the Winkler beam's support force first
    vanishes, 3 pi / (4 beta): rail bending stiffness e_i [N m^2], one rail seat's
    support (pad and trackbed in series) support_k [N/m] every ``spacing`` [m]."""
    beta = (support_k / spacing / (4.0 * e_i)) ** 0.25
    return 3.0 * np.pi / (4.0 * beta)


def track_influence_length(e_i: np.ndarray, pad_k: np.ndarray, bed_k: np.ndarray, sleeper_x: np.ndarray) -> float:
    """:func:`influence_length` of a track on its typical (median) rail and rail seat:
    e_i (2, n_el) [N m^2]; pad_k, bed_k (n_s, 2) [N/m]; sleeper_x (n_s,) [m]. The
    median, not the extreme: one voided bearer or a crossing nose's section would
    otherwise set the margin of the whole track."""
    with np.errstate(divide="ignore"):
        seat = 1.0 / (1.0 / pad_k + 1.0 / bed_k)
    seat = seat[np.isfinite(seat) & (seat > 0)]
    if seat.size == 0:
        return 0.0
    spacing = float(np.median(np.diff(sleeper_x))) if sleeper_x.size > 1 else 1.0
    return influence_length(float(np.median(e_i)), float(np.median(seat)), spacing)


def loaded_span(wheel_start: np.ndarray, wheel_end: np.ndarray, lead_in: float, margin: float) -> np.ndarray:
    """(2,) [m]: from where every wheel has left its lead-in by ``margin`` to where the
    last wheel stops, less ``margin``; wheel_start, wheel_end (n_w,) [m]. For loads that
    do not travel (all starts equal their ends), the ends within ``margin`` of them.
    The span is empty (first > second) when the run is too short."""
    a, b = np.asarray(wheel_start, float), np.asarray(wheel_end, float)
    if np.allclose(a, b):
        return np.array([a.min() - margin, a.max() + margin])
    return np.array([a.max() + lead_in + margin, b.min() - margin])


def in_span(x: np.ndarray, span: np.ndarray) -> np.ndarray:
    """Boolean mask (same shape as x [m]) of the positions in the closed span (2,) [m]."""
    return (x >= span[0]) & (x <= span[1])
