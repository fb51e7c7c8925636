"""The metrics of a run summary an objective or a constraint can name, and their
aggregation over the operating cases. Plain functions of a RunSummary, in SI units."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from vtirun.post.cases import METRICS as CASE_METRICS
from vtirun.result import RunSummary


@dataclass(frozen=True)
class Metric:
    """A scalar of one run: ``value(summary, scenario_yaml, law)`` in ``unit`` (SI);
    ``shown``/``scale`` for tables; ``what`` for the documentation and messages."""

    value: Callable[[RunSummary, str, str | None], float]
    unit: str
    shown: str
    scale: float
    what: str


def _loaded(s: RunSummary, key: str) -> float:
    v = np.asarray(s.envelopes[key])[s.loaded_ends()]
    return float(v.max()) if v.size else np.nan


def _rail_seat(s: RunSummary, _text: str, _law: str | None) -> float:
    """Largest rail-seat (pad) force [N] of the sleepers whose both ends are in the loaded span."""
    loaded = s.loaded_ends().reshape(-1, 2).all(axis=1)
    v = np.asarray(s.pad_force_max)[loaded]
    return float(v.max()) if v.size else np.nan


def _contact(key: str) -> Callable[[RunSummary, str, str | None], float]:
    def value(s: RunSummary, _text: str, _law: str | None) -> float:
        if s.contact_summary is None:
            raise ValueError(f"needs the 3-D contact model ({key} is a 3-D contact output); the run is vertical")
        return float(np.nanmax(s.contact_summary[key]))

    return value


def _settlement(s: RunSummary, text: str, law: str | None) -> float:
    """Largest settlement [m] along the loaded span of a fresh track by ``law``: over the
    first 100 days of the case's own traffic, or the first million passes without one."""
    from vtirun.post.settlement_table import laws_and_traffic, rates

    if law is None:
        raise ValueError("the metric settlement needs a law (e.g. law: guerin)")
    uses, traffic = laws_and_traffic(text, "the case", s, [law])
    assert uses is not None  # one law was named
    r = rates(s, uses[0], traffic)["per_100_days" if traffic else "per_1e6_passes"]
    return float(np.nanmax(r)) if np.isfinite(r).any() else np.nan


def _travel(sc) -> tuple[float, float]:
    """From where to where [m] the wheels (or the load) of a scenario travel."""
    mover = sc.vehicle if sc.vehicle is not None else sc.load
    start = sc.vehicle.start if sc.vehicle is not None else mover.position
    offsets = [w.x for w in sc.vehicle.wheelsets] if sc.vehicle is not None else [0.0]
    distance = sc.solver.distance if sc.solver.distance is not None else mover.speed * (sc.solver.duration or 0.0)
    return start + min(offsets), start + max(offsets) + distance


def _static_deflection(s: RunSummary, text: str, _law: str | None) -> float:
    """Largest static rail deflection [m]: the largest static wheel load alone at each
    sleeper and mid-bay the wheels pass over, on either rail, over the static point
    stiffness of the track there (its vertical model; the other wheels' loads not added)."""
    from vtirun.build.checker import Checker
    from vtirun.build.track import build_track
    from vtirun.config import load
    from vtirun.model.receptance import static_stiffness

    sc = load.loads(text, "the case")[0]
    check = Checker(None)
    track, _ = build_track(sc.track, sc.solver.elements_per_bay, check)
    check.raise_if_any()
    x = np.asarray(track.sleeper_x)
    xs = np.sort(np.concatenate([x, (x[:-1] + x[1:]) / 2]))
    a, b = _travel(sc)
    xs = xs[(xs >= a) & (xs <= b)]
    if not xs.size:
        return np.nan
    k = min(float(static_stiffness(track, rail, xs).min()) for rail in (0, 1))
    return float(np.max(s.static_wheel_load)) / k


def _case(name: str) -> Callable[[RunSummary, str, str | None], float]:
    return lambda s, _text, _law: float(CASE_METRICS[name][0](s))


def _envelope(key: str) -> Callable[[RunSummary, str, str | None], float]:
    return lambda s, _text, _law: _loaded(s, key)


METRICS: dict[str, Metric] = {
    "P1": Metric(_case("P1"), "N", "kN", 1e-3, "largest P1 of any wheel and event (unfiltered contact force)"),
    "P2": Metric(_case("P2"), "N", "kN", 1e-3, "largest P2 of any wheel and event (filtered contact force)"),
    "max_force": Metric(_case("max_force"), "N", "kN", 1e-3, "largest contact force of any wheel"),
    "max_ballast_force": Metric(_envelope("max_ballast_force"), "N", "kN", 1e-3,
                                "largest ballast force of a sleeper end in the loaded span"),
    "max_ballast_energy": Metric(_envelope("max_ballast_energy"), "J", "J", 1.0,
                                 "largest ballast energy of a sleeper end in the loaded span"),
    "dissipated_energy": Metric(_envelope("dissipated_energy"), "J", "J", 1.0,
                                "largest energy dissipated in the trackbed at a sleeper end in the loaded span"),
    "max_ballast_power": Metric(_envelope("max_ballast_power"), "W", "W", 1.0,
                                "largest ballast power of a sleeper end in the loaded span"),
    "max_displacement": Metric(_envelope("max_displacement"), "m", "mm", 1e3,
                               "largest sleeper-end displacement in the loaded span"),
    "max_acceleration": Metric(_envelope("max_acceleration"), "m/s^2", "m/s^2", 1.0,
                               "largest sleeper-end acceleration in the loaded span"),
    "static_deflection": Metric(_static_deflection, "m", "mm", 1e3, "largest static rail deflection under the "
                                "largest static wheel load alone, at the sleepers and mid-bays the wheels pass over"),
    "rail_seat_force": Metric(_rail_seat, "N", "kN", 1e-3, "largest rail-seat (pad) force in the loaded span"),
    "settlement": Metric(_settlement, "m", "mm", 1e3, "largest settlement along the loaded span by the named law "
                         "(over 100 days of the case's traffic, or 1e6 passes without one)"),
    "t_gamma": Metric(_contact("max_t_gamma"), "N", "N", 1.0, "largest T-gamma (3-D contact)"),
    "rcf_damage": Metric(_contact("max_rcf_damage"), "1", "1", 1.0, "largest RCF damage index (3-D contact)"),
    "fatigue_index": Metric(_contact("max_fatigue_index"), "1", "1", 1.0, "largest surface fatigue index (3-D)"),
    "peak_pressure": Metric(_contact("max_peak_pressure"), "Pa", "MPa", 1e-6, "largest contact pressure (3-D)"),
}


def aggregate(values: list[float], weights: list[float], how: str) -> float:
    """The metric over the operating cases: ``max``, or the weighted ``mean``; NaN if any is NaN."""
    v = np.asarray(values, float)
    if not np.isfinite(v).all():
        return np.nan
    if how == "max":
        return float(v.max())
    w = np.asarray(weights, float)
    return float(np.dot(v, w) / w.sum())
