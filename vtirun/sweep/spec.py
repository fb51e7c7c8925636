"""The sweep file: a base scenario and the axes that vary it (pydantic v2 schema)."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from vtirun.config.schema import Limits

#: longest derived expression [characters]; "min(2e-5, 4e-4 / vehicle.speed)" is 31
MAX_EXPRESSION_CHARS = 500


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Range(Strict):
    """Evenly spaced values from start to stop (inclusive): by ``step`` or ``num``.

    start/stop are numbers or quantities with units ("20 m/s"); values carry the
    unit of ``start``. ``spacing: log`` spaces them geometrically (``num`` only).
    """

    start: float | str
    stop: float | str
    step: float | str | None = None
    num: int | None = Field(None, ge=1, le=10**15)
    spacing: Literal["linear", "log"] = "linear"

    @model_validator(mode="after")
    def _one(self):
        if (self.step is None) == (self.num is None):
            raise ValueError("give exactly one of step and num")
        if self.spacing == "log" and self.num is None:
            raise ValueError("a log range needs num")
        return self


class Axis(Strict):
    """One swept quantity: ``path`` into the scenario (``track.pads.vertical_stiffness``,
    ``track.sleepers.mass[3]``, ``excitation[0].dip_angle``, a whole block), and its
    values as a list, a range, or scale factors applied to the base value."""

    path: str = Field(min_length=1, max_length=500)
    name: str | None = Field(None, max_length=200, description="column name in tables; default the path")
    values: list[Any] | None = Field(None, min_length=1)
    range: Range | None = None
    scale: list[float] | None = Field(None, min_length=1)
    labels: list[str] | None = Field(None, description="names shown for the values (e.g. for whole blocks)")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("values", "range", "scale") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of values, range or scale")
        if self.labels is not None and (self.values is None or len(self.labels) != len(self.values)):
            raise ValueError("labels go with values, one label per value")
        return self

    @property
    def label(self) -> str:
        return self.name or self.path


class Derived(Strict):
    """A value computed from others: ``expr`` is arithmetic (+ - * / ** and sqrt,
    log, exp, abs, min, max) over numbers and dotted scenario paths, in SI units."""

    path: str = Field(min_length=1, max_length=500)
    expr: str = Field(min_length=1, max_length=MAX_EXPRESSION_CHARS)


class Sweep(Strict):
    name: str = "study"
    base: str | None = Field(None, description="path of the base scenario, relative to the sweep file")
    scenario: dict[str, Any] | None = Field(None, description="the base scenario inline")
    combine: Literal["grid", "zip", "random", "lhs"] = "grid"
    samples: int | None = Field(None, ge=1, le=10**15, description="number of cases for random / lhs")
    seed: int = Field(0, ge=0, le=2**63 - 1, description="seed of random / lhs sampling, a whole number >= 0")
    axes: list[Axis] = Field(min_length=1)
    derived: list[Derived] = []
    confirm_above: int = Field(200, ge=1, le=10**15, description="more cases than this need --yes (also for --list); "
                               "checked before the sweep is expanded")
    histories: bool = Field(False, description="store the decimated histories of every case")
    limits: Limits = Field(Limits(), description="size limits: cases (the most a sweep may have, even with "
                           "--yes), list_length, yaml_values")

    @model_validator(mode="after")
    def _form(self):
        if (self.base is None) == (self.scenario is None):
            raise ValueError("give either base (a scenario file) or scenario (inline)")
        if self.combine in ("random", "lhs") and self.samples is None:
            raise ValueError(f"combine: {self.combine} needs samples")
        if self.combine in ("grid", "zip") and self.samples is not None:
            raise ValueError("samples only goes with combine: random or lhs")
        return self
