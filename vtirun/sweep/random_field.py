"""A spatially correlated lognormal random field of trackbed stiffness along a panel.

The stiffness of sleeper end (s, side) is ``K = mean * exp(sigma * Y - sigma**2 / 2)``
with ``sigma**2 = ln(1 + cov**2)``, so that K is lognormal with the given mean and
coefficient of variation ``cov`` at every end. Y is a standard Gaussian field with
the separable correlation

    corr(Y[s, a], Y[t, b]) = rho(|x_s - x_t|) * (1 if a == b else r)

where r is the cess-6ft ``side_correlation`` and rho the correlation of the
log-stiffness along the track, either ``exponential``: rho(d) = exp(-d / L), or
``gaussian``: rho(d) = exp(-(d / L)**2), L the ``correlation_length`` [m]. The
correlation length is that of the Gaussian field Y = ln K (up to a constant); the
correlation of K itself is (exp(sigma**2 rho) - 1) / (exp(sigma**2) - 1), a little
shorter-ranged.

Y is drawn as L_c z with L_c the Cholesky factor (scipy.linalg.cholesky) of the
correlation matrix over the sleeper ends and z standard normal. Sample k is drawn
from its own stream, numpy's SeedSequence(seed, spawn_key=(k,)): the same (seed, k)
gives the same field whatever the number of samples, on any machine.

Pure numerics: plain arrays and numbers; x in m, stiffness in N/m (any unit works,
the factors are dimensionless).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

CORRELATIONS = ("exponential", "gaussian")

#: added to the diagonal of the correlation matrix: a Gaussian correlation (or r = 1) makes it
#: singular to rounding, and the factor must exist; 1e-10 changes the variance by 1e-10
NUGGET = 1e-10


def lognormal_sigma(cov: float) -> float:
    """Standard deviation of ln K for a lognormal K of coefficient of variation ``cov``."""
    return float(np.sqrt(np.log1p(cov**2)))


def correlation_along(x: np.ndarray, length: float, kind: str = "exponential") -> np.ndarray:
    """rho(|x_i - x_j|) (n, n) of positions x (n,) [m] for correlation length ``length`` [m]."""
    if kind not in CORRELATIONS:
        raise ValueError(f"correlation {kind!r}: give one of {', '.join(CORRELATIONS)}")
    if not length > 0:
        raise ValueError(f"correlation length {length!r} m: must be positive")
    d = np.abs(np.subtract.outer(np.asarray(x, float), np.asarray(x, float))) / length
    return np.exp(-d) if kind == "exponential" else np.exp(-d**2)


def field_factor(x: np.ndarray, cov: float, length: float, kind: str, side_correlation: float,
                 seed: int, samples: int | range) -> np.ndarray:
    """Mean-one lognormal stiffness factors (n_samples, n_s, 2) [-] at sleeper positions x
    (n_s,) [m], columns [cess, 6ft]; ``samples``: how many (0..n-1) or which indices.
    Multiply by the mean stiffness (a number, or the base value per end) for K."""
    if not cov > 0:
        raise ValueError(f"coefficient of variation {cov!r}: must be positive")
    if not -1 <= side_correlation <= 1:
        raise ValueError(f"side correlation {side_correlation!r}: must be within -1 and 1")
    rho = correlation_along(x, length, kind)
    sides = np.array([[1.0, side_correlation], [side_correlation, 1.0]])
    corr = np.kron(rho, sides)  # ends ordered [s0 cess, s0 6ft, s1 cess, ...]
    factor = scipy.linalg.cholesky(corr + NUGGET * np.eye(corr.shape[0]), lower=True)
    which = range(samples) if isinstance(samples, int) else samples
    z = np.array([np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(k,))).standard_normal(corr.shape[0])
                  for k in which]).reshape(len(which), corr.shape[0])
    sigma = lognormal_sigma(cov)
    y = z @ factor.T
    return np.exp(sigma * y - 0.5 * sigma**2).reshape(len(which), -1, 2)
