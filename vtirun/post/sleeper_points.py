"""Displacement of a rigid sleeper at a point across it, from its two end springs.

A geophone or a survey mark sits somewhere on the bearer, not where vtirun puts the
trackbed springs (length/sqrt(12) from the centre): a rigid sleeper's displacement
is linear across it, so two springs give every point.
"""

from __future__ import annotations

import numpy as np


def spring_offsets(support_y: np.ndarray, support_end: np.ndarray, n_sleepers: int) -> np.ndarray:
    """|y| [m] (n_s,) of each rigid sleeper's right-end spring, from the supports'
    lateral positions (n_sup,) [m] and ends (n_sup,) (2 s + side); NaN where a sleeper
    has no single right spring (beam bearers)."""
    out = np.full(n_sleepers, np.nan)
    right = support_end % 2 == 1
    s, count = np.unique(support_end[right] // 2, return_counts=True)
    single = s[count == 1]
    sel = right & np.isin(support_end // 2, single)
    out[support_end[sel] // 2] = np.abs(support_y[sel])
    return out


def across(end_z: np.ndarray, offset: np.ndarray, y) -> np.ndarray:
    """Displacement [m] (n_t, n_s) at lateral position y [m] (right +; scalar or (n_s,))
    of rigid sleepers whose end springs at -offset and +offset (n_s,) [m] moved
    end_z (n_t, n_s, 2) [m] (left, right)."""
    left, right = end_z[..., 0], end_z[..., 1]
    return 0.5 * (left + right) + np.asarray(y) * (right - left) / (2 * np.asarray(offset))
