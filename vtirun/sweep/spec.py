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


class RandomField(Strict):
    """A spatially correlated lognormal field of trackbed stiffness along the panel,
    one field per case (vtirun.sweep.random_field): mean (default: the base value of
    each sleeper end), coefficient of variation, correlation length of ln K,
    exponential or gaussian correlation, cess-6ft correlation, seed and samples."""

    samples: int = Field(ge=1, le=100_000, description="fields drawn: one case each")
    cov: float = Field(gt=0, le=3, description="coefficient of variation of the stiffness")
    correlation_length: float | str = Field(description="[m] correlation length of ln K, a number or '3 m'")
    correlation: Literal["exponential", "gaussian"] = Field(
        "exponential", description="exp(-d/L) or exp(-(d/L)^2) of ln K at distance d")
    side_correlation: float = Field(1.0, ge=-1, le=1, description="correlation of ln K between the cess and the "
                                    "6ft end of a sleeper")
    mean: float | str | None = Field(None, description="[N/m] mean stiffness of every end, e.g. '60 kN/mm'; "
                                     "default: the base scenario's stiffness of each end")
    seed: int = Field(0, ge=0, le=2**63 - 1)

    @model_validator(mode="after")
    def _units(self):
        from vtirun.units import to_si

        for key, unit in (("correlation_length", "m"), ("mean", "N/m")):
            value = getattr(self, key)
            if value is None:
                continue
            try:
                si = to_si(value, unit)
            except ValueError as exc:
                raise ValueError(f"{key}: {exc}") from None
            if not si > 0:
                raise ValueError(f"{key}: {value!r} must be positive")
        return self

    def si(self, key: str) -> float | None:
        """``correlation_length`` [m] or ``mean`` [N/m] in SI (None: not given)."""
        from vtirun.units import to_si

        value = getattr(self, key)
        return None if value is None else to_si(value, "m" if key == "correlation_length" else "N/m")


class Axis(Strict):
    """One swept quantity: ``path`` into the scenario (``track.pads.vertical_stiffness``,
    ``track.sleepers.mass[3]``, ``excitation[0].dip_angle``, a whole block), and its
    values as a list, a range, scale factors applied to the base value, or (path
    ``track.trackbed``) random fields of trackbed stiffness."""

    path: str = Field(min_length=1, max_length=500)
    name: str | None = Field(None, max_length=200, description="column name in tables; default the path")
    values: list[Any] | None = Field(None, min_length=1)
    range: Range | None = None
    scale: list[float] | None = Field(None, min_length=1)
    labels: list[str] | None = Field(None, description="names shown for the values (e.g. for whole blocks)")
    random_field: RandomField | None = Field(None, description="path track.trackbed: a random trackbed "
                                             "stiffness field per case")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("values", "range", "scale", "random_field") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of values, range, scale or random_field")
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
