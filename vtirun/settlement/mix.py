"""A traffic mix: the settlement of several vehicle types' passes, combined by the law's rule.

Each vehicle type ``i`` has its own VTI outputs at the sleeper ends (one run per
type) and carries N_i axle passes. The law alone gives S_i(N_i), the settlement of
a fresh track under type i's passes on their own. The mix combines them so:

* a law linear in N (``LawInfo.linear_in_passes``, S = rate(x) * N: Sato, Guérin,
  the energy laws, a power product) adds the passes: ``S = sum_i S_i(N_i)``;
* any other law (S non-linear in N: Fröhling's ln N, the cycle-count laws) uses
  **equivalent passes** of a reference type r, the type with the most passes (the
  first such item on a tie): type i's N_i passes count as the N_eq,i passes of r
  that settle a fresh track as much, ``S_r(N_eq,i) = S_i(N_i)``, and the mix
  settles ``S = S_r(sum_i N_eq,i)``. For a law linear in N this is the sum above;
  for ``S = f(x) * N**b`` it is ``(sum_i f_i**(1/b) N_i)**b``, whichever type is
  the reference; for a law of N alone (f_i = f_r) it is ``S(sum_i N_i)``. For
  ln N laws the result depends (weakly) on the reference chosen.

A law that does not depend on N at all (``sato_growth``, a growth rate of track
quality per 100 days) cannot be combined over passes: ValueError.

Pure numerics: plain arrays and numbers, SI units (settlement in m).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.optimize import elementwise

from vtirun.settlement.laws import ValidityWarning
from vtirun.settlement.rates import LawUse, settlement_after

#: relative tolerance of the equivalent passes
PASSES_RTOL = 1e-12


def reference_type(passes: Sequence[float]) -> int:
    """Index of the reference type of the equivalent-passes rule: the most passes, first on a tie."""
    return int(np.argmax(np.asarray(passes, float)))


def combined_settlement(use: LawUse, ends: Sequence[Mapping[str, np.ndarray]], axle_loads: Sequence[float],
                        passes: Sequence[float]) -> np.ndarray:
    """Settlement [m] of each sleeper end (n_e,) of a fresh track under a traffic mix.

    ``ends[i]``: the VTI outputs of vehicle type i at the n_e ends (name -> (n_e,),
    SI, the keys of :data:`vtirun.settlement.rates.INPUTS`); ``axle_loads[i]`` [N] its
    mean static axle load; ``passes[i]`` [-] its axle passes. The rule is the module's:
    the sum for laws linear in N, equivalent passes otherwise. ValueError for a law
    that does not depend on N, or that the law raises (e.g. a ln N law with N_i < 1).
    """
    if not (len(ends) == len(axle_loads) == len(passes)) or not ends:
        raise ValueError("give the outputs, axle load and passes of each vehicle type (at least one)")
    if "passes" not in use.info.inputs:
        raise ValueError(f"law {use.label!r} gives {use.info.output}, not a settlement after a number of passes, "
                         "so the passes of a traffic mix cannot be combined by it")
    each = [settlement_after(use, e, p, n) for e, p, n in zip(ends, axle_loads, passes)]
    if use.info.linear_in_passes or len(ends) == 1:
        return np.sum(each, axis=0)
    r = reference_type(passes)
    with warnings.catch_warnings():  # the law warned on each type's own evaluation above
        warnings.simplefilter("ignore", ValidityWarning)
        n_eq = np.sum([equivalent_passes(use, ends[r], axle_loads[r], s, float(passes[i]))
                       for i, s in enumerate(each)], axis=0)
        return settlement_after(use, ends[r], axle_loads[r], n_eq)


def _lowest_passes(use: LawUse, ends: Mapping[str, np.ndarray], axle_load: float) -> float:
    """The fewest passes the law accepts: 0, or 1 for a logarithmic law."""
    try:
        settlement_after(use, ends, axle_load, 0.0)
    except ValueError:
        return 1.0
    return 0.0


def equivalent_passes(use: LawUse, ends: Mapping[str, np.ndarray], axle_load: float, target: np.ndarray,
                      hint: float) -> np.ndarray:
    """Passes N_eq (n_e,) of the vehicle with outputs ``ends`` and ``axle_load`` [N] after
    which each end has settled ``target`` (n_e,) [m]: the root of S(N) = target, found
    elementwise (scipy's Chandrupatla) in log N; ``hint`` [-] is a number of passes near
    the roots. The law's lowest passes (0 or 1) where the target is at most S there (for 0:
    at most S after a billionth of ``hint``); NaN
    where S(N) does not reach the target (it does not grow with N at that end)."""
    target = np.asarray(target, float)
    low = _lowest_passes(use, ends, axle_load)
    # below a billionth of the passes in play a law of N**b is taken as at N = 0
    floor = max(low, 1e-9 * max(hint, 1.0))
    at_low = settlement_after(use, ends, axle_load, np.full(target.shape, floor))
    out = np.full(target.shape, low)
    todo = np.flatnonzero(np.isfinite(target) & (target > at_low))
    if todo.size == 0:
        return out

    def excess(u, idx):
        idx = idx.astype(int)
        sub = {k: np.asarray(v)[idx] for k, v in ends.items()}
        return settlement_after(use, sub, axle_load, np.exp(u)) - target[idx]

    start = np.full(todo.size, np.log(max(hint, 1.0)))
    with np.errstate(over="ignore", invalid="ignore"):  # the bracket may grow past where S(N) is finite
        bracket = elementwise.bracket_root(excess, start, xmin=np.log(floor), args=(todo.astype(float),))
        found = elementwise.find_root(excess, bracket.bracket, args=(todo.astype(float),),
                                      tolerances={"xrtol": PASSES_RTOL, "xatol": 0.0})
    good = bracket.success & found.success
    out[todo] = np.where(good, np.exp(found.x), np.nan)
    return out
