"""Scenario -> vehicle model, the prescribed load that stands in for one, and the
Hertz constants and static wheel loads of the wheel-rail contact."""

from __future__ import annotations

import math

import numpy as np

from vtirun.build.checker import Checker
from vtirun.build.track import RAIL
from vtirun.config import schema
from vtirun.contact import hertz
from vtirun.model import vehicle


def _lateral_suspension(s: schema.Suspension) -> vehicle.Lateral:
    return vehicle.Lateral(s.lateral_stiffness, s.lateral_damping, s.longitudinal_stiffness, s.longitudinal_damping)


def build_vehicle(v: schema.Vehicle, check: Checker, lateral: bool = False) -> vehicle.VehicleModel:
    ws = [vehicle.Wheelset(w.x, w.mass, w.roll_inertia, v.contact_half_span, w.yaw_inertia, w.pitch_inertia) for w in v.wheelsets]
    bogies = [vehicle.Bogie(b.x, b.mass, b.roll_inertia, b.pitch_inertia, tuple(b.wheelsets),
                            b.primary.stiffness, b.primary.damping, b.primary.half_span, b.yaw_inertia,
                            _lateral_suspension(b.primary)) for b in v.bogies]
    body = None
    if v.car_body is not None:
        c = v.car_body
        body = vehicle.CarBody(c.mass, c.roll_inertia, c.pitch_inertia, c.secondary.stiffness,
                               c.secondary.damping, c.secondary.half_span, c.yaw_inertia,
                               _lateral_suspension(c.secondary))
    try:
        vm = vehicle.assemble(ws, bogies, body, None if body else v.axle_load, lateral=lateral)
    except ValueError as exc:
        check.add(("vehicle",), str(exc))
        check.raise_if_any()
    if body is not None and v.axle_load is not None:
        worst = np.max(np.abs(vm.axle_loads / v.axle_load - 1))
        if worst > 0.05:
            check.add(("vehicle", "axle_load"),
                      f"the masses give static axle loads of {np.round(vm.axle_loads / 1e3, 1).tolist()} kN, "
                      f"more than 5% from the {v.axle_load / 1e3:.1f} kN given")
    return vm


def placeholder_vehicle(load: schema.ExternalLoad) -> vehicle.VehicleModel:
    """A one-DOF stand-in carrying the applied loads' positions (no mass on the track)."""
    rails_ = np.array([RAIL[r] for r in load.rails], np.int64)
    nw = rails_.size
    nominal = load.static * nw  # the tonnage a load carries is its static part
    return vehicle.VehicleModel(("load.z",), np.eye(1), np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1),
                                np.zeros((nw, 1)), np.zeros(nw), rails_, np.zeros(nw, np.int64),
                                np.array([nominal]))


def applied_forces(load: schema.ExternalLoad, n_w: int):
    """t (n,) [s] -> forces (n, n_w) [N] of the external load."""
    omega = 2 * math.pi * load.frequency
    t_peak = None if load.peak_at is None else (load.peak_at - load.position) / load.speed

    def forces(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        wave = np.sin(omega * t) if t_peak is None else np.cos(omega * (t - t_peak))
        return np.repeat((load.static + load.amplitude * wave)[:, None], n_w, axis=1)

    return forces


def wheel_contact(sc: schema.Scenario, tm, base, vm, check: Checker) -> tuple[np.ndarray, np.ndarray]:
    """Hertz constants (n_w,) and static wheel loads (n_w,); checks the time step
    against the contact frequency."""
    v, sv = sc.vehicle, sc.solver
    assert v is not None
    try:
        tread = math.inf if v.wheel_transverse_radius is None else v.wheel_transverse_radius
        contact = hertz.wheel_rail_contact(v.wheel_radius, base.head_radius, tread,
                                           e=sc.contact.young, nu=sc.contact.poisson)
    except ValueError as exc:
        check.add(("vehicle", "wheel_transverse_radius"), f"no Hertz contact with this geometry: {exc}")
        check.raise_if_any()
    wheel_load = vm.axle_loads[vm.wheel_set] / 2.0
    if not float(np.min(wheel_load)) > 0.0:  # an axle load within rounding of the modelled weight
        check.add(("vehicle", "axle_load"), f"the static wheel load comes out {float(np.min(wheel_load)):.3g} N: "
                  "the axle load must exceed the weight of the modelled masses by a real margin")
        check.raise_if_any()
    # the fastest mode the contact excites: the Hertz spring between the wheel and
    # the smallest rail mass the mesh resolves (one element)
    m_rail = float(np.min(tm.sections.mass * tm.element_length[None, :]))
    m_wheel = float(np.min([w.mass for w in v.wheelsets])) / 2.0
    k_lin = contact.linear_stiffness(float(np.max(wheel_load)))
    f_contact = math.sqrt(k_lin * (1 / m_wheel + 1 / m_rail)) / (2 * math.pi)
    dt_max = 1.0 / (10.0 * f_contact) if f_contact > 0.0 else math.inf
    if sv.time_step > dt_max:
        check.add(("solver", "time_step"),
                  f"{sv.time_step:.3g} s is too coarse for the wheel-rail contact: its frequency is about "
                  f"{f_contact:.0f} Hz, so the time step must be at most {dt_max:.3g} s (10 steps per period)")
    return np.full(vm.n_wheels, contact.constant), wheel_load
