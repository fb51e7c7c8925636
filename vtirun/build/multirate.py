"""Scenario -> multi-rate plan (solver.coarse_time_step, solver.fine_zones): the coarse
factor and the time intervals in which some wheel is near an excitation and the run
takes the fine step (see :mod:`vtirun.solver.multirate`)."""

from __future__ import annotations

import math

import numpy as np

from vtirun.build.checker import Checker
from vtirun.config import schema
from vtirun.model import excitation
from vtirun.model.track import TrackModel
from vtirun.solver.problem import MultiRate, Problem

#: the coarse step resolves the P2 filter's band: this many steps per period of its cut-off
STEPS_PER_CUTOFF = 20
#: the wheels move at most this share of the shortest sleeper spacing per coarse step
SPACING_SHARE = 1.0 / 32.0
#: the P2 mode's frequency [Hz] the margins count periods of: a low one (P2 humps are
#: 30-100 Hz), so that the margins are long
P2_FREQUENCY = 40.0
#: P2 periods of fine steps before a wheel reaches an excitation (the filter's reach)
PERIODS_BEFORE = 1.0
#: and after it has left it, beyond the P1/P2 windows (the transients decay)
PERIODS_AFTER = 2.0
#: a measured irregularity is an excitation where sampling it at the coarse step's
#: spacing misses it by more than this [m] (about 1 % of the Hertz approach under a wheel)
ROUGHNESS = 1e-6
#: a profile-contact crossing is fine this far [m] on either side of its transfer
#: (the wing rail's rise and the nose's topping lie within it)
CROSSING_REACH = 1.5


def plan(sc: schema.Scenario, p: Problem, irr: excitation.Irregularity, check: Checker) -> MultiRate | None:
    """The multi-rate plan of the run, or None: the fine step throughout (asked for, no
    coarse step to gain, or a load that excites the track all the time)."""
    sv, key = sc.solver, ("solver", "coarse_time_step")
    if sv.coarse_time_step == "none":
        return None
    still = p.speed <= 0
    if still or (sc.load is not None and sc.load.frequency > 0):
        if isinstance(sv.coarse_time_step, float):
            what = "a stationary load stays where it acts" if still else "a harmonic load excites the track at every step"
            check.add(key, f"{what}: no coarse step (use 'none' or 'auto')")
        return None
    if sv.coarse_time_step == "auto" and p.conditionally_stable:
        return None  # the stable step of such Newmark parameters scales with the step: keep the given one
    if sv.coarse_time_step == "auto" and sc.track.trackbed.tensionless:
        # sleepers lift off ahead of and behind every wheel all along the run: coarse steps
        # change the active set by more per step, and the contact Newton then misses its
        # tolerance in some (7 of 2,500 steps under a heavy wheel in the tests)
        return None
    factor = _factor(sc, p)
    if factor < 2:
        return None
    zones = np.array([(z.start, z.end) for z in sv.fine_zones] + excitation_zones(sc, p, irr, factor),
                     float).reshape(-1, 2)
    return MultiRate(factor, fine_times(zones, p.start_x + p.vehicle.wheel_x, p.speed, margins(sc.output)))


def _factor(sc: schema.Scenario, p: Problem) -> int:
    """The coarse step in fine steps: the given one, or the longest that resolves the P2
    filter's band and the passing of the sleepers."""
    dt = sc.solver.time_step
    if isinstance(sc.solver.coarse_time_step, float):
        return int(round(sc.solver.coarse_time_step / dt))
    spacing = float(np.min(np.diff(p.track.sleeper_x))) if p.track.sleeper_x.size > 1 else math.inf
    longest = min(1.0 / (STEPS_PER_CUTOFF * sc.output.filter_cutoff), SPACING_SHARE * spacing / p.speed)
    return max(int(math.floor(longest / dt + 1e-9)), 1)


def margins(out: schema.Output) -> tuple[float, float]:
    """[s] the fine time before a wheel reaches an excitation and after it leaves it."""
    period = 1.0 / P2_FREQUENCY
    return PERIODS_BEFORE * period, max(out.p1_window, out.p2_window) + PERIODS_AFTER * period


def fine_times(zones: np.ndarray, x0: np.ndarray, speed: float, margin: tuple[float, float]) -> np.ndarray:
    """(n_zones * n_w, 2) [s] the time intervals in which a wheel starting at x0 (n_w,) [m]
    and moving at speed [m/s] is within a zone (n_zones, 2) [m], with the margins
    (before, after) [s]."""
    if zones.size == 0:
        return np.zeros((0, 2))
    t0 = (zones[:, None, 0] - x0[None, :]) / speed - margin[0]
    t1 = (zones[:, None, 1] - x0[None, :]) / speed + margin[1]
    return np.stack([t0.ravel(), t1.ravel()], axis=1)


def excitation_zones(sc: schema.Scenario, p: Problem, irr: excitation.Irregularity, factor: int
                     ) -> list[tuple[float, float]]:
    """[m] the stretches of track (start, end) where something excites the wheels: dipped
    joints and crossings (their whole extent), measured irregularity rougher than the
    coarse step's sampling, sleeper ends over voids."""
    zones: list[tuple[float, float]] = []
    reach = CROSSING_REACH if p.contact3d is not None else 0.0
    dx = p.speed * factor * p.newmark.dt
    for c in irr.components:
        if c.events:
            zones.append((min(float(np.min(c.x)), *c.events) - reach, max(float(np.max(c.x)), *c.events) + reach))
        else:
            zones += rough_zones(c.x, c.z, dx, ROUGHNESS)
    return zones + void_zones(p.track)


def rough_zones(x: np.ndarray, z: np.ndarray, dx: float, threshold: float) -> list[tuple[float, float]]:
    """[m] where the profile z(x) (n,) [m] differs by more than threshold [m] from its
    linear interpolation between samples dx [m] apart (at any phase of the samples),
    each stretch widened by dx."""
    fine = np.arange(x[0], x[-1] + dx, dx / 8.0)
    zf = np.interp(fine, x, z, left=0.0, right=0.0)
    miss = np.zeros(fine.size, bool)
    for phase in range(8):  # coarse samples every 8 fine ones, at each offset
        s = np.arange(phase, fine.size, 8)
        between = slice(s[0], s[-1] + 1)  # where the samples of this phase interpolate
        miss[between] |= np.abs(zf[between] - np.interp(fine[between], fine[s], zf[s])) > threshold
    # widened by dx (8 samples) each side, which joins the misses of one rough stretch
    wide = np.convolve(miss.astype(int), np.ones(17, int), mode="same") > 0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], wide.astype(int), [0]))))
    return [(float(fine[a]), float(fine[b - 1])) for a, b in zip(edges[::2], edges[1::2])]


def void_zones(tr: TrackModel) -> list[tuple[float, float]]:
    """[m] one sleeper spacing either side of each sleeper with a voided end."""
    sup = tr.supports
    voided = np.unique(sup.end[sup.gap > 0] // 2)
    if voided.size == 0:
        return []
    spacing = float(np.max(np.diff(tr.sleeper_x))) if tr.sleeper_x.size > 1 else 1.0
    return [(float(tr.sleeper_x[s]) - spacing, float(tr.sleeper_x[s]) + spacing) for s in voided]
