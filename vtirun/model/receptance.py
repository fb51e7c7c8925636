"""Track receptance and the equivalent single-mass track seen by a wheel.

Receptance (Eq. 5.22-5.23): H(f) = N^T (K - w^2 M + i w C)^-1 N for a unit load
pattern N, here the Hermite load vector at x on the chosen rails (both rails
together is the symmetric loading of a wheelset).

The equivalent track (mass M_t, stiffness K_t, damping C_t) that Jenkins et al.
(1974) use for P2 is fitted to it as a single degree of freedom oscillator:
K_t = 1/|H(0)|; the peak of |H| at f_p with height |H_p| gives the damping ratio
from |H_p| K_t = 1 / (2 zeta sqrt(1 - zeta^2)), the natural frequency
f_n = f_p / sqrt(1 - 2 zeta^2), then M_t = K_t / (2 pi f_n)^2 and
C_t = 2 zeta sqrt(K_t M_t).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.optimize import brentq

from vtirun.linalg.banded import bandwidth
from vtirun.model.track import TrackModel


def load_vector(track: TrackModel, x: float, rails=(0, 1)) -> np.ndarray:
    """Hermite load vector (ndof,) of a unit force at x on each rail in ``rails``."""
    n = np.zeros(track.ndof)
    for r in rails:
        idx, w = track.contact_vector(r, x)
        keep = idx >= 0
        np.add.at(n, idx[keep], w[keep])
    return n


def _bands(a: sp.spmatrix, u: int) -> np.ndarray:
    """LAPACK general band storage (2u + 1, n) of a matrix of half-bandwidth u."""
    c = sp.coo_matrix(a)
    ab = np.zeros((2 * u + 1, a.shape[0]))
    np.add.at(ab, (u + c.row - c.col, c.col), c.data)
    return ab


def receptance(track: TrackModel, x: float, freqs: np.ndarray, rails=(0, 1),
               response: tuple[int, float] | None = None) -> np.ndarray:
    """Complex receptance [m/N] for unit forces at x on each rail in ``rails``, shape (n_f,).

    The displacement is read on ``response`` = (rail, x) (default: the first loaded
    rail at x): the same point gives the direct receptance, another the cross one.
    The matrices are banded in the model's along-track DOF order, so each
    frequency is one banded complex solve of (K - w^2 M + i w C) z = F, with the
    ordering (the symbolic part) fixed once.
    """
    n = load_vector(track, x, rails).astype(complex)
    r_rail, r_x = response if response is not None else (rails[0], x)
    pick = load_vector(track, r_x, (r_rail,))
    u = max(bandwidth(a, np.arange(track.ndof)) for a in (track.mass, track.damping, track.stiffness))
    bm, bc, bk = (_bands(a, u) for a in (track.mass, track.damping, track.stiffness))
    out = np.empty(len(freqs), complex)
    for i, f in enumerate(freqs):
        w = 2 * np.pi * f
        out[i] = pick @ scipy.linalg.solve_banded((u, u), bk - w * w * bm + 1j * w * bc, n,
                                                  overwrite_ab=True, check_finite=False)
    return out


@dataclass(frozen=True)
class EquivalentTrack:
    """Single-mass track: stiffness [N/m], mass [kg], damping [N*s/m], natural
    frequency [Hz], damping ratio [-] (per rail, as one wheel sees it)."""

    stiffness: float
    mass: float
    damping: float
    frequency: float
    damping_ratio: float


def equivalent_track(track: TrackModel, x: float, rails=(0, 1), f_max: float = 400.0,
                     n_freq: int = 400) -> EquivalentTrack:
    """Fit the single-mass track to the receptance at x (see the module docstring)."""
    freqs = np.linspace(0.0, f_max, n_freq + 1)
    h = np.abs(receptance(track, x, freqs, rails))
    kt = 1.0 / h[0]
    i = int(np.argmax(h))
    if i in (0, freqs.size - 1):
        raise ValueError("no receptance peak below f_max")
    # refine the peak with a parabola through the three samples around it
    y0, y1, y2 = h[i - 1], h[i], h[i + 1]
    curvature = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / curvature if curvature < 0 else 0.0
    fp = freqs[i] + shift * (freqs[1] - freqs[0])
    hp = y1 - 0.25 * (y0 - y2) * shift
    amp = hp * kt
    zeta = brentq(lambda z: 1.0 / (2 * z * np.sqrt(1 - z * z)) - amp, 1e-6, 1 / np.sqrt(2) - 1e-9)
    fn = fp / np.sqrt(1 - 2 * zeta**2)
    mt = kt / (2 * np.pi * fn) ** 2
    return EquivalentTrack(kt, mt, 2 * zeta * np.sqrt(kt * mt), fn, zeta)


@dataclass(frozen=True)
class Peak:
    """A receptance peak: frequency [Hz] and magnitude [m/N]."""

    frequency: float
    magnitude: float


def peaks(freqs: np.ndarray, magnitude: np.ndarray, n: int = 3) -> list[Peak]:
    """The first ``n`` local maxima of a magnitude curve, refined by a parabola through
    the three samples around each."""
    out = []
    for i in range(1, freqs.size - 1):
        if magnitude[i] > magnitude[i - 1] and magnitude[i] >= magnitude[i + 1]:
            y0, y1, y2 = magnitude[i - 1:i + 2]
            curvature = y0 - 2 * y1 + y2
            shift = 0.5 * (y0 - y2) / curvature if curvature < 0 else 0.0  # flat top: the sample
            out.append(Peak(float(freqs[i] + shift * (freqs[1] - freqs[0])), float(y1 - 0.25 * (y0 - y2) * shift)))
            if len(out) == n:
                break
    return out


def static_stiffness(track: TrackModel, rail: int, xs: np.ndarray) -> np.ndarray:
    """Static point stiffness [N/m] of one rail at positions xs (n,): 1 / (rail deflection
    under a unit force there), the other rail unloaded."""
    from vtirun.linalg import banded

    fac = banded.factorize(track.stiffness)
    out = np.empty(len(xs))
    for i, x in enumerate(xs):
        n = load_vector(track, float(x), (rail,))
        out[i] = 1.0 / (n @ fac.solve(n))
    return out
