"""Multi-rate time stepping: a coarse step where nothing happens, the fine one near excitations.

The run is cut into segments of whole blocks of ``align`` fine steps (a multiple of
the coarse factor m and of the history decimation, so that both grids stay aligned);
a block is fine when any of the problem's fine time intervals (some wheel near an
excitation, :class:`vtirun.solver.problem.MultiRate`) overlaps it, and the last,
partial block is fine. :func:`vtirun.solver.coupled.solve` runs each segment as calls
of the compiled loop (:func:`vtirun.solver.kernel.run`) with the structures of its
step size (:func:`per_step_size`, :func:`segment_outputs`): the
effective stiffness K + a0 M + a1 C is factored once per step size (in the fine
factor's DOF order, so that the states carry over), the states u, v, a of the track
and the vehicle, the contact forces, the springs' corrections and the envelopes are
the same arrays in every segment, and the loop derives the Newmark history from the
state afresh at each call (so a change of step size needs nothing more). A segment
after the first starts at its step 1: step 0 of the loop is the static start.

The histories of every step are on the run's non-uniform time axis (Solution.time);
the sleeper-end histories keep every ``decimation`` fine steps in fine segments and
every max(1, round(decimation / m)) coarse ones in coarse segments.
"""

from __future__ import annotations

import math

import numpy as np

from vtirun.linalg import banded
from vtirun.solver import supports
from vtirun.solver.newmark import Newmark
from vtirun.solver.problem import Problem


def segments(n_steps: int, factor: int, fine: np.ndarray, dt: float, align: int) -> list[tuple[int, int, int]]:
    """The run's segments (g0, g1, m): from fine step g0 to g1 in steps of m fine steps
    (m = 1 or factor; g1 - g0 a multiple of m). fine (n, 2) [s]: the time intervals
    that must be fine; dt [s] the fine step; align: the blocks' length in fine steps."""
    n_blocks = -(-n_steps // align)
    is_fine = np.zeros(n_blocks, bool)
    if n_steps % align:
        is_fine[-1] = True
    for t0, t1 in np.asarray(fine, float).reshape(-1, 2):
        b0 = max(int(math.floor(t0 / (dt * align))), 0)
        b1 = min(int(math.ceil(t1 / (dt * align))), n_blocks)
        is_fine[b0:b1] = True
    out: list[tuple[int, int, int]] = []
    b = 0
    while b < n_blocks:
        e = b
        while e < n_blocks and is_fine[e] == is_fine[b]:
            e += 1
        out.append((b * align, min(e * align, n_steps), 1 if is_fine[b] else factor))
        b = e
    return out


def plan(p: Problem) -> list[tuple[int, int, int]]:
    """The segments (g0, g1, m) of a problem with p.multirate (see :func:`segments`)."""
    assert p.multirate is not None
    factor = p.multirate.factor
    return segments(p.n_steps, factor, p.multirate.fine, p.newmark.dt, alignment(factor, p.decimation))


def has_coarse(p: Problem) -> bool:
    """Whether the problem's run takes any coarse step."""
    return p.multirate is not None and any(m > 1 for _, _, m in plan(p))


def alignment(factor: int, decimation: int) -> int:
    """Block length [fine steps]: the least common multiple of the coarse factor and the
    decimation, so that a segment boundary is on both grids."""
    return factor * decimation // math.gcd(factor, decimation)


def per_step_size(p: Problem, fac, nl: supports.NonlinearSprings, args: dict, m: int) -> dict:
    """The structures of args (the fine step's) for steps of m fine steps, sharing every
    state array with them; the effective matrix factored once, in the fine factor's order."""
    if m == 1:
        return {"track": args["track"], "vehicle": args["vehicle"], "nl": args["nl"], "nm": p.newmark}
    tr, vm, f = p.track, p.vehicle, p.newmark
    nmk = Newmark(m * f.dt, f.gamma, f.beta, f.conditionally_stable_ok)
    fac_m = banded.factorize(nmk.effective(tr.mass, tr.damping, tr.stiffness), perm=fac.perm)
    track = args["track"]._replace(ut=fac_m.ut, urow=fac_m.urow, inv_diag=fac_m.inv_diag, bw=fac_m.bandwidth)
    vehicle = args["vehicle"]._replace(kv_inv=np.linalg.inv(nmk.effective(vm.mass, vm.damping, vm.stiffness)))
    cols, span, g = supports.compliance(nl, fac_m.solve, fac.perm)
    return {"track": track, "vehicle": vehicle, "nl": args["nl"]._replace(cols=cols, span=span, g=g), "nm": nmk}


def segment_outputs(out, n: int, decimation: int):
    """Outputs of a segment of n steps (histories of its own, envelopes, events and
    status shared with ``out``)."""
    nw, n_hist = out.force.shape[1], n // decimation + 1
    n_c = n + 1 if out.contact.shape[0] else 0
    return out._replace(force=np.zeros((n + 1, nw)), wheel_z=np.zeros((n + 1, nw)), rail_z=np.zeros((n + 1, nw)),
                        end_z=np.zeros((n_hist, out.end_z.shape[1])), end_f=np.zeros((n_hist, out.end_f.shape[1])),
                        pad_f=np.zeros((n_hist, out.pad_f.shape[1])), iterations=np.zeros(n + 1, np.int64),
                        contact=np.zeros((n_c,) + out.contact.shape[1:]))
