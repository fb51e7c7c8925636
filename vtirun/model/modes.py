"""Natural frequencies and modes of the track model, and the closed forms they are
checked against."""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from vtirun.model.track import TrackModel, Z


@dataclass(frozen=True)
class Modes:
    """Undamped modes: frequencies (n,) [Hz] and shapes (ndof, n), mass-normalised."""

    frequencies: np.ndarray
    shapes: np.ndarray


def modes_near(track: TrackModel, frequency: float, n: int = 12) -> Modes:
    """The ``n`` undamped modes closest to ``frequency`` [Hz] (shift-invert Lanczos)."""
    k, m = sp.csc_matrix(track.stiffness), sp.csc_matrix(track.mass)
    sigma = (2 * np.pi * frequency) ** 2
    w2, vec = spla.eigsh(k, k=n, M=m, sigma=sigma, which="LM")
    order = np.argsort(w2)
    return Modes(np.sqrt(np.maximum(w2[order], 0.0)) / (2 * np.pi), vec[:, order])


def first_track_mode(track: TrackModel) -> tuple[float, np.ndarray]:
    """Lowest mode of the track with both rails moving together (frequency [Hz], shape)."""
    md = modes_near(track, 0.0, n=6)
    z0, z1 = track.rail_dof[0, :, Z], track.rail_dof[1, :, Z]
    for f, v in zip(md.frequencies, md.shapes.T):
        a, b = v[z0[z0 >= 0]], v[z1[z1 >= 0]]
        if np.dot(a, b) > 0:  # in phase: the bounce of the track on its trackbed
            return float(f), v
    return float(md.frequencies[0]), md.shapes[:, 0]


def pinned_pinned_mode(track: TrackModel, estimate: float) -> tuple[float, np.ndarray]:
    """The mode near ``estimate`` [Hz] whose rail bending has its nodes at the sleepers:
    the smallest ratio of rail deflection at the sleepers to that between them."""
    md = modes_near(track, estimate, n=20)
    nodes = track.sleeper_node
    at = track.rail_dof[0, nodes[1:-1], Z]
    mid = track.rail_dof[0, (nodes[1:-1] + nodes[2:]) // 2, Z]  # the node half-way to the next sleeper
    keep = (at >= 0) & (mid >= 0)
    at, mid = at[keep], mid[keep]
    ratio = [np.linalg.norm(v[at]) / cast(float, max(np.linalg.norm(v[mid]), 1e-300)) for v in md.shapes.T]
    i = int(np.argmin(ratio))
    return float(md.frequencies[i]), md.shapes[:, i]


def pinned_pinned_euler(ei: float, mass_per_length: float, spacing: float) -> float:
    """Euler-Bernoulli pinned-pinned frequency [Hz] of a rail on supports ``spacing`` apart:
    the first mode of a simply supported span, (pi / 2) sqrt(EI / m) / s^2."""
    return np.pi / 2 * np.sqrt(ei / mass_per_length) / spacing**2


def pinned_pinned_timoshenko(ei: float, kga: float, rho_a: float, rho_i: float, spacing: float) -> float:
    """Timoshenko pinned-pinned frequency [Hz]: the lower root of
    EI k^4 - rhoA w^2 - (rhoI + rhoA EI/kGA) k^2 w^2 + (rhoA rhoI / kGA) w^4 = 0 at the
    wavenumber k = pi / s; rho_a [kg/m], rho_i = rho I [kg m]. Shear and rotary
    inertia put it below the Euler-Bernoulli value."""
    k = np.pi / spacing
    a = rho_a * rho_i / kga
    b = -(rho_a + (rho_i + rho_a * ei / kga) * k**2)
    c = ei * k**4
    w2 = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
    return float(np.sqrt(w2) / (2 * np.pi))


def two_mass_track(rail_mass: float, pad_k: float, sleeper_mass: float, bed_k: float) -> tuple[float, float]:
    """Frequencies [Hz] of rail mass on pad on sleeper mass on trackbed (per rail seat)."""
    m = np.diag([rail_mass, sleeper_mass])
    k = np.array([[pad_k, -pad_k], [-pad_k, pad_k + bed_k]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)
    return cast(tuple[float, float], tuple(float(np.sqrt(w) / (2 * np.pi)) for w in w2))  # two eigenvalues
