"""The tables a calibration prints or writes: measured against simulated per sleeper end,
the trackbed iterations, and a settlement law's fitted coefficients and residuals."""

from __future__ import annotations

import numpy as np

from vtirun.io.measured import SIDES, PerEnd
from vtirun.post.table import Table


def _sides(side: np.ndarray) -> np.ndarray:
    return np.array([SIDES[int(s)] for s in side], dtype=object)


def trackbed_result(res, idx: np.ndarray, data: PerEnd, k0: np.ndarray, method: str) -> Table:
    """Per measured sleeper end: measured and simulated displacement [mm], their
    difference [%], the start and the calibrated stiffness [kN/mm]."""
    final = (res.simulated[idx] - data.value) / data.value
    return Table(f"Measured and simulated displacement after calibration ({method}), "
                 f"mean |difference| {np.mean(np.abs(final)) * 100:.2f}%",
                 {"sleeper": data.sleeper, "side": _sides(data.side),
                  "measured": data.value, "simulated": res.simulated[idx], "difference": final * 100,
                  "k_start": k0[idx], "k_calibrated": res.stiffness[idx]},
                 {"measured": "mm", "simulated": "mm", "difference": "%", "k_start": "kN/mm", "k_calibrated": "kN/mm"},
                 {"measured": 1e3, "simulated": 1e3, "k_start": 1e-6, "k_calibrated": 1e-6})


def trackbed_history(res, idx: np.ndarray, data: PerEnd) -> Table:
    """One row per iteration and measured end: stiffness [kN/mm] and relative difference."""
    n_it, n = len(res.history), len(idx)
    return Table("history", {
        "iteration": np.repeat(np.arange(n_it), n).astype(float),
        "sleeper": np.tile(data.sleeper, n_it).astype(float),
        "side": np.tile(_sides(data.side), n_it),
        "stiffness_kN_per_mm": np.array([it.stiffness[e] / 1e6 for it in res.history for e in idx], float),
        "difference": np.array([it.difference[j] for it in res.history for j in range(n)], float)}, {}, {})


def law_fit(law: str, names: list[str], res, obs: PerEnd) -> list[Table]:
    """A fitted law's coefficients with their 95% confidence bounds, and the observed and
    fitted settlement per 100 days [mm] per sleeper end."""
    coeffs = Table(f"{law}: fitted coefficients (95% confidence), R2 = {res.r2:.4f}, "
                   f"RMSE = {res.rmse * 1e3:.4g} mm per 100 days",
                   {"coefficient": np.array(names, dtype=object),
                    "value": np.array([res.coefficients[c] for c in names]),
                    "minus": np.array([res.coefficients[c] - res.half_width[c] for c in names]),
                    "plus": np.array([res.coefficients[c] + res.half_width[c] for c in names])}, {}, {})
    resid = Table("Observed and fitted settlement per 100 days",
                  {"sleeper": obs.sleeper, "side": _sides(obs.side),
                   "observed": obs.value, "fitted": res.predicted, "residual": res.residuals},
                  {"observed": "mm", "fitted": "mm", "residual": "mm"},
                  {"observed": 1e3, "fitted": 1e3, "residual": 1e3})
    return [coeffs, resid]
