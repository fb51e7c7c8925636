"""What one run needs, as plain numbers and arrays: the contract between the scenario's
preparation and the time integration. Nothing here loads the compiled kernels, so
validating a scenario does not either."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from vtirun.model import span
from vtirun.model.track import TrackModel
from vtirun.model.vehicle import VehicleModel
from vtirun.solver.newmark import Newmark


@dataclass(frozen=True)
class Problem:
    """Everything one run needs, as plain numbers and arrays (SI units).

    start_x: position of the vehicle reference at t = 0 [m] (wheel w is at
    start_x + vehicle.wheel_x[w] + speed * t); irregularity(rail (n,), x (n,))
    -> vertical rail-surface offset (n,) [m], positive downward (a dip);
    k_hertz (n_w,) [m/N^(2/3)]; tolerance relative to the static wheel load.
    applied: for a run loaded by prescribed forces instead of wheels (the moving
    and stationary loads of the thesis's Chapter 7), applied(t (n,)) -> forces
    (n, n_w) [N] at the "wheel" positions; the vehicle is then a placeholder.
    """

    track: TrackModel
    vehicle: VehicleModel
    speed: float
    start_x: float
    n_steps: int
    newmark: Newmark
    irregularity: Callable[[np.ndarray, np.ndarray], np.ndarray]
    k_hertz: np.ndarray
    tolerance: float = 1e-6
    max_iterations: int = 50
    decimation: int = 10
    applied: Callable[[np.ndarray], np.ndarray] | None = None
    applied_static: np.ndarray | None = None  # (n_w,) static part of the applied loads [N]
    contact3d: "Contact3D | None" = None  # profile contact with lateral dynamics, or None (vertical only)
    initial_lateral: np.ndarray | None = None  # (n_ws,) wheelset lateral displacement at t = 0 [m]
    lead_in: float = 0.0  # [m] each wheel's irregularity ramps in over this distance of its travel
    conditionally_stable: bool = False  # the Newmark parameters may diverge (named in a failure)
    multirate: "MultiRate | None" = None  # a coarse step away from the excitations, or None (newmark.dt throughout)

    @property
    def lead_in_steps(self) -> int:
        """Steps of the lead-in: the first step that enters the envelopes."""
        if self.lead_in <= 0 or self.speed <= 0:
            return 0
        return min(int(math.ceil(self.lead_in / (self.speed * self.newmark.dt))), self.n_steps)

    @property
    def influence_length(self) -> float:
        """[m] the margin of the loaded span (see :mod:`vtirun.model.span`)."""
        tr = self.track
        return span.track_influence_length(tr.sections.e * tr.sections.i_vertical, tr.fixing_stiffness, tr.bed_k,
                                           tr.sleeper_x)

    def loaded_span(self) -> np.ndarray:
        """(2,) [m] the sleeper ends every wheelset of the run passes fully after its lead-in."""
        start = self.start_x + self.vehicle.wheel_x
        end = start + self.speed * (self.n_steps * self.newmark.dt)
        return span.loaded_span(start, end, self.lead_in, self.influence_length)


@dataclass(frozen=True)
class Contact3D:
    """The profile contact of a 3-D run (see :mod:`vtirun.solver.contact3d`).

    packed (n_f, 2, n_x, n_y) track contact table at positions x_tab (n_x,) [m] on
    the lateral grid y_start + j y_step [m]; nominal_radius r0 [m]; fields
    (len(contact_outputs.FIELDS),) the row of packed of each of those fields;
    friction mu [-]; shear_modulus [Pa]; lookup(x, y_w, roll) -> (n_f, 2) for the
    static start; two_point: a wheel may touch at a second point; wheelset_spin: each
    wheelset's rotation about its axle is free (thesis §5.2.1's pitch DOF), else it
    spins at V / r0 throughout.
    """

    packed: np.ndarray
    x_tab: np.ndarray
    y_start: float
    y_step: float
    nominal_radius: float
    fields: np.ndarray
    friction: float
    shear_modulus: float
    lookup: Callable[[float, float, float], np.ndarray]
    two_point: bool = False
    wheelset_spin: bool = True


@dataclass(frozen=True)
class MultiRate:
    """Multi-rate time stepping: steps of ``factor`` times newmark.dt but for the time
    intervals ``fine`` (n, 2) [s], where some wheel is near an excitation and the run
    takes newmark.dt (see :mod:`vtirun.solver.multirate`)."""

    factor: int
    fine: np.ndarray
