"""Scenario -> run problem (:func:`prepare`): the track, the vehicle, the irregularity and,
for 3-D runs, the profile contact, with the checks that need them built."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np

from vtirun import limits
from vtirun.build import multirate
from vtirun.build.checker import Checker
from vtirun.build.checks import (
    check_lateral_start,
    check_output,
    check_path,
    check_settlement,
    check_sizes,
    lead_in_length,
)
from vtirun.build.irregularity import build_irregularity
from vtirun.build.track import build_track
from vtirun.build.vehicle import (
    applied_forces,
    build_vehicle,
    placeholder_vehicle,
    wheel_contact,
)
from vtirun.config import schema
from vtirun.config.yamlsource import YamlSource
from vtirun.model import excitation
from vtirun.solver.newmark import Newmark
from vtirun.solver.problem import Problem as RunProblem


@dataclass(frozen=True)
class Prepared:
    """A scenario ready to run: the numerical problem and what post-processing needs."""

    problem: RunProblem
    irregularity: excitation.Irregularity
    static_wheel_load: np.ndarray  # (n_w,) [N]


def prepare(sc: schema.Scenario, source: YamlSource | None = None, base_dir: Path | None = None) -> Prepared:
    """Build the run problem; raises ScenarioError naming key paths (and lines)."""
    check = Checker(source)
    if base_dir is None:
        base_dir = Path(source.file).parent if source is not None and source.file else Path.cwd()
    three_d = sc.contact.model == "profiles"
    if three_d and sc.vehicle is None:
        check.add(("contact", "model"), "the profile contact needs a vehicle (wheelsets), not a prescribed load")
        check.raise_if_any()
    lim = limits.resolve(sc.limits)
    check_sizes(sc, lim, three_d, check)  # before anything is allocated
    check.raise_if_any()
    tm, base = build_track(sc.track, sc.solver.elements_per_bay, check, lateral=three_d)
    vm = (build_vehicle(sc.vehicle, check, three_d) if sc.vehicle is not None
          else placeholder_vehicle(cast(schema.ExternalLoad, sc.load)))
    irr = build_irregularity(sc.excitation, base_dir, check, lim["file_mb"])
    check.raise_if_any()

    sv = sc.solver
    mover = sc.vehicle if sc.vehicle is not None else sc.load
    assert mover is not None
    speed = mover.speed
    start = sc.vehicle.start if sc.vehicle is not None else cast(schema.ExternalLoad, sc.load).position
    n_steps = _steps(sv, speed, check)
    distance = speed * n_steps * sv.time_step
    start_key = ("vehicle", "start") if sc.vehicle is not None else ("load", "position")
    check_path(check, tm, start, vm.wheel_x, distance, start_key,
                ("solver", "distance" if sv.distance is not None else "duration"))

    check_output(sc.output, sv.time_step, n_steps * sv.time_step, check)
    try:
        nmk = Newmark(sv.time_step, sv.gamma, sv.beta, sv.allow_conditionally_stable)
    except ValueError as exc:
        check.add(("solver", "beta"), str(exc))
    k_hertz, wheel_load, applied, applied_static = _loads(sc, tm, base, vm, check)
    if sc.settlement is not None:
        if sc.load is not None and sc.load.static == 0:
            check.add(("settlement",), "settlement needs a load with a static part: the tonnage and the "
                      "static ballast force come from it")
        else:
            check_settlement(sc.settlement, float(np.mean(vm.axle_loads)), check)
    check.raise_if_any()
    c3 = lateral0 = None
    if three_d:
        c3, irr, lateral0 = _profile_contact(sc, base_dir, start, distance, vm, irr, check)
    lead_in = 0.0 if sc.vehicle is None or speed <= 0 else lead_in_length(sv.lead_in, start, vm, irr, distance, check)
    check.raise_if_any()
    problem = RunProblem(
        track=tm, vehicle=vm, speed=speed, start_x=start, n_steps=n_steps, newmark=nmk,
        irregularity=irr, k_hertz=k_hertz, tolerance=sv.tolerance,
        max_iterations=sv.max_iterations, decimation=sc.output.decimation, applied=applied,
        applied_static=applied_static, contact3d=c3, initial_lateral=lateral0, lead_in=lead_in,
        conditionally_stable=sv.allow_conditionally_stable)
    if three_d and np.any(lateral0 != 0):
        check_lateral_start(sc, problem, check)
    rates = multirate.plan(sc, problem, irr, check)
    check.raise_if_any()
    return Prepared(dataclasses.replace(problem, multirate=rates), irr, wheel_load)


def _steps(sv: schema.Solver, speed: float, check: Checker) -> int:
    """Time steps of the run: its duration, or its distance at the speed."""
    if sv.duration is not None:
        return int(math.ceil(sv.duration / sv.time_step))
    if speed > 0:
        return int(math.ceil(sv.distance / (speed * sv.time_step)))
    check.add(("solver", "distance"), "a stationary load needs a duration, not a distance")
    check.raise_if_any()
    raise AssertionError("unreachable")  # raise_if_any raised


def _loads(sc: schema.Scenario, tm, base, vm, check: Checker):
    """Hertz constants (n_w,), static wheel loads (n_w,) [N] and, for a prescribed load,
    its forces t -> (n, n_w) and static part (n_w,) [N] (None for a vehicle)."""
    sv = sc.solver
    if sc.vehicle is not None:
        k_hertz, wheel_load = wheel_contact(sc, tm, base, vm, check)
        return k_hertz, wheel_load, None, None
    assert sc.load is not None
    wheel_load = np.full(vm.n_wheels, sc.load.static)
    if sc.load.frequency > 0 and sv.time_step > 1 / (20 * sc.load.frequency):
        check.add(("solver", "time_step"), f"{sv.time_step:.3g} s is too coarse for a {sc.load.frequency:g} Hz "
                  f"load: at most {1 / (20 * sc.load.frequency):.3g} s (20 steps per period)")
    return np.zeros(vm.n_wheels), wheel_load, applied_forces(sc.load, vm.n_wheels), wheel_load


def _profile_contact(sc: schema.Scenario, base_dir: Path, start: float, distance: float, vm,
                     irr: excitation.Irregularity, check: Checker):
    """The 3-D contact arrays, the irregularity with the crossing's events and the
    wheelsets' lateral start positions (n_ws,) [m], each checked against the table."""
    from vtirun.build import profiles  # the profile machinery only for 3-D runs

    assert sc.vehicle is not None
    x0 = start + float(np.min(vm.wheel_x))
    visits = None
    cr = sc.contact.crossing
    if cr is not None and cr.search == "online":  # a vehicle's speed is > 0 (schema)
        steps = int(round(distance / (sc.vehicle.speed * sc.solver.time_step)))
        # the positions the step loop puts the wheels at: start + x_w + v t_n (coupled._wheel_positions)
        t = sc.solver.time_step * np.arange(steps + 1)
        visits = start + np.unique(vm.wheel_x)[None, :] + sc.vehicle.speed * t[:, None]
    c3, events = profiles.build(sc, base_dir, (x0, start + float(np.max(vm.wheel_x)) + distance),
                                sc.vehicle.wheel_radius, check, visits)
    irr = excitation.Irregularity(irr.components + tuple(events))
    lateral0 = np.array([w.lateral_start for w in sc.vehicle.wheelsets])
    for i, w in enumerate(sc.vehicle.wheelsets):
        lo, hi = profiles.lateral_range(c3, start + w.x)
        if not lo - 1e-9 <= w.lateral_start <= hi + 1e-9:
            check.add(("vehicle", "wheelsets", i, "lateral_start"),
                      f"{w.lateral_start * 1e3:g} mm is outside the range of the contact table at the wheelset's "
                      f"start x = {start + w.x:.3f} m: {lo * 1e3:.2f} to {hi * 1e3:.2f} mm (the table spans "
                      f"+-{sc.contact.lateral_range * 1e3:g} mm, contact.lateral_range)")
    check.raise_if_any()
    return c3, irr, lateral0
