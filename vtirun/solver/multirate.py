"""Multi-rate time stepping: a coarse step where nothing happens, the fine one near excitations.

The run is cut into segments of whole blocks of ``align`` fine steps (a multiple of
the coarse factor m and of the history decimation, so that both grids stay aligned);
a block is fine when any of the problem's fine time intervals (some wheel near an
excitation, :class:`vtirun.solver.problem.MultiRate`) overlaps it, and the last,
partial block is fine. Each segment is one call of the compiled loop
(:func:`vtirun.solver.kernel.run`) with the structures of its step size: the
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
import time
from typing import Callable

import numpy as np

from vtirun.linalg import banded
from vtirun.solver import coupled, kernel, rows, supports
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


def _per_step_size(p: Problem, fac, nl: supports.NonlinearSprings, args: dict, m: int) -> dict:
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


def _segment_outputs(out, n: int, decimation: int):
    """Outputs of a segment of n steps (histories of its own, envelopes, events and
    status shared with ``out``)."""
    nw, n_hist = out.force.shape[1], n // decimation + 1
    n_c = n + 1 if out.contact.shape[0] else 0
    return out._replace(force=np.zeros((n + 1, nw)), wheel_z=np.zeros((n + 1, nw)), rail_z=np.zeros((n + 1, nw)),
                        end_z=np.zeros((n_hist, out.end_z.shape[1])), end_f=np.zeros((n_hist, out.end_f.shape[1])),
                        pad_f=np.zeros((n_hist, out.pad_f.shape[1])), iterations=np.zeros(n + 1, np.int64),
                        contact=np.zeros((n_c,) + out.contact.shape[1:]))


def _run_segment(p: Problem, args: dict, sizes: dict, seg: tuple[int, int, int], first: int, chunk: int,
                 progress) -> tuple:
    """Steps first .. n of one segment (g0, g1, m). Returns its Outputs, the times (n + 1,)
    [s] of its steps, the irregularity under the wheels (n + 1, n_w) [m] and its history
    decimation."""
    g0, g1, m = seg
    n, dt = (g1 - g0) // m, p.newmark.dt * m
    st = sizes[m]
    dec = p.decimation if m == 1 else max(1, round(p.decimation / m))
    t = (g0 + m * np.arange(n + 1)) * p.newmark.dt
    eta, given = coupled._wheel_inputs(p, t)
    wheels = args["wheels"]._replace(x0=np.ascontiguousarray(p.start_x + p.vehicle.wheel_x + p.speed * t[0]),
                                     irregularity=eta, given_force=given)
    env_start = min(max(-(-(p.lead_in_steps - g0) // m), 0), n)
    ctl = args["ctl"]._replace(dt=dt, nm=st["nm"].constants, decimation=dec, env_start=env_start)
    out = _segment_outputs(args["out"], n, dec)
    seg_args = {**args, "track": st["track"], "vehicle": st["vehicle"], "nl": st["nl"], "wheels": wheels,
                "ctl": ctl, "out": out}
    for a in range(first, n + 1, chunk):
        b = min(a + chunk, n + 1)
        kernel.run(**seg_args, step_start=a, step_stop=b)
        if out.status[rows.ST_CODE] != kernel.OK:
            raise coupled._failure(p, out.status, out.force, t[0], dt)
        if progress is not None:
            progress(g0 + m * (b - 1) + 1, p.n_steps + 1)
    return out, t, eta, dec


def solve(p: Problem, k_fac, fac, nl: supports.NonlinearSprings, start, args: dict,
          progress: Callable[[int, int], None] | None, chunk: int, timing: dict) -> coupled.Solution:
    """:func:`vtirun.solver.coupled.solve` with multi-rate steps (p.multirate): args are
    the fine step's loop structures from the start, fac its factor, k_fac the static one."""
    assert p.multirate is not None
    t1 = time.perf_counter()
    run_plan = plan(p)
    sizes = {m: _per_step_size(p, fac, nl, args, m) for m in {s[2] for s in run_plan}}
    events = args["out"].events
    keep: dict[str, list] = {k: [] for k in ("time", "force", "wheel_z", "rail_z", "irregularity", "iterations",
                                             "contact", "time_hist", "end_z", "end_f", "pad_f")}
    for i, seg in enumerate(run_plan):
        first = 0 if i == 0 else 1
        closed = events[:, rows.EV_FIRST_CLOSURE] >= 0
        out, t, eta, dec = _run_segment(p, args, sizes, seg, first, chunk, progress)
        # a first closure in this segment is at its step; the run's index of it
        new = ~closed & (events[:, rows.EV_FIRST_CLOSURE] >= 0)
        events[new, rows.EV_FIRST_CLOSURE] += sum(a.shape[0] for a in keep["time"]) - first
        h0 = 0 if first == 0 else 1
        for k, a in (("time", t), ("force", out.force), ("wheel_z", out.wheel_z), ("rail_z", out.rail_z),
                     ("irregularity", eta), ("iterations", out.iterations), ("contact", out.contact)):
            keep[k].append(a[first:])
        for k, a in (("end_z", out.end_z), ("end_f", out.end_f), ("pad_f", out.pad_f)):
            keep[k].append(a[h0:])
        keep["time_hist"].append(t[::dec][h0:out.end_z.shape[0]])
    t_loop = time.perf_counter() - t1
    cat = {k: np.concatenate(v) for k, v in keep.items()}
    coupled._check_converged(p, cat["iterations"])
    time_ = cat["time"]
    out = args["out"]
    n_coarse = sum((g1 - g0) // m for g0, g1, m in run_plan if m > 1)
    return coupled.Solution(
        time=time_, wheel_x=coupled.wheel_positions(p, time_), contact_force=cat["force"], wheel_z=cat["wheel_z"],
        rail_z=cat["rail_z"], irregularity=cat["irregularity"], time_hist=cat["time_hist"], end_z=cat["end_z"],
        ballast_force=cat["end_f"], pad_force=cat["pad_f"], envelope=dict(zip(coupled.ENVELOPES, out.env_end)),
        pad_force_max=out.env_pad[rows.PAD_MAX_F], static_force=start.state.force, iterations=cat["iterations"],
        support_envelope=dict(zip(coupled.SUPPORT_ENVELOPES, out.env_sup)), support_events=events,
        nonlinear_springs=nl, bearer_envelope=out.env_obs,
        contact=cat["contact"] if p.contact3d is not None else None, static_factor=k_fac,
        timing={**timing, "loop_s": t_loop, "bandwidth": float(fac.bandwidth), "ndof": float(p.track.ndof),
                "coarse_steps": float(n_coarse), "steps": float(time_.size - 1)},
    )
