"""The rail element's shape functions in compiled code, written once for both bending
planes: the shear-consistent (Timoshenko) Hermite weights of a deflection at a point
of an element, for the vertical plane (z, phi) of the wheel-rail contact and for the
lateral plane (y, theta) of the 3-D contact alike; they differ only in the shear
parameters given. The vectorised NumPy form the model uses is
:func:`vtirun.model.beam.hermite`."""

from __future__ import annotations

import numpy as np

from vtirun.solver.structures import compiled


@compiled
def element_at(nodes_x, x):
    """Index e of the rail element with nodes_x[e] <= x < nodes_x[e + 1], nodes_x
    (n_nodes,) [m] ascending; clamped to the first and the last element."""
    e = np.searchsorted(nodes_x, x, side="right") - 1
    return min(max(e, 0), nodes_x.size - 2)


@compiled
def weights(nodes_x, phi, rail, e, x):
    """The four weights (N1, N2, N3, N4) of the deflection at x [m] in element e of
    rail ``rail``: w(x) = N1 w_e + N2 t_e + N3 w_e+1 + N4 t_e+1 with w the nodal
    deflections [m] and t the nodal rotations [rad] (N2, N4 in m); phi (2, n_el) the
    Timoshenko shear parameter of each element in the bending plane (0: Euler-Bernoulli)."""
    le = nodes_x[e + 1] - nodes_x[e]
    xi = (x - nodes_x[e]) / le
    x2 = xi * xi
    x3 = x2 * xi
    ph = phi[rail, e]
    b = 0.5 * ph * (xi - x2)
    s = 1.0 / (1.0 + ph)
    return ((1.0 - 3.0 * x2 + 2.0 * x3 + ph * (1.0 - xi)) * s, le * (xi - 2.0 * x2 + x3 + b) * s,
            (3.0 * x2 - 2.0 * x3 + ph * xi) * s, le * (x3 - x2 - b) * s)
