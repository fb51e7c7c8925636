"""Checks a scenario can only fail once its model is built: sizes against the limits,
the path of the wheels, the outputs' windows, the settlement block, the lateral
start and the lead-in; each adds a problem at the scenario's key and line."""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from vtirun import limits
from vtirun.build.checker import Checker
from vtirun.config import schema
from vtirun.model import excitation
from vtirun.settlement import rates, traffic
from vtirun.solver.problem import Problem as RunProblem


def check_settlement(block: schema.Settlement, axle_load: float, check: Checker) -> None:
    """Laws known with valid coefficients, traffic with passes, a target beyond the first block."""
    for i, spec in enumerate(block.laws):
        try:
            rates.resolve([spec])
        except KeyError as exc:
            check.add(("settlement", "laws", i, "name"), str(exc.args[0]))
        except ValueError as exc:
            check.add(("settlement", "laws", i, "coefficients"), str(exc))
    try:
        tr = traffic.combine(block.traffic, axle_load)
    except ValueError as exc:
        check.add(("settlement", "traffic"), str(exc))
        return
    lt = block.long_term
    if lt is not None and block.laws:
        try:
            driver = rates.resolve(block.laws[:1])[0]
        except (KeyError, ValueError):
            driver = None
        if driver is not None and "passes" not in driver.info.inputs:
            check.add(("settlement", "laws", 0, "name"),
                      f"law {driver.label!r} gives no settlement per pass, so it cannot drive the long-term loop "
                      "(put a law with passes first)")
    if lt is not None:
        target = tr.passes(days=lt.target_days or 0.0, mgt=lt.target_mgt or 0.0)
        if target < tr.passes(mgt=lt.first_block_mgt):
            check.add(("settlement", "long_term"),
                      f"the target ({target:.3g} passes) is below the first block of {lt.first_block_mgt:g} MGT "
                      f"({tr.passes(mgt=lt.first_block_mgt):.3g} passes)")


def check_output(out: schema.Output, dt: float, duration: float, check: Checker) -> None:
    """The P1/P2 windows span two steps at least, and the P2 filter's cut-off lies
    between one period per run and the Nyquist frequency of the time step."""
    for key in ("p1_window", "p2_window"):
        if getattr(out, key) < 2 * dt:
            check.add(("output", key), f"{getattr(out, key):.3g} s is shorter than 2 time steps ({2 * dt:.3g} s): "
                      "the peak would be the force at the event itself")
    if not 1.0 / duration <= out.filter_cutoff <= 0.5 / dt:
        check.add(("output", "filter_cutoff"), f"{out.filter_cutoff:.4g} Hz is outside {1.0 / duration:.4g} Hz (one "
                  f"period in the {duration:.4g} s run) to {0.5 / dt:.4g} Hz (half the step rate)")


def check_path(check: Checker, tm, start: float, wheel_x: np.ndarray, distance: float, start_key: tuple,
                end_key: tuple):
    x_first, x_last = tm.sleeper_x[0], tm.sleeper_x[-1]
    behind = start + wheel_x.min()
    ahead = start + wheel_x.max() + distance
    if behind < x_first:
        check.add(start_key, f"the rearmost wheel starts at x = {behind:.3f} m, before the first sleeper "
                             f"at {x_first:.3f} m")
    if ahead > x_last:
        check.add(end_key, f"the leading wheel would end at x = {ahead:.3f} m, past the last sleeper at "
                           f"{x_last:.3f} m")


def check_sizes(sc: schema.Scenario, lim: dict, three_d: bool, check: Checker) -> None:
    """Steps, DOFs and stored histories within the limits (vtirun.limits),
    from the scenario alone: before any array is allocated."""
    def over(name, count, key, what):
        if not count <= lim[name]:  # also NaN
            shown = f"{float(count):.4g}" if math.isfinite(count) else "too many"
            check.add(key, f"{what}: {shown}, more than the limit of {lim[name]:.4g} ({limits.how_to_raise(name)})")
            return True
        return False

    sv, sl = sc.solver, sc.track.sleepers
    n_s = cast(int, sl.count) if sl.positions is None else len(sl.positions)
    kinds = sl.model if isinstance(sl.model, list) else [sl.model]
    per_sleeper = max(3, 2 * (sl.elements + 1) if "flexible" in kinds else 10 if "semi-flexible" in kinds else 3)
    nodes = (n_s - 1) * sv.elements_per_bay + 2 * max(1, sv.elements_per_bay // 2) + 1
    dofs = 2 * nodes * (4 if three_d else 2) + n_s * per_sleeper
    if over("dofs", dofs, ("solver", "elements_per_bay"), "the track model would have about this many degrees of "
            "freedom (sleepers x elements_per_bay x rails and sleeper DOFs)"):
        return
    mover = sc.vehicle if sc.vehicle is not None else sc.load
    assert mover is not None
    if sv.duration is not None:
        steps, key, how = sv.duration / sv.time_step, ("solver", "duration"), "duration / time_step"
    elif mover.speed > 0:
        steps, key, how = sv.distance / (mover.speed * sv.time_step), ("solver", "distance"), \
            "distance / (speed x time_step)"
    else:
        return  # a stationary load without a duration: prepare reports it
    if over("steps", steps, key, f"the run would take this many time steps ({how})"):
        return
    n_w = 2 * len(sc.vehicle.wheelsets) if sc.vehicle is not None else len(cast(schema.ExternalLoad, sc.load).rails)
    if over("history_values", steps * n_w, key, "each per-wheel history would hold this many values (steps x wheels)"):
        return
    over("history_values", (steps / sc.output.decimation + 1) * 2 * n_s, ("output", "decimation"),
         "each sleeper-end history would hold this many values (steps / decimation x sleeper ends); "
         "raise the decimation")


def check_lateral_start(sc: schema.Scenario, problem: RunProblem, check: Checker) -> None:
    """A wheelset started off centre rolls as it settles on both rails, which moves its
    contact further out: the static start must still find it in the contact table.
    Solved here as the run will (one factorisation), so that a start the table does
    not cover is bad input (exit 2), not a failed run."""
    from vtirun.contact.geometry import ContactGeometryError
    from vtirun.linalg import banded
    from vtirun.solver.coupled import static_state

    try:
        static_state(problem, banded.factorize(problem.track.stiffness).solve, problem.start_x, 0.0)
    except ContactGeometryError as exc:
        assert sc.vehicle is not None
        starts = [abs(w.lateral_start) for w in sc.vehicle.wheelsets]
        i = int(np.argmax(starts))
        check.add(("vehicle", "wheelsets", i, "lateral_start"),
                  f"{sc.vehicle.wheelsets[i].lateral_start * 1e3:g} mm: the wheelsets find no contact as they settle "
                  f"at the start ({exc}): a displaced wheelset rolls, which moves its contact beyond the table's "
                  f"+-{sc.contact.lateral_range * 1e3:g} mm (contact.lateral_range); start it nearer the centre")
        check.raise_if_any()


#: default lead-in [m]: a few wavelengths of the wheel-on-track bounce (20-100 Hz)
#: at line speeds, so that the ramp excites no free oscillation of its own
LEAD_IN = 3.0


def lead_in_length(given: float | None, start: float, vm, irr: excitation.Irregularity, distance: float,
             check: Checker) -> float:
    """The lead-in [m]: the given one, checked to end before every wheel's first impact
    event and within the run, or by default LEAD_IN shortened to half of either, and
    none where every wheel starts on a level rail (zero irregularity and slope): a
    dipped joint or a crossing further on then keeps its whole shape."""
    room = distance
    rough = False
    for w in range(vm.n_wheels):
        a = start + float(vm.wheel_x[w])
        ahead = [e - a for e in irr.events(int(vm.wheel_rail[w])) if e > a]
        if ahead:
            room = min(room, ahead[0])
        x = a + np.array([-1e-3, 0.0, 1e-3])
        rough = rough or bool(np.any(irr(np.full(x.shape, vm.wheel_rail[w]), x) != 0.0))
    if given is None:
        return min(LEAD_IN, 0.5 * room) if rough else 0.0
    if given > 0 and given >= room:
        check.add(("solver", "lead_in"), f"{given:g} m is longer than the {room:.3f} m from the wheels' start to "
                  "the first impact event or the end of the run; the ramp would reduce what it reaches")
    return given
