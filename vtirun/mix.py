"""A traffic mix: one VTI run per distinct vehicle type of a scenario's traffic.

Type 0 is the scenario's modelled vehicle (or its prescribed load); every traffic
item that names a vehicle of its own (vtirun.config.schema.TrafficItem.vehicle) adds
a type unless an earlier item or the modelled vehicle is the same. The other types
run as the scenario with only its vehicle replaced (same track, excitation, solver),
in parallel through the sweeps' joblib executor. How their settlement combines is
:mod:`vtirun.settlement.mix`'s rule.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from vtirun.config.schema import Scenario, Vehicle
from vtirun.errors import NumericalFailure
from vtirun.result import RunSummary


@dataclass(frozen=True)
class VehicleTypes:
    """The distinct vehicles (type 0: the modelled one, None for a prescribed load),
    their names for tables, and the type index of each traffic item."""

    vehicles: tuple[Vehicle | None, ...]
    names: tuple[str, ...]
    of_item: tuple[int, ...]

    @property
    def is_mix(self) -> bool:
        return len(self.vehicles) > 1


def _key(v: Vehicle | None) -> str:
    return json.dumps(v.model_dump(mode="python") if v is not None else None, sort_keys=True, default=str)


def vehicle_types(sc: Scenario, vehicles: list[Vehicle | None]) -> VehicleTypes:
    """The types of the scenario's traffic, given each item's vehicle (None: the modelled
    one; see vtirun.config.load.traffic_vehicles, which reads the files)."""
    items = sc.settlement.traffic if sc.settlement is not None else []
    found, names, of_item = [_key(sc.vehicle)], ["modelled"], []
    for item, v in zip(items, vehicles):
        key = _key(sc.vehicle) if v is None else _key(v)
        if key not in found:
            found.append(key)
            label = item.name or (item.vehicle if isinstance(item.vehicle, str) else f"vehicle {len(found) - 1}")
            names.append(label)
        of_item.append(found.index(key))
    # the modelled type takes the name of the first item of it that has one
    names[0] = next((it.name for it, k in zip(items, of_item) if k == 0 and it.name), names[0])
    typed = [sc.vehicle] + [next(v for v in vehicles if v is not None and _key(v) == k) for k in found[1:]]
    return VehicleTypes(tuple(typed), tuple(names), tuple(of_item))


def type_data(sc: Scenario, vehicle: Vehicle) -> dict:
    """The scenario data (SI) of one vehicle type's run: the vehicle replaced, no
    settlement block (the run only gives the VTI outputs)."""
    data = sc.model_dump(mode="python", exclude_none=True, exclude={"settlement", "vehicle", "load"})
    data["vehicle"] = vehicle.model_dump(mode="python", exclude_none=True)
    return data


def run_types(sc: Scenario, types: VehicleTypes, base_dir: str | Path, jobs: int = 1) -> list[RunSummary]:
    """Summaries of the VTI runs of types 1.. (type 0 is the scenario's own run), in
    parallel on ``jobs`` loky workers. NumericalFailure naming the type when one fails."""
    from joblib import Parallel, delayed

    todo = [(name, type_data(sc, v)) for name, v in zip(types.names[1:], types.vehicles[1:]) if v is not None]
    if not todo:
        return []
    with Parallel(n_jobs=min(jobs, len(todo)), backend="loky", inner_max_num_threads=1) as par:
        records = par(delayed(_type_run)(data, str(base_dir)) for _, data in todo)
    for (name, _), (summary, error) in zip(todo, records):
        if summary is None:
            raise NumericalFailure(f"the traffic's vehicle type {name!r} failed: {error}")
    return [summary for summary, _ in records]


def _type_run(data: dict, base_dir: str) -> tuple[RunSummary | None, str]:
    """One vehicle type's run in a worker: (its summary, "") or (None, the error); one BLAS
    thread, as the workers are the parallelism."""
    from threadpoolctl import threadpool_limits

    from vtirun.build import prepare
    from vtirun.runner import run

    try:
        with threadpool_limits(1):
            sc = Scenario.model_validate(data)
            return run(sc, prepare(sc, None, Path(base_dir))).summary(), ""
    except Exception as exc:  # noqa: BLE001 - reported with the type's name by the caller
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return None, f"{type(exc).__name__}: {msg}"


def prepared_types(sc: Scenario, types: VehicleTypes, base_dir: str | Path, file: str | None = None) -> tuple:
    """(scenario, prepared run) of each vehicle type 1.., for runs in this process (the
    long-term loop); ScenarioError naming the traffic item (in ``file``, the scenario's)
    when a type's run cannot be built."""
    from vtirun.build import prepare
    from vtirun.errors import Problem, ScenarioError

    out = []
    for t, v in enumerate(types.vehicles[1:], start=1):
        assert v is not None  # types 1.. are named vehicles
        sc_t = Scenario.model_validate(type_data(sc, v))
        try:
            out.append((sc_t, prepare(sc_t, None, Path(base_dir))))
        except ScenarioError as exc:  # say which traffic item's vehicle it is
            item = types.of_item.index(t)
            raise ScenarioError([Problem(p.file or file, ("settlement", "traffic", item, *p.path)
                                         if p.path[:1] == ("vehicle",) else p.path, None,
                                         f"with the vehicle of settlement.traffic[{item}] ({types.names[t]!r}): "
                                         f"{p.message}") for p in exc.problems]) from None
    return tuple(out)
