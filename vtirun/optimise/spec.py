"""The optimisation study file: a base scenario, design variables, operating cases,
objectives and constraints, and the sampler (pydantic v2 schema, strict as the sweep's)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

#: most design variables, operating cases, objectives and constraints of one study
MAX_ITEMS = 50
#: most trials of one study (each costs a run per operating case)
MAX_TRIALS = 10_000


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Bounds(Strict):
    """A continuous (or stepped) interval from ``start`` to ``stop``: numbers or quantities
    with units ("50 kN/mm"); values carry the unit of ``start``. ``spacing: log`` samples
    the logarithm uniformly; ``step`` makes it discrete (linear spacing only)."""

    start: float | str
    stop: float | str
    spacing: Literal["linear", "log"] = "linear"
    step: float | str | None = None

    @model_validator(mode="after")
    def _form(self):
        if self.spacing == "log" and self.step is not None:
            raise ValueError("a log range has no step")
        return self


class Variable(Strict):
    """One design variable: ``path`` into the scenario as for a sweep axis
    (``track.pads.vertical_stiffness``, ``track.sleepers.mass[3]``), and either a
    ``range`` (``integer: true`` for whole numbers) or a choice among ``values``."""

    path: str = Field(min_length=1, max_length=500)
    name: str | None = Field(None, min_length=1, max_length=200, description="column name in tables; default the path")
    range: Bounds | None = None
    integer: bool = Field(False, description="whole numbers only (a range in a unit-less or unit-given count)")
    values: list[Any] | None = Field(None, min_length=1, max_length=1000, description="a choice among these values")
    labels: list[str] | None = Field(None, description="names shown for the values (e.g. for whole blocks)")

    @model_validator(mode="after")
    def _one(self):
        if (self.range is None) == (self.values is None):
            raise ValueError("give exactly one of range or values")
        if self.integer and self.range is None:
            raise ValueError("integer goes with range")
        if self.labels is not None and (self.values is None or len(self.labels) != len(self.values)):
            raise ValueError("labels go with values, one label per value")
        return self

    @property
    def label(self) -> str:
        return self.name or self.path


class OperatingCase(Strict):
    """A named set of scenario overrides (dotted path: value) on which every design is
    run, e.g. {vehicle.speed: 33 m/s}; ``weight`` for weighted-mean objectives."""

    name: str = Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_.+-]+$")
    weight: float = Field(1.0, gt=0, description="[1] weight in a weighted-mean objective")
    set: dict[str, Any] = Field({}, description="scenario path -> value, as for a sweep axis's values")


class Objective(Strict):
    """A named metric of a run summary (see vtirun.optimise.metrics.METRICS), aggregated
    over the operating cases (``max`` or the weighted ``mean``), minimised or maximised."""

    metric: str = Field(min_length=1, max_length=100)
    name: str | None = Field(None, min_length=1, max_length=100, description="column name; default the metric")
    law: str | None = Field(None, max_length=100, description="settlement law, for the metric settlement")
    over_cases: Literal["max", "mean"] = Field("max", description="max, or the weighted mean over the operating cases")
    direction: Literal["minimise", "maximise"] = "minimise"

    @property
    def label(self) -> str:
        return self.name or (f"{self.metric}:{self.law}" if self.law else self.metric)


class Constraint(Strict):
    """A bound on a metric (aggregated over the cases like an objective) or on an
    expression over the design variables (their names, in SI) and scenario paths:
    ``max`` and/or ``min``, numbers or quantities in the metric's unit."""

    name: str | None = Field(None, min_length=1, max_length=100)
    metric: str | None = Field(None, min_length=1, max_length=100)
    law: str | None = Field(None, max_length=100)
    over_cases: Literal["max", "mean"] = "max"
    expr: str | None = Field(None, min_length=1, max_length=500)
    max: float | str | None = None
    min: float | str | None = None

    @model_validator(mode="after")
    def _form(self):
        if (self.metric is None) == (self.expr is None):
            raise ValueError("give exactly one of metric or expr")
        if self.max is None and self.min is None:
            raise ValueError("give max, min or both")
        return self

    @property
    def label(self) -> str:
        return self.name or self.metric or str(self.expr)


class Sampler(Strict):
    """The optuna sampler: ``tpe`` (Bayesian, the default), ``cmaes`` (continuous
    variables, one objective), ``nsga2`` (Pareto fronts) or ``random``."""

    kind: Literal["tpe", "cmaes", "nsga2", "random"] = "tpe"
    startup_trials: int = Field(10, ge=1, le=MAX_TRIALS, description="TPE: random trials before the model")
    population: int = Field(20, ge=2, le=MAX_TRIALS, description="NSGA-II: designs per generation")


class Study(Strict):
    name: str = "optimisation"
    base: str | None = Field(None, description="path of the base scenario, relative to the study file")
    scenario: dict[str, Any] | None = Field(None, description="the base scenario inline")
    variables: list[Variable] = Field(min_length=1, max_length=MAX_ITEMS)
    cases: list[OperatingCase] = Field([OperatingCase(name="base")], min_length=1, max_length=MAX_ITEMS,
                                       description="the operating cases every design runs on; default the base alone")
    objectives: list[Objective] = Field(min_length=1, max_length=MAX_ITEMS)
    constraints: list[Constraint] = Field([], max_length=MAX_ITEMS)
    sampler: Sampler = Sampler()
    trials: int = Field(ge=1, le=MAX_TRIALS, description="number of designs to evaluate")
    batch: int = Field(4, ge=1, le=1000, description="designs asked for at once and run in parallel; the "
                       "result depends on it (not on -j)")
    seed: int = Field(0, ge=0, le=2**31 - 1, description="seed of the sampler, a whole number >= 0")

    @model_validator(mode="after")
    def _form(self):
        if (self.base is None) == (self.scenario is None):
            raise ValueError("give either base (a scenario file) or scenario (inline)")
        return self


def stored_study(text: str | bytes, name: str) -> Study:
    """The study of an optimisation file, from the study text it keeps (InputError if that
    no longer reads, e.g. a file of another version)."""
    import pydantic
    import yaml

    from vtirun.errors import InputError

    try:
        return Study.model_validate(yaml.safe_load(text.decode() if isinstance(text, bytes) else text))
    except (yaml.YAMLError, pydantic.ValidationError, TypeError, UnicodeDecodeError):
        raise InputError(f"{name}: the study text stored in the file no longer reads as an optimisation study "
                         "(another vtirun version?); run `vtirun optimise` into a new file") from None
