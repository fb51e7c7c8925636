"""Settlement-law coefficients from observed settlement rates (thesis §8.1-8.2, Eq. 8.1).

The regressors are a run's per-sleeper-end VTI outputs; the law predicts each end's
settlement over a period of ``passes`` axle passes; the coefficients named in
``fit`` are adjusted (scipy.optimize.least_squares, within the signs the law
declares) to the observed settlement over that period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from scipy import stats
from scipy.optimize import least_squares

from vtirun.settlement.laws import LawInfo
from vtirun.settlement.rates import LawUse, settlement_after

_BOUNDS = {"positive": (1e-300, np.inf), "negative": (-np.inf, -1e-300), "nonnegative": (0.0, np.inf),
           "any": (-np.inf, np.inf)}


@dataclass(frozen=True)
class Fit:
    """Fitted coefficients with 95% confidence half-widths, the fit quality (R2 of the
    settlements, RMSE [m]) and the residuals per observed end (n,) [m]."""

    coefficients: dict[str, float]
    half_width: dict[str, float]
    r2: float
    rmse: float
    predicted: np.ndarray
    residuals: np.ndarray


#: coefficients of the library's laws that describe the site or the vehicle, not the
#: ballast's behaviour: never fitted unless named
SITE_COEFFICIENTS = frozenset({"contact_area", "ballast_depth", "sleeper_spacing", "rail_bending_stiffness", "b",
                               "exponents"})


def fittable(info: LawInfo) -> list[str]:
    """The numeric coefficients of a law that a fit adjusts by default."""
    return [c for c, v in info.defaults.items() if isinstance(v, (int, float)) and c not in SITE_COEFFICIENTS]


def fit_law(info: LawInfo, label: str, ends: Mapping[str, np.ndarray], axle_load: float, passes: float,
            observed: np.ndarray, fit: list[str], fixed: Mapping[str, float] | None = None) -> Fit:
    """Fit ``fit`` coefficients of ``info`` to ``observed`` settlements (n,) [m] of the
    ends whose outputs are ``ends`` (arrays (n,)); others at their defaults or ``fixed``.

    Raises ValueError for observations that are all zero, fewer observations than
    coefficients, or a coefficient the law does not have.
    """
    observed = np.asarray(observed, float)
    if not np.any(observed != 0):
        raise ValueError("the observed settlements are all zero: nothing to fit")
    if observed.size <= len(fit):
        raise ValueError(f"{observed.size} observations cannot fit {len(fit)} coefficients: "
                         "give more observations than coefficients")
    base = info.coefficients(dict(fixed or {}))
    unknown = [c for c in fit if c not in info.coefficient_names]
    if unknown:
        raise ValueError(f"law {label!r} has no coefficient {unknown[0]!r} "
                         f"(its coefficients: {', '.join(info.coefficient_names)})")
    p0 = np.array([float(base[c]) for c in fit])
    lo, hi = zip(*(_BOUNDS[info.signs.get(c, "any")] for c in fit))
    scale = float(np.mean(np.abs(observed)))

    def predict(p):
        coeffs = {**base, **dict(zip(fit, p))}
        return settlement_after(LawUse(info, label, coeffs), ends, axle_load, passes)

    def residuals(p):
        return (predict(p) - observed) / scale

    sol = least_squares(residuals, p0, bounds=(lo, hi), x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    pred = predict(sol.x)
    res = observed - pred
    dof = observed.size - len(fit)
    s2 = float(np.sum(sol.fun**2)) / dof
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2
        half = stats.t.ppf(0.975, dof) * np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        half = np.full(len(fit), np.inf)
    ss_tot = float(np.sum((observed - observed.mean()) ** 2))
    return Fit(dict(zip(fit, map(float, sol.x))), dict(zip(fit, map(float, half))),
               1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else np.nan,
               float(np.sqrt(np.mean(res**2))), pred, res)


def rates_from_recordings(x_early: np.ndarray, early: np.ndarray, x_late: np.ndarray, late: np.ndarray,
                          days: float, sleeper_x: np.ndarray, positive_up: bool = True) -> np.ndarray:
    """Settlement per 100 days at the sleepers (n_s,) [same unit as the recordings] from
    two top-level recordings of one rail, ``days`` apart (§6.1.3): each is
    interpolated linearly at the sleepers; a level that falls is a settlement."""
    if days <= 0:
        raise ValueError("the second recording must be later than the first")
    a = np.interp(sleeper_x, x_early, early, left=np.nan, right=np.nan)
    b = np.interp(sleeper_x, x_late, late, left=np.nan, right=np.nan)
    drop = (a - b) if positive_up else (b - a)
    return drop / days * 100.0
