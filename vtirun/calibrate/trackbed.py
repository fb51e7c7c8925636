"""Trackbed stiffness calibration against measured sleeper-end displacements (thesis §6.3).

The model enters as a callable ``simulate(k) -> d``: trackbed stiffness per sleeper
end k (2 n_s,) [N/m] to the peak displacement per sleeper end d (2 n_s,) [m]. The
stiffness of the measured ends is the unknown; the others follow by linear
interpolation along the track of the ratio to their starting stiffness, per side.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import least_squares


def series(*stiffness: float) -> float:
    """Springs in series [N/m]."""
    return 1.0 / sum(1.0 / k for k in stiffness)


def initial_estimate(dz: np.ndarray, dz_ref: float, k_ref: float) -> np.ndarray:
    """§6.3.2: stiffness from displacement ratios to a reference sleeper whose stiffness
    k_ref is known. The change of stiffness is minus the change of displacement,
    K = k_ref (1 - (dz/dz_ref - 1)); dz (n,) any unit, k_ref [N/m]."""
    return k_ref * (2.0 - np.asarray(dz, float) / dz_ref)


@dataclass
class Iteration:
    """One evaluation: stiffness per end (2 n_s,) [N/m], relative displacement
    differences at the measured ends (n_m,), their mean absolute value, accepted?"""

    stiffness: np.ndarray
    difference: np.ndarray
    objective: float
    accepted: bool = True


@dataclass
class Calibration:
    stiffness: np.ndarray
    simulated: np.ndarray
    history: list[Iteration] = field(default_factory=list)

    @property
    def objective(self) -> float:
        return min(it.objective for it in self.history if it.accepted)


class Spread:
    """Spreads the stiffness of the measured ends to all ends: the ratio to the
    starting stiffness is interpolated linearly along x between the measured ends of
    each side; beyond the first and last of them the starting stiffness stays (there
    is nothing to say it is wrong)."""

    def __init__(self, k0: np.ndarray, x: np.ndarray, measured: np.ndarray):
        self.k0, self.x, self.measured = np.asarray(k0, float), np.asarray(x, float), np.asarray(measured)
        self.side = np.arange(self.k0.size) % 2

    def __call__(self, k_measured: np.ndarray) -> np.ndarray:
        ratio = np.ones_like(self.k0)
        r_m = np.asarray(k_measured, float) / self.k0[self.measured]
        for s in (0, 1):
            on = self.side[self.measured] == s
            if not np.any(on):
                continue
            xm, rm = self.x[self.measured][on], r_m[on]
            order = np.argsort(xm)
            everywhere = self.side == s
            ratio[everywhere] = np.interp(self.x[everywhere], xm[order], rm[order], left=1.0, right=1.0)
        out = self.k0 * ratio
        out[self.measured] = k_measured
        return out


def thesis_method(simulate: Callable[[np.ndarray], np.ndarray], measured_idx: np.ndarray, measured: np.ndarray,
                  k0: np.ndarray, x: np.ndarray, threshold: float = 0.07, max_iterations: int = 20,
                  progress: Callable[[Iteration], None] | None = None) -> Calibration:
    """§6.3.1: simulate, apply each measured end's percentage displacement difference to
    its stiffness (linear force-displacement), spread, keep an update only when the
    mean absolute difference improves (else retry with half the step), stop below
    ``threshold`` or after ``max_iterations`` simulations."""
    spread = Spread(k0, x, measured_idx)
    k = spread(np.asarray(k0, float)[measured_idx])
    best: Iteration | None = None
    history: list[Iteration] = []
    step = 1.0
    for _ in range(max_iterations):
        d = simulate(k)[measured_idx]
        diff = (d - measured) / measured
        it = Iteration(k.copy(), diff, float(np.mean(np.abs(diff))))
        it.accepted = best is None or it.objective < best.objective
        history.append(it)
        if progress:
            progress(it)
        if it.accepted:
            best, step = it, 1.0
        else:
            step *= 0.5
        assert best is not None  # the first iteration is always accepted
        if best.objective < threshold or step < 0.1:
            break
        # a displacement too large by p% means a stiffness too small by p% (linear spring)
        # (a floor keeps the stiffness positive if a simulated displacement is far off)
        k = spread(best.stiffness[measured_idx] * np.maximum(1.0 + step * best.difference, 0.1))
    assert best is not None  # max_iterations >= 1
    return Calibration(best.stiffness, simulate(best.stiffness), history)


def least_squares_method(simulate: Callable[[np.ndarray], np.ndarray], measured_idx: np.ndarray,
                         measured: np.ndarray, k0: np.ndarray, x: np.ndarray,
                         bounds: tuple[float, float] = (1e6, 1e9), smoothness: float = 0.0,
                         max_evaluations: int = 200, reach: float = 3.0,
                         progress: Callable[[Iteration], None] | None = None) -> Calibration:
    """Least-squares fit (scipy.optimize.least_squares) of log-stiffness at the measured
    ends to the relative displacement differences, within ``bounds`` [N/m], with an
    optional penalty ``smoothness`` on the second difference of log-stiffness along
    each side.

    A sleeper end's stiffness only moves the displacements within a few bays
    (``reach`` [m]), so the finite-difference Jacobian is declared sparse: scipy
    then perturbs groups of far-apart ends together, a few simulations per Jacobian
    instead of one per end."""
    spread = Spread(k0, x, measured_idx)
    side = (np.asarray(measured_idx) % 2)
    order = [np.flatnonzero(side == s)[np.argsort(np.asarray(x)[measured_idx][side == s])] for s in (0, 1)]
    history: list[Iteration] = []

    def residuals(logk):
        k = spread(np.exp(logk))
        diff = (simulate(k)[measured_idx] - measured) / measured
        it = Iteration(k, diff, float(np.mean(np.abs(diff))))
        history.append(it)
        if progress:
            progress(it)
        pen = [np.sqrt(smoothness) * np.diff(logk[o], 2) for o in order if o.size > 2] if smoothness > 0 else []
        return np.concatenate([diff, *pen])

    start = np.log(np.clip(np.asarray(k0, float)[measured_idx], *bounds))
    xm = np.asarray(x)[measured_idx]
    # a parameter moves its own end and, through the spread, every end up to the
    # neighbouring measured ends of its side: its reach starts there
    lo, hi = xm.copy(), xm.copy()
    for o in order:
        xs = xm[o]
        lo[o] = np.concatenate([xs[:1], xs[:-1]])
        hi[o] = np.concatenate([xs[1:], xs[-1:]])
    rows = [(xm[:, None] >= lo[None, :] - reach) & (xm[:, None] <= hi[None, :] + reach)]
    for o in order:
        if smoothness > 0 and o.size > 2:
            for i in range(o.size - 2):
                r = np.zeros(xm.size, bool)
                r[o[i:i + 3]] = True
                rows.append(r[None, :])
    sparsity = np.vstack(rows).astype(int)
    sol = least_squares(residuals, start, bounds=np.log(bounds), diff_step=1e-4, x_scale=1.0,
                        max_nfev=max_evaluations, xtol=1e-6, ftol=1e-8, jac_sparsity=sparsity)
    k = spread(np.exp(sol.x))
    for it in history:
        it.accepted = False
    d = simulate(k)
    final = Iteration(k, (d[measured_idx] - measured) / measured, 0.0)
    final.objective = float(np.mean(np.abs(final.difference)))
    history.append(final)
    return Calibration(k, d, history)
