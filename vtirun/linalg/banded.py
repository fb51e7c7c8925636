"""Banded Cholesky factorisation of a sparse SPD matrix, and compiled solves with it.

The Newmark effective stiffness of a track is banded once its DOFs are ordered
along the track; reverse Cuthill-McKee finds that ordering for any topology
(bearers, lateral DOFs). Measured on the 2-core machine (../shared/PERFORMANCE.md),
a banded Cholesky solve is ~3x faster than a SuperLU solve of the same matrix, and
the solve dominates the step, so this is the storage the time loop uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from vtirun.errors import NumericalFailure


@dataclass(frozen=True)
class BandedCholesky:
    """Upper Cholesky factor U (A = U^T U) of a permuted SPD matrix.

    ``perm`` maps new to old numbering (A_perm = A[perm][:, perm]), ``iperm`` old
    to new. ``ut[j, k]`` holds U[j - u + k, j] (column j of the band, top to
    diagonal) and ``urow[i, m]`` holds U[i, i + m] (row i, diagonal first), both
    shape (n, u + 1), so that the forward and the backward sweep each read
    memory contiguously; ``inv_diag`` = 1/U[j, j], shape (n,).
    """

    perm: np.ndarray
    iperm: np.ndarray
    bandwidth: int
    ut: np.ndarray
    urow: np.ndarray
    inv_diag: np.ndarray

    @property
    def n(self) -> int:
        return self.perm.size

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Solve A x = b in the original numbering; b shape (n,)."""
        x = np.empty(self.n)
        band_solve(self.ut, self.urow, self.inv_diag, self.bandwidth, b[self.perm], x)
        out = np.empty(self.n)
        out[self.perm] = x
        return out


def bandwidth(a: sp.spmatrix, perm: np.ndarray) -> int:
    """Half-bandwidth of a[perm][:, perm]."""
    c = sp.coo_matrix(a)
    iperm = np.empty_like(perm)
    iperm[perm] = np.arange(perm.size)
    return int(np.max(np.abs(iperm[c.row] - iperm[c.col]))) if c.nnz else 0


def bandwidth_order(a: sp.spmatrix) -> np.ndarray:
    """Permutation (new -> old) with the smaller bandwidth: the given numbering or
    reverse Cuthill-McKee (the model numbers DOFs along the track, which is
    usually already narrower than what RCM finds)."""
    natural = np.arange(a.shape[0], dtype=np.int64)
    rcm = reverse_cuthill_mckee(sp.csr_matrix(a), symmetric_mode=True).astype(np.int64)
    return rcm if bandwidth(a, rcm) < bandwidth(a, natural) else natural


class NotPositiveDefinite(NumericalFailure, np.linalg.LinAlgError):
    """The matrix to factorise is singular or indefinite (a floating part of the model)."""


def factorize(a: sp.spmatrix, perm: np.ndarray | None = None) -> BandedCholesky:
    """Factorise the SPD sparse matrix ``a`` (n x n) after a bandwidth-reducing order.

    Raises NotPositiveDefinite (a numpy.linalg.LinAlgError) if ``a`` is not positive
    definite or not finite.
    """
    a = sp.csr_matrix(a)
    if perm is None:
        perm = bandwidth_order(a)
    iperm = np.empty_like(perm)
    iperm[perm] = np.arange(perm.size)
    ap = sp.triu(a[perm][:, perm]).tocoo()
    u = int(np.max(ap.col - ap.row)) if ap.nnz else 0
    ab = np.zeros((u + 1, a.shape[0]))
    ab[u + ap.row - ap.col, ap.col] = ap.data
    try:
        cb = scipy.linalg.cholesky_banded(ab, lower=False, check_finite=True)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NotPositiveDefinite(
            f"the system matrix cannot be factorised ({exc}): a pad, trackbed or suspension stiffness that is "
            "zero, tiny or negative lets part of the model float, or a value overflows") from None
    ut = np.ascontiguousarray(cb.T)
    n = ut.shape[0]
    urow = np.zeros_like(ut)
    for m in range(u + 1):  # U[i, i + m] = cb[u - m, i + m]
        urow[: n - m, m] = cb[u - m, m:]
    return BandedCholesky(perm, iperm, u, ut, urow, 1.0 / ut[:, u])


@numba.njit(cache=True, fastmath=True)
def band_solve(ut, urow, inv_diag, u, b, x):
    """Solve U^T U x = b into ``x`` (permuted numbering); no allocation.

    Each row's dot product sums the older terms first and the newest unknown
    last, so that only one multiply-add per row waits for the previous row.
    """
    n = b.size
    for j in range(n):  # U^T y = b
        s = b[j]
        if j >= u:
            acc = 0.0
            for k in range(u - 1):
                acc += ut[j, k] * x[j - u + k]
            s = s - acc - ut[j, u - 1] * x[j - 1]
        else:
            for k in range(u - j, u):
                s -= ut[j, k] * x[j - u + k]
        x[j] = s * inv_diag[j]
    for i in range(n - 1, -1, -1):  # U x = y
        s = x[i]
        if i + u < n:
            acc = 0.0
            for m in range(2, u + 1):
                acc += urow[i, m] * x[i + m]
            s = s - acc - urow[i, 1] * x[i + 1]
        else:
            for m in range(1, n - i):
                s -= urow[i, m] * x[i + m]
        x[i] = s * inv_diag[i]
