"""Newmark-beta time integration constants (thesis Appendix D).

=========  =======  =====================================================
parameter  default  meaning
=========  =======  =====================================================
gamma      1/2      weight of the new acceleration in the velocity update
                    (the thesis's alpha); gamma > 1/2 adds numerical damping
beta       1/4      weight in the displacement update; gamma = 1/2, beta =
                    1/4 is the average-acceleration (trapezoidal) rule:
                    unconditionally stable, second order, no numerical damping
=========  =======  =====================================================

Unconditional stability needs gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4.
Reference: N. M. Newmark, "A method of computation for structural dynamics",
J. Eng. Mech. Div. ASCE 85 (1959); the step of Table C.1 in the thesis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Newmark:
    """Integration constants for time step ``dt`` [s]; a0..a7 as in Table C.1."""

    dt: float
    gamma: float = 0.5
    beta: float = 0.25
    conditionally_stable_ok: bool = False  # the caller accepts a step that may diverge

    def __post_init__(self):
        if not (self.dt > 0 and self.beta > 0):
            raise ValueError("time step and beta must be positive")
        if not self.conditionally_stable_ok and (self.gamma < 0.5 or self.beta < 0.25 * (self.gamma + 0.5) ** 2):
            raise ValueError(
                f"Newmark gamma={self.gamma}, beta={self.beta} is only conditionally stable; "
                "use gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4")
        if not np.all(np.isfinite(self.constants)):
            raise ValueError(f"Newmark beta = {self.beta:g} with a time step of {self.dt:g} s gives infinite "
                             "integration constants (1 / (beta dt^2) overflows)")

    @property
    def constants(self) -> np.ndarray:
        """(a0, a1, a2, a3, a4, a5, a6, a7) of Table C.1, shape (8,)."""
        dt, g, b = self.dt, self.gamma, self.beta
        return np.array([
            1.0 / (b * dt * dt),          # a0: displacement -> acceleration
            g / (b * dt),                 # a1: displacement -> velocity
            1.0 / (b * dt),               # a2
            0.5 / b - 1.0,                # a3
            g / b - 1.0,                  # a4
            0.5 * dt * (g / b - 2.0),     # a5
            dt * (1.0 - g),               # a6
            g * dt,                       # a7
        ])

    def effective(self, m, c, k):
        """Effective stiffness K + a0 M + a1 C (sparse or dense operands)."""
        a = self.constants
        return k + a[0] * m + a[1] * c
