"""Read and validate a scenario file."""

from __future__ import annotations

import os

import pydantic

from vtirun.config.errors import from_validation_error
from vtirun.config.schema import Scenario, Vehicle
from vtirun.config.yamlsource import YamlSource, load_yaml, parse_yaml


def validate(source: YamlSource) -> Scenario:
    """Validate the data of ``source``; raises ScenarioError with one line per problem."""
    try:
        return Scenario.model_validate(source.data)
    except pydantic.ValidationError as exc:
        raise from_validation_error(exc, source, model=Scenario) from None


def load(path: str | os.PathLike) -> tuple[Scenario, YamlSource]:
    """Scenario and its source (for line numbers) from a YAML file."""
    source = load_yaml(path)
    return validate(source), source


def loads(text: str, file: str | None = None) -> tuple[Scenario, YamlSource]:
    source = parse_yaml(text, file)
    return validate(source), source


class _VehicleFile(pydantic.BaseModel):
    """A file holding a vehicle block under `vehicle:`, e.g. a scenario (its other keys ignored)."""

    model_config = pydantic.ConfigDict(extra="ignore", frozen=True)
    vehicle: Vehicle


def traffic_vehicles(sc: Scenario, base_dir: str | os.PathLike, source: YamlSource | None = None) -> list:
    """The vehicle of each item of the scenario's ``settlement.traffic`` (a Vehicle, or
    None for the modelled vehicle), reading the items that name a YAML file (relative to
    ``base_dir``): a vehicle block alone or under a ``vehicle:`` key. ScenarioError naming
    the item (and ``source``'s line) when the file cannot be read, and the file, key and
    line when its vehicle is not valid."""
    from pathlib import Path

    from vtirun.config.errors import line_of
    from vtirun.errors import Problem, ScenarioError

    out: list = []
    for j, item in enumerate(sc.settlement.traffic if sc.settlement is not None else []):
        if not isinstance(item.vehicle, str):
            out.append(item.vehicle)
            continue
        path = Path(base_dir) / item.vehicle
        key = ("settlement", "traffic", j, "vehicle")
        if not path.is_file():
            line = line_of(source, key) if source is not None else None
            raise ScenarioError([Problem(source.file if source else None, key, line,
                                         f"vehicle file {str(path)[:300]!r} does not exist")])
        vs = load_yaml(path)
        # a scenario file: only its vehicle block counts (messages keep its key path)
        model = _VehicleFile if isinstance(vs.data, dict) and "vehicle" in vs.data else Vehicle
        try:
            found = model.model_validate(vs.data)
        except pydantic.ValidationError as exc:
            raise from_validation_error(exc, vs, model=model) from None
        out.append(found.vehicle if isinstance(found, _VehicleFile) else found)
    return out
