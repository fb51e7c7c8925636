"""The scenario file: a pydantic v2 schema of one vehicle-track run.

Every quantity may be a plain number in SI units or a string with units
("150 kN/mm", "80 km/h", "24 t", "0.71 m"); it is stored as a float in the SI
unit named in brackets in its description. Models are frozen and refuse
unknown keys. Cross-field checks that need the assembled model (the vehicle
must start on the track, the time step must resolve the contact) live in
:mod:`vtirun.build`.
"""

from __future__ import annotations

import contextvars
import math
import numbers
from collections.abc import Mapping
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationInfo,
    field_validator,
    model_validator,
)

from vtirun import limits as _limits
from vtirun.units import FORCE_OR_MASS, Q, excerpt


class Strict(BaseModel):
    # allow_inf_nan: a plain float field (gamma, tolerance, traffic) refuses NaN and inf
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


# The limits of the scenario being validated (set by Scenario's wrap validator from
# its raw `limits:` block), so that nested models check sizes against them.
_CURRENT_LIMITS: contextvars.ContextVar[dict | None] = contextvars.ContextVar("vtirun_limits", default=None)


def current_limits() -> dict:
    """The effective limits (vtirun.limits) of the scenario being validated."""
    return _CURRENT_LIMITS.get() or _limits.resolve()


#: largest whole number a count or index may be (larger ones cannot even be shown as a float)
BIG_INT = 10**15


def _over(name: str, count: int, what: str) -> str | None:
    """A message if ``count`` exceeds the limit ``name``, else None."""
    limit = current_limits()[name]
    if count > limit:
        return (f"{float(count):.4g} {what} is more than the limit of {limit:.4g} ({_limits.how_to_raise(name)})")
    return None


class Limits(Strict):
    """Size limits of this file (see vtirun.limits and the README's "Input limits"):
    each raises (or lowers) the default, or the value of the VTIRUN_LIMITS environment variable."""

    list_length: int | None = Field(None, ge=1, le=BIG_INT, description="items in any one list")
    yaml_values: int | None = Field(None, ge=1, le=BIG_INT, description="values in the YAML document, aliases expanded")
    file_mb: float | None = Field(None, gt=0, le=1e6, description="[MB] size of a data file the scenario names")
    sleepers: int | None = Field(None, ge=1, le=BIG_INT)
    wheelsets: int | None = Field(None, ge=1, le=BIG_INT)
    dofs: int | None = Field(None, ge=1, le=BIG_INT, description="degrees of freedom of the track model")
    steps: int | None = Field(None, ge=1, le=BIG_INT, description="time steps of a run")
    history_values: int | None = Field(None, ge=1, le=BIG_INT, description="values of each stored sleeper-end history")
    table_points: int | None = Field(None, ge=1, le=BIG_INT, description="points of the 3-D contact table")
    slices: int | None = Field(None, ge=1, le=BIG_INT, description="slices of a crossing, measured or designed")
    frequencies: int | None = Field(None, ge=1, le=BIG_INT, description="frequencies of a receptance curve")
    cases: int | None = Field(None, ge=1, le=BIG_INT, description="cases of a sweep, even with --yes")


def _walk_sizes(data: Any, limits: dict) -> None:
    """Refuse data (given from Python, or substituted by a sweep) with a list longer
    than list_length or more than yaml_values values: a YAML file is checked so
    already, with lines, as it is read (vtirun.config.yamlsource)."""
    count = 0
    stack: list[tuple[tuple[Any, ...], Any]] = [((), data)]
    while stack:
        path, node = stack.pop()
        count += 1
        if count > limits["yaml_values"]:
            raise ValueError(f"the scenario holds more than {limits['yaml_values']:.4g} values "
                             f"({_limits.how_to_raise('yaml_values')})")
        if len(path) > limits["yaml_depth"]:
            raise ValueError(f"the scenario nests deeper than {limits['yaml_depth']:.4g} levels")
        if isinstance(node, (list, tuple)):
            if len(node) > limits["list_length"]:
                where = ".".join(map(str, path))[:80] or "(top level)"
                raise ValueError(f"{where}: a list of {len(node)} items is longer than the limit of "
                                 f"{limits['list_length']:.4g} ({_limits.how_to_raise('list_length')})")
            stack.extend((path + (i,), v) for i, v in enumerate(node))
        elif isinstance(node, Mapping):
            stack.extend((path + (k,), v) for k, v in node.items())


def _finite_data(value):
    """Refuse NaN and inf anywhere in free-form data (law coefficients)."""
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, numbers.Real) and not isinstance(v, bool) and not math.isfinite(float(v)):
            raise ValueError(f"{v!r} is not a finite number")
        if isinstance(v, Mapping):
            stack.extend(v.values())
        elif isinstance(v, (list, tuple)):
            stack.extend(v)
    return value


def _shorthand(value):
    """A scalar means a constant, a list one value per sleeper, else a mapping."""
    if isinstance(value, (int, float, str)) and not isinstance(value, bool):
        return {"value": value}
    if isinstance(value, list):
        return {"per_sleeper": value}
    return value


def along_track(unit: str, description: str, allow_zero: bool = False):
    """A quantity that may vary along the track: a constant, one value per sleeper,
    or a piecewise-linear table over x (held constant beyond its ends)."""
    low = {"ge": 0} if allow_zero else {"gt": 0}

    class Table(Strict):
        x: list[Q("m")] = Field(min_length=2, description="[m] stations, increasing")
        value: list[Q(unit, **low)] = Field(min_length=2, description=f"[{unit}] {description}")

        @model_validator(mode="after")
        def _check(self):
            if len(self.x) != len(self.value):
                raise ValueError(f"table has {len(self.x)} x values but {len(self.value)} values")
            if any(b <= a for a, b in zip(self.x, self.x[1:])):
                raise ValueError("table x values must increase strictly")
            return self

    class AlongTrack(Strict):
        value: Q(unit, description=description, **low) | None = None
        per_sleeper: list[Q(unit, **low)] | None = None
        table: Table | None = None

        @model_validator(mode="after")
        def _one(self):
            given = [k for k in ("value", "per_sleeper", "table") if getattr(self, k) is not None]
            if len(given) != 1:
                raise ValueError("give exactly one of a value, a list per sleeper, or a table")
            return self

    # the JSON Schema (vtirun schema) shows the shorthands the validator accepts
    constant = Q(unit, description=description, **low)
    return Annotated[AlongTrack, BeforeValidator(_shorthand, json_schema_input_type=constant | list[constant] | AlongTrack)]


Stiffness = along_track("N/m", "stiffness")
Viscous = along_track("N*s/m", "viscous damping", allow_zero=True)
BaseplateMass = along_track("kg", "baseplate mass")
RollInertia = along_track("kg*m^2", "roll inertia")


class LossFactor(Strict):
    """Hysteretic damping as an equivalent viscous constant c = eta * k / (2 pi f_ref)."""

    loss_factor: Q("1", gt=0, description="loss factor eta")
    frequency: Q("Hz", gt=0, description="reference frequency at which c matches eta")


class ViscousDamping(Strict):
    viscous: Viscous


def _damping_kind(value):
    # tags must not equal a key of the data, or error paths would keep them
    if isinstance(value, dict):
        return "viscous-form" if "viscous" in value else "loss-factor-form"
    return "viscous-form" if isinstance(value, ViscousDamping) else "loss-factor-form"


Damping = Annotated[
    Annotated[ViscousDamping, Tag("viscous-form")] | Annotated[LossFactor, Tag("loss-factor-form")],
    Discriminator(_damping_kind),
]


class RailProperties(Strict):
    """A rail section: a built-in type, optionally with some properties overridden."""

    type: Literal["56E1", "60E1", "54E1"] | None = None
    mass: Q("kg/m", gt=0) | None = None
    area: Q("m^2", gt=0) | None = None
    i_vertical: Q("m^4", gt=0, description="second moment for vertical bending") | None = None
    i_lateral: Q("m^4", gt=0, description="second moment for lateral bending") | None = None
    shear_factor: Q("1", gt=0, le=1, description="Timoshenko shear coefficient") | None = None
    e: Q("Pa", gt=0, description="Young's modulus") | None = None
    g: Q("Pa", gt=0, description="shear modulus") | None = None
    head_radius: Q("m", gt=0, description="transverse crown radius of the rail head") | None = None

    @model_validator(mode="after")
    def _complete(self):
        if self.type is None:
            missing = [k for k in ("mass", "area", "i_vertical", "i_lateral") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"without a rail type, give {', '.join(missing)}")
        return self


class Station(Strict):
    """Section properties at one position; omitted ones are those of the base rail."""

    x: Q("m")
    mass: Q("kg/m", gt=0) | None = None
    area: Q("m^2", gt=0) | None = None
    i_vertical: Q("m^4", gt=0) | None = None
    i_lateral: Q("m^4", gt=0) | None = None
    shear_factor: Q("1", gt=0, le=1) | None = None


class SectionTable(Strict):
    """Section properties varying along one rail (e.g. through a crossing)."""

    rail: Literal["left", "right", "both"]
    stations: list[Station] = Field(min_length=2)

    @model_validator(mode="after")
    def _increasing(self):
        xs = [s.x for s in self.stations]
        if any(b <= a for a, b in zip(xs, xs[1:])):
            raise ValueError("station x values must increase strictly")
        return self


class BeamSection(Strict):
    """Bearer material and section; defaults: the concrete bearer of Table 6.1."""

    e: Q("Pa", gt=0) = 43e9
    g: Q("Pa", gt=0) = 18.7e9
    shear_factor: Q("1", gt=0, le=1) = 0.84
    width: Q("m", gt=0) = 0.295
    height: Q("m", gt=0) = 0.165
    i: Q("m^4", gt=0, description="second moment for vertical bending") = 1.104e-4


def _pattern(value):
    from vtirun.model.patterns import PATTERNS

    if isinstance(value, str) and value not in PATTERNS:
        raise ValueError(f"unknown support pattern {value!r} (known: {', '.join(PATTERNS)}, or five multipliers)")
    if isinstance(value, list) and (len(value) != 5 or min(value) < 0 or max(value) <= 0):
        raise ValueError("a support pattern is five multipliers >= 0 (cess end, cess seat, centre, 6ft seat, "
                         "6ft end), at least one > 0")
    return value


Pattern = Annotated[str | list[float], AfterValidator(_pattern)]
BearerModel = Literal["rigid", "semi-flexible", "flexible"]


class AdjacentTrack(Strict):
    """The part of a long bearer under the adjacent track, as springs at the bearer's
    6ft end (Fig. 6.13): vertical = the sum of the adjacent track's end stiffnesses,
    roll = sum of k_i d_i^2 over its supports at distances d_i from the joint."""

    vertical_stiffness: Q("N/m", ge=0) | list[Q("N/m", ge=0)] = 0.0
    roll_stiffness: Q("N*m", ge=0) | list[Q("N*m", ge=0)] = 0.0


#: closest sleeper centres [m] (bearers of a crossing panel: about 0.6 m; a sleeper is ~0.25 m wide)
MIN_SLEEPER_SPACING = 0.05


class Sleepers(Strict):
    """Sleepers and bearers: uniform spacing or explicit positions; per-sleeper
    values as a scalar or a list (long bearers may differ)."""

    spacing: Q("m", gt=0) | None = None
    count: int | None = Field(None, ge=3, le=BIG_INT)
    first: Q("m") = 0.0
    positions: list[Q("m")] | None = None
    mass: Q("kg", gt=0) | list[Q("kg", gt=0)]
    length: Q("m", gt=0) | list[Q("m", gt=0)] = 2.5
    roll_inertia: Q("kg*m^2", gt=0) | list[Q("kg*m^2", gt=0)] | None = Field(
        None, description="[kg*m^2] default: mass * length^2 / 12 (uniform beam)")
    support_offset: Q("m", gt=0) | list[Q("m", gt=0)] | None = Field(
        None, description="[m] lateral distance of each end's trackbed spring from the track "
        "centre; default length / sqrt(12), which gives the vertical and roll stiffness of a "
        "uniformly supported rigid sleeper")
    model: BearerModel | list[BearerModel] = Field(
        "rigid", description="rigid; semi-flexible: a four-element beam on five springs (§6.5); flexible: a "
        "beam of `elements` elements on a spring at every node (§6.2.1)")
    elements: int = Field(12, ge=4, le=200, description="beam elements of a flexible bearer")
    section: BeamSection = BeamSection()
    six_foot_overhang: Q("m", gt=0) | list[Q("m", gt=0)] | None = Field(
        None, description="[m] beam bearers: length beyond the 6ft rail seat; default: centred on the track")
    pattern: Pattern | list[Pattern] = Field(
        "constant", description="beam bearers: transverse distribution of each end's trackbed (Fig. 6.8)")
    adjacent_track: AdjacentTrack | None = None

    @model_validator(mode="after")
    def _layout(self):
        if self.positions is None:
            if self.spacing is None or self.count is None:
                raise ValueError("give either positions, or spacing and count")
        else:
            if self.spacing is not None or self.count is not None:
                raise ValueError("give either positions, or spacing and count, not both")
            if len(self.positions) < 3:
                raise ValueError("at least 3 sleepers are needed")
            if any(b <= a for a, b in zip(self.positions, self.positions[1:])):
                raise ValueError("sleeper positions must increase strictly")
        too_many = _over("sleepers", self.count if self.positions is None else len(self.positions), "sleepers")
        if too_many:
            raise ValueError(too_many)
        closest = self.spacing if self.positions is None else min(b - a for a, b in zip(self.positions,
                                                                                       self.positions[1:]))
        if closest < MIN_SLEEPER_SPACING:
            raise ValueError(f"sleepers {closest:.3g} m apart: a sleeper is wider than that (at least "
                             f"{MIN_SLEEPER_SPACING:g} m between centres)")
        return self


class Pads(Strict):
    """The rail pads: between the rail and the sleeper's rail seat (direct fixing) or,
    where track.baseplates puts one, the baseplate (indirect fixing)."""

    vertical_stiffness: Q("N/m", gt=0)
    lateral_stiffness: Q("N/m", gt=0) | None = Field(None, description="needed by the profile contact")
    damping: Damping
    lateral_damping: Q("N*s/m", ge=0) = 0.0


class BaseplatePad(Strict):
    """The resilient pad between a baseplate and the sleeper's rail seat."""

    vertical_stiffness: Stiffness
    damping: Damping
    lateral_stiffness: Stiffness | None = Field(None, description="needed by the profile contact")
    lateral_damping: Viscous = Field(0.0, validate_default=True)  # validated: the shorthand 0.0 becomes a value


class Baseplates(Strict):
    """Indirect fixing: rail -> rail pad (track.pads) -> baseplate -> baseplate pad ->
    sleeper or bearer, at the rail seats of the listed sleepers (default: all); the
    other seats keep the direct fixing. The baseplate is a rigid body: it bounces,
    rolls with the seat's roll (and moves sideways in the 3-D model). Its pad lies
    evenly over ``width``, so its roll stiffness is vertical_stiffness * width^2 / 12."""

    mass: BaseplateMass
    roll_inertia: RollInertia | None = Field(None, description="[kg*m^2] default: mass * width^2 / 12 (a thin plate)")
    width: Q("m", gt=0, description="across the track, over which the baseplate pad carries it") = 0.35
    pad: BaseplatePad
    sleepers: list[Annotated[int, Field(ge=0, le=BIG_INT)]] | None = Field(
        None, description="indices of the sleepers with baseplates, 0 at the first sleeper; default: all")
    rails: list[Literal["left", "right"]] = Field(["left", "right"], min_length=1)

    @model_validator(mode="after")
    def _distinct(self):
        if self.sleepers is not None and len(set(self.sleepers)) != len(self.sleepers):
            twice = sorted({s for s in self.sleepers if self.sleepers.count(s) > 1})
            raise ValueError(f"sleeper {twice[0]} is listed twice")
        if len(set(self.rails)) != len(self.rails):
            raise ValueError("a rail is listed twice")
        return self


class LateralTrackbed(Strict):
    """Lateral spring-damper between each sleeper and the ground (both ends together)."""

    stiffness: Stiffness
    damping: Viscous = Field(0.0, validate_default=True)  # validated: the shorthand 0.0 becomes a value


class TrackbedSide(Strict):
    stiffness: Stiffness
    damping: Damping


class Void(Strict):
    """A hanging sleeper end: a gap [m] between it and the ballast at rest."""

    sleeper: int = Field(ge=0, le=BIG_INT, description="sleeper index, 0 at the first sleeper")
    side: Literal["cess", "six_foot", "both"] = "both"
    gap: Q("m", ge=0)


class Trackbed(Strict):
    """Trackbed spring-dampers per sleeper end; ``both`` sets cess and 6ft together.
    ``tensionless``: the trackbed only pushes (a sleeper may lift off); ``voids``:
    sleeper ends over a gap."""

    both: TrackbedSide | None = None
    cess: TrackbedSide | None = None
    six_foot: TrackbedSide | None = None
    tensionless: bool = False
    voids: list[Void] = []
    lateral: LateralTrackbed | None = Field(None, description="needed by the profile contact")
    usp: Stiffness | None = Field(
        None, description="[N/m per sleeper end] under-sleeper pad in series with each end's trackbed spring; the "
                          "trackbed's damping then applies to the combined spring (a loss factor is of the total "
                          "stiffness, as in thesis Table 6.9)")

    @model_validator(mode="after")
    def _sides(self):
        if self.both is not None and (self.cess is not None or self.six_foot is not None):
            raise ValueError("give either 'both' or 'cess' and 'six_foot'")
        if self.both is None and (self.cess is None or self.six_foot is None):
            raise ValueError("give 'both', or 'cess' and 'six_foot'")
        return self


class RailDamping(Strict):
    """Rayleigh damping of the rails, C = alpha M + beta K (Eq. 5.12), given directly
    or as damping ratios at two frequencies (Eq. 5.13)."""

    alpha: Q("1/s", ge=0) | None = None
    beta: Q("s", ge=0) | None = None
    ratios: tuple[Q("1", ge=0), Q("1", ge=0)] | None = None
    frequencies: tuple[Q("Hz", gt=0), Q("Hz", gt=0)] | None = None

    @model_validator(mode="after")
    def _form(self):
        direct = self.alpha is not None or self.beta is not None
        modal = self.ratios is not None or self.frequencies is not None
        if direct == modal:
            raise ValueError("give alpha and beta, or ratios and frequencies")
        if modal and (self.ratios is None or self.frequencies is None):
            raise ValueError("ratios and frequencies go together")
        if modal and self.frequencies[0] == self.frequencies[1]:
            raise ValueError("the two frequencies must differ")
        if modal and min(self.coefficients()) < 0:
            alpha, beta = self.coefficients()
            raise ValueError(f"these ratios give a negative Rayleigh coefficient (alpha = {alpha:.3g} 1/s, "
                             f"beta = {beta:.3g} s), i.e. negative damping at some frequencies")
        return self

    def coefficients(self) -> tuple[float, float]:
        """(alpha [1/s], beta [s])."""
        if self.ratios is None:
            return (self.alpha or 0.0, self.beta or 0.0)
        assert self.frequencies is not None  # the validator gives ratios and frequencies together
        w1, w2 = (2 * math.pi * f for f in self.frequencies)
        z1, z2 = self.ratios
        beta = 2 * (z2 * w2 - z1 * w1) / (w2**2 - w1**2)
        return (2 * z1 * w1 - beta * w1**2, beta)


class Track(Strict):
    rail: RailProperties
    rail_sections: list[SectionTable] = []
    gauge: Q("m", gt=0, description="lateral distance between the rail seats") = 1.5
    six_foot_side: Literal["left", "right"] = "right"
    sleepers: Sleepers
    pads: Pads
    baseplates: Baseplates | None = Field(None, description="indirect fixing; omitted: direct fixing (the rail pad "
                                          "on the sleeper's rail seat)")
    trackbed: Trackbed
    rail_damping: RailDamping | None = None
    boundary: Literal["free", "pinned", "clamped"] = "free"


class Wheelset(Strict):
    x: Q("m", description="axle position relative to the vehicle reference, forward positive")
    mass: Q("kg", gt=0, description="unsprung mass")
    roll_inertia: Q("kg*m^2", gt=0) = 700.0
    yaw_inertia: Q("kg*m^2", gt=0) = 700.0
    pitch_inertia: Q("kg*m^2", gt=0, description="about the axle; profile contact with contact.wheelset_spin "
                     "(thesis §5.4.1: 112 kg*m^2)") = 112.0
    lateral_start: Q("m", description="profile contact: lateral displacement at t = 0 (right positive); "
                      "within the contact table's +- contact.lateral_range", limit=1.0) = 0.0


class Suspension(Strict):
    stiffness: Q("N/m", gt=0, description="per side (axle box or air spring)")
    damping: Q("N*s/m", ge=0) = 0.0
    half_span: Q("m", gt=0, description="lateral distance of each side from the centre") = 1.0
    lateral_stiffness: Q("N/m", ge=0, description="per side; profile contact only") = 0.0
    lateral_damping: Q("N*s/m", ge=0) = 0.0
    longitudinal_stiffness: Q("N/m", ge=0, description="per side, at half_span: the yaw stiffness") = 0.0
    longitudinal_damping: Q("N*s/m", ge=0) = 0.0


class Bogie(Strict):
    x: Q("m", description="bogie centre relative to the vehicle reference")
    mass: Q("kg", gt=0)
    roll_inertia: Q("kg*m^2", gt=0) = 1500.0
    pitch_inertia: Q("kg*m^2", gt=0) = 2000.0
    yaw_inertia: Q("kg*m^2", gt=0) = 2000.0
    wheelsets: list[Annotated[int, Field(ge=-BIG_INT, le=BIG_INT)]] = Field(min_length=1)
    primary: Suspension


class CarBody(Strict):
    mass: Q("kg", gt=0, description="mass carried by the modelled bogies (half a car body on one bogie)")
    roll_inertia: Q("kg*m^2", gt=0) = 30000.0
    pitch_inertia: Q("kg*m^2", gt=0) = 1.0e6
    yaw_inertia: Q("kg*m^2", gt=0) = 1.0e6
    secondary: Suspension


class Vehicle(Strict):
    speed: Q("m/s", gt=0)
    start: Q("m", description="position of the vehicle reference at t = 0")
    axle_load: Q(FORCE_OR_MASS, gt=0, description="static axle load; a mass is taken as its weight") | None = None
    wheel_radius: Q("m", gt=0) = 0.46
    wheel_transverse_radius: Q("m", description="transverse tread radius; omit for a straight (conical) tread") | None = None
    contact_half_span: Q("m", gt=0, description="lateral distance of each contact point from the wheelset centre") = 0.75
    wheelsets: list[Wheelset] = Field(min_length=1)
    bogies: list[Bogie] = []
    car_body: CarBody | None = None

    @model_validator(mode="after")
    def _topology(self):
        n = len(self.wheelsets)
        too_many = _over("wheelsets", n, "wheelsets")
        if too_many:
            raise ValueError(too_many)
        seen: list[int] = []
        for b in self.bogies:
            for i in b.wheelsets:
                if not 0 <= i < n:
                    raise ValueError(f"bogie wheelset index {i} is not one of the {n} wheelsets")
                if i in seen:
                    raise ValueError(f"wheelset {i} is carried by two bogies")
                seen.append(i)
        if self.car_body is not None and not self.bogies:
            raise ValueError("a car body needs at least one bogie")
        if self.car_body is None and self.axle_load is None:
            raise ValueError("give the static axle load (or a car body whose weight sets it)")
        return self


class ExternalLoad(Strict):
    """Prescribed vertical forces instead of a vehicle (the loads of the thesis's
    §7.1-7.2): on each listed rail P(t) = static + amplitude * sin(2 pi f t) for a
    stationary load (speed 0); for a travelling one the sinusoid is phased to peak
    when the load is over ``peak_at``: P = static + amplitude * cos(2 pi f (t - t_peak))."""

    position: Q("m", description="x of the load at t = 0")
    speed: Q("m/s", ge=0) = 0.0
    static: Q(FORCE_OR_MASS, ge=0, description="static part per rail") = 0.0
    amplitude: Q("N", ge=0, description="amplitude of the sinusoidal part per rail") = 0.0
    frequency: Q("Hz", ge=0) = 0.0
    peak_at: Q("m", description="travelling load: x where the sinusoid peaks") | None = None
    rails: list[Literal["left", "right"]] = Field(["left", "right"], min_length=1)

    @model_validator(mode="after")
    def _check(self):
        if self.static == 0 and self.amplitude == 0:
            raise ValueError("give a static part, an amplitude or both")
        if self.peak_at is not None and self.speed == 0:
            raise ValueError("peak_at is for a travelling load (speed > 0)")
        return self


class Smooth(Strict):
    kind: Literal["smooth"]


class DippedJoint(Strict):
    """A dipped joint or weld: the rail surface falls at alpha on each side of the
    joint, a total change of slope 2*alpha at it (Jenkins et al. 1974)."""

    kind: Literal["dipped_joint"]
    position: Q("m")
    dip_angle: Q("rad", gt=0, lt=0.2, description="total dip angle 2*alpha")
    half_length: Q("m", gt=0, description="length of each ramp") = 0.5
    shape: Literal["vee", "cosine"] = "vee"
    rails: list[Literal["left", "right"]] = ["left", "right"]


class CrossingTrajectory(Strict):
    """A crossing as the vertical path of the wheel: down along the wing rail,
    transfer to the nose, back up to the level along the nose (until profiles
    replace it). The nose slope follows: wing_angle * wing_length / nose_length."""

    kind: Literal["crossing"]
    rail: Literal["left", "right"]
    transfer: Q("m", description="wheel transfer position from wing rail to nose")
    wing_angle: Q("rad", ge=0, lt=0.2, description="downward slope of the path before the transfer")
    wing_length: Q("m", gt=0)
    nose_length: Q("m", gt=0, description="length over which the path regains the level")


class Measured(Strict):
    """A measured vertical irregularity: CSV with a header row, columns x and one per rail."""

    kind: Literal["measured"]
    file: str
    x_column: str = "x"
    columns: dict[Literal["left", "right"], str] = Field(min_length=1)
    scale: Q("1", gt=0, description="factor from the file's values to metres (0.001 for mm)") = 1.0
    positive: Literal["down", "up"] = "down"


Excitation = Annotated[Smooth | DippedJoint | CrossingTrajectory | Measured, Field(discriminator="kind")]


def _as_list(value):
    return [value] if isinstance(value, dict) else value


class FineZone(Strict):
    """A stretch of track [start, end] where every wheel runs at the fine time step."""

    start: Q("m", description="track x where the zone starts")
    end: Q("m", description="track x where it ends")

    @model_validator(mode="after")
    def _order(self):
        if not self.end > self.start:
            raise ValueError(f"end = {self.end:g} m must be past start = {self.start:g} m")
        return self


def _coarse_step(value):
    """'auto', 'none' or a time step [s] (a quantity)."""
    if isinstance(value, str) and value.strip().lower() in ("auto", "none"):
        return value.strip().lower()
    return _COARSE_QUANTITY(value)


def _quantity(unit: str, **bounds):
    """A converter of one value to the Q(unit, **bounds) field type."""
    from pydantic import TypeAdapter

    adapter = TypeAdapter(Q(unit, **bounds))
    return adapter.validate_python


_COARSE_QUANTITY = _quantity("s", gt=0)


class Solver(Strict):
    time_step: Q("s", ge=1e-9, description="at least 1 ns (the contact needs about 5e-5 s)") = 2e-5
    coarse_time_step: Annotated[
        Literal["auto", "none"] | float, BeforeValidator(_coarse_step, json_schema_input_type=str | float)
    ] = Field("auto", description="multi-rate time stepping: the time step away from the excitations (time_step "
                                  "near them and wherever a wheel is in a fine zone); 'auto' chooses it from the "
                                  "scenario, 'none' runs time_step throughout; a quantity must be a whole multiple of "
                                  "time_step")
    fine_zones: list[FineZone] = Field([], description="stretches of track run at time_step besides those chosen "
                                                       "from the excitations")

    @field_validator("coarse_time_step")
    @classmethod
    def _whole_multiple(cls, value, info: ValidationInfo):
        fine = info.data.get("time_step")
        if not isinstance(value, float) or fine is None:
            return value
        ratio = value / fine
        if ratio < 1.0 - 1e-9:
            raise ValueError(f"{value:g} s is shorter than time_step = {fine:g} s")
        if abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise ValueError(f"{value:g} s is not a whole multiple of time_step = {fine:g} s: use "
                             f"{math.floor(ratio) * fine:g} s or {math.ceil(ratio) * fine:g} s, or 'auto' or 'none'")
        return value
    distance: Q("m", gt=0, description="distance the vehicle travels") | None = None
    duration: Q("s", gt=0, description="simulated time, instead of a distance") | None = None
    gamma: float = Field(0.5, ge=0, le=1, description="Newmark gamma (the thesis's alpha)")
    beta: float = Field(0.25, gt=0, le=1, description="Newmark beta")
    allow_conditionally_stable: bool = Field(
        False, description="accept Newmark parameters outside the unconditionally stable range "
                           "(gamma >= 1/2, beta >= (gamma + 1/2)^2 / 4); a run that diverges then stops with exit 1")
    lead_in: Q("m", ge=0, description="distance over which each wheel's irregularity is ramped in from zero at its "
                                      "start; results exclude it. Default: 3 m where the rail is rough within 3 m of "
                                      "a wheel's start (else none), shortened to half the distance to the first "
                                      "impact event or half the run; 0 turns the ramp off") | None = None
    elements_per_bay: int = Field(4, ge=1, le=32)
    tolerance: float = Field(1e-6, gt=0, lt=1e-2, description="contact force convergence, relative to the static wheel load")
    max_iterations: int = Field(50, ge=1, le=10_000)

    @model_validator(mode="after")
    def _length(self):
        if (self.distance is None) == (self.duration is None):
            raise ValueError("give the distance or the duration of the run")
        if not self.allow_conditionally_stable and (
                self.gamma < 0.5 or self.beta < 0.25 * (self.gamma + 0.5) ** 2):
            raise ValueError(f"Newmark gamma = {self.gamma:g}, beta = {self.beta:g} is only conditionally stable: "
                             "use gamma >= 1/2 and beta >= (gamma + 1/2)^2 / 4, or set "
                             "solver.allow_conditionally_stable: true")
        return self


class Output(Strict):
    histories: bool = True
    decimation: int = Field(10, ge=1, le=BIG_INT, description="store every n-th step of the sleeper and pad histories")
    filter_cutoff: Q("Hz", gt=0, description="low-pass cut-off for P2") = 280.0
    p1_window: Q("s", gt=0, description="P1 is the raw force peak within this time after the event") = 2.5e-3
    p2_window: Q("s", gt=0, description="P2 is the filtered force peak within this time after the event") = 12e-3


class ProfileFile(Strict):
    file: str = Field(description="SIMPACK .prw/.prr or two-column text, relative to the scenario file")
    units: Literal["m", "mm"] = "mm"


class CrossingDesignSpec(Strict):
    """A parametric crossing (vtirun.profiles.CrossingDesign); defaults: a UK 1:9.25 cast crossing."""

    n: float | str = Field(9.25, description="crossing angle 1:n, 1 < n <= 100 (a number, or '1:9.25')")
    topping: Q("m", ge=0, le=0.05, description="nose top below the wing rail at the tip") = 0.004
    topping_length: Q("m", gt=0, le=5.0) = 0.5
    wing_rise: Q("m", ge=0, le=0.05, description="height of the wing rail above the plain crown from the nose "
                 "tip on (the measured UK 1:9.25 crossing: 3.35 mm)") = 0.003
    rise_length: Q("m", gt=0, le=5.0, description="over which the wing rail rises, ending at the nose tip") = 0.6
    flangeway: Q("m", gt=0, le=0.2) = 0.041
    nose_tip: Q("m", limit=100.0) = 0.12
    tip_width: Q("m", gt=0, le=0.1, description="width of the blunt nose tip at gauge depth") = 0.013
    wing_length: Q("m", gt=0, le=5.0, description="how far past the nose tip the wing rail runs") = 0.95
    nose_radius: Q("m", ge=0, le=0.02, description="the narrow nose's top (its two gauge corners meeting on a "
                   "ridge) rounded to this radius; 0: the sharp ridge") = 0.010

    @model_validator(mode="after")
    def _angle(self):
        from vtirun.units import parse_inclination

        try:
            if isinstance(self.n, str) and ":" not in self.n:
                raise ValueError
            n = 1.0 / parse_inclination(self.n) if isinstance(self.n, str) else float(self.n)
        except (ValueError, ZeroDivisionError):
            raise ValueError(f"n = {excerpt(self.n)}: give the crossing angle 1:n as a number or '1:N'") from None
        if not 1.0 < n <= 100.0:
            raise ValueError(f"n = {excerpt(self.n)}: the crossing angle 1:n needs 1 < n <= 100")
        return self


class CrossingSpec(Strict):
    """A crossing on one rail: measured slices (.slcs) or a parametric design,
    placed with its data origin at ``position`` on the track."""

    slices: str | None = Field(None, description="CONTACT .slcs file, relative to the scenario file")
    design: CrossingDesignSpec | None = None
    position: Q("m", description="track x of the crossing data's origin")
    hand: Literal["RH", "LH"] = "RH"
    direction: Literal["facing", "trailing"] = "facing"
    table_spacing: Q("m", gt=0, description="largest distance between contact tables along x") = 0.05
    refine: Q("m", gt=0, le=1e-3, description="add table positions where linear interpolation of the gap misses "
              "the direct search by more than this at an interval's middle (the transfer kink; with 2 um P1 on the "
              "UK crossing is within 1 % of a dense table, without refinement 6-7 % low); null: the slices and "
              "table_spacing only") | None = 2e-6
    refine_lateral: Q("m", gt=0, le=0.1, description="refine checks the lateral displacements within +- this") = 0.005
    wheel_envelope: bool = Field(True, description="the contact as the wheel's circle meets the crossing along x "
                                 "(it rolls onto a blunt nose tip, bridges a short dip); false: the cross-section "
                                 "under the wheel centre")
    search: Literal["table", "online"] = Field(
        "table", description="table: the contact tabulated along x (refined at the transfer); online: searched at "
        "every position a wheel reaches at a time step within online_range of the transfer (the reference the table "
        "is checked against; slow, and the table grows by one position per step and wheelset there: raise "
        "limits.table_points, narrow contact.lateral_range), interpolated only across the track "
        "(contact.lateral_step)")
    online_range: Q("m", gt=0, le=10.0, description="online search: this far before and after the transfer") = 1.0

    @model_validator(mode="after")
    def _one(self):
        if (self.slices is None) == (self.design is None):
            raise ValueError("give either slices or a design")
        return self


class Contact(Strict):
    """Wheel-rail contact. model "vertical": Hertz from the wheel and rail-head radii
    (the vertical model); "profiles": the 3-D model (thesis §5.3), contact found each
    step from real profiles, Kalker creep with Shen-Hedrick-Elkins saturation."""

    young: Q("Pa", gt=0) = 2.1e11
    poisson: Q("1", ge=0, lt=0.5) = 0.3
    model: Literal["vertical", "profiles"] = "vertical"
    wheel: Literal["S1002"] | ProfileFile = "S1002"
    rail: Literal["60E1", "56E1"] | ProfileFile = "60E1"
    inclination: str | float | None = Field("1:20", description="rail inclination, e.g. 1:20, 1:40, or null")
    gauge: Q("m", gt=0, description="track gauge between the gauge faces, 14 mm below the rail top") = 1.435
    back_to_back: Q("m", gt=0) = 1.360
    friction: Q("1", gt=0, le=2) = 0.4
    lateral_range: Q("m", gt=0, le=0.1, description="the contact table covers +- this lateral displacement") = 0.015
    lateral_step: Q("m", gt=0, le=0.01) = 2.5e-4
    two_point: bool = Field(False, description="a wheel may touch at a second point (wing rail and nose "
                            "together), each with its own normal and creep forces; the thesis assumes one (§5.3.1e)")
    wheelset_spin: bool = Field(True, description="each wheelset's rotation about its axle is a DOF (the "
                                "thesis's pitch, §5.2.1) driven by the longitudinal creep forces; false: it "
                                "turns at V / r0 throughout")
    curvature_window: Q("m", ge=0, le=0.05, description="Hertz curvatures averaged over +- this around the "
                        "contact point (0: at the point)") = 3e-3
    rim_edge: Q("m", gt=0, le=0.02, description="radius of the wheel rim's rounded outer corner that continues "
                "the wheel profile past its field-side end (a raised or diverging wing rail can carry the wheel "
                "there); null: the profile as given") | None = 5e-3
    crossing: CrossingSpec | None = None
    shear_yield: Q("Pa", gt=0, description="rail yield stress in pure shear, for the surface fatigue index "
                   "(thesis Table 10.1: 280 MPa for a 280 HB manganese crossing)") = 280e6

    @model_validator(mode="after")
    def _layout(self):
        from vtirun.units import parse_inclination

        try:
            slope = parse_inclination(self.inclination)
        except ValueError as exc:
            raise ValueError(str(exc)) from None
        if not abs(slope) < 0.2:
            raise ValueError(f"inclination {excerpt(self.inclination)}: a rail inclination is at most 1:5")
        if self.back_to_back >= self.gauge:
            raise ValueError(f"back_to_back {self.back_to_back:g} m must be less than the gauge {self.gauge:g} m")
        if self.lateral_step > self.lateral_range:
            raise ValueError(f"lateral_step {self.lateral_step:g} m is more than the lateral_range "
                             f"{self.lateral_range:g} m")
        return self


class PowerProduct(Strict):
    """A user-defined law S = A * N * prod x_i^p_i over the VTI outputs (SI units)."""

    A: float = Field(gt=0)
    exponents: dict[str, float] = Field(min_length=1)


class Law(Strict):
    """A settlement law from the library by name, with coefficient overrides, or a
    user-defined power product (then ``name`` is free)."""

    name: str
    coefficients: Annotated[dict[str, Any], AfterValidator(_finite_data)] = {}
    power_product: PowerProduct | None = None


class TrafficItem(Strict):
    """Axle passes: trains per day x axles per train, or tonnage per year with the axle
    load it is carried on. By default of the modelled vehicle (its forces, and for
    trains its axle load); ``vehicle`` names this item's own (a vehicle block, or the
    path of a YAML file holding one, alone or as a scenario's ``vehicle:``), which
    then runs a VTI simulation of its own (see vtirun.settlement.mix)."""

    trains_per_day: float | None = Field(None, ge=0, le=1e5)
    axles_per_train: int | None = Field(None, ge=1, le=10_000)
    mgt_per_year: float | None = Field(None, ge=0, le=1e4, description="million gross tonnes per year")
    axle_load: Q(FORCE_OR_MASS, gt=0, description="axle load the tonnage is carried on") | None = None
    vehicle: Vehicle | Annotated[str, Field(min_length=1, max_length=1000)] | None = Field(
        None, description="this item's vehicle: a vehicle block, or a YAML file (relative to the scenario file) "
                          "holding one, alone or under a `vehicle:` key; default: the modelled vehicle")
    name: str | None = Field(None, max_length=200, description="name of the vehicle type in tables")

    @model_validator(mode="after")
    def _form(self):
        trains = self.trains_per_day is not None or self.axles_per_train is not None
        tonnage = self.mgt_per_year is not None or self.axle_load is not None
        if trains == tonnage:
            raise ValueError("give trains_per_day and axles_per_train, or mgt_per_year and axle_load")
        if trains and (self.trains_per_day is None or self.axles_per_train is None):
            raise ValueError("trains_per_day and axles_per_train go together")
        if tonnage and (self.mgt_per_year is None or self.axle_load is None):
            raise ValueError("mgt_per_year and axle_load go together")
        return self


class Tamping(Strict):
    """Tamping when the largest settlement reaches ``trigger``: every sleeper end
    keeps ``residual`` of its settlement."""

    trigger: Q("m", gt=0)
    residual: float = Field(0.2, ge=0, lt=1)


class LongTerm(Strict):
    """The iterative long-term loop (Fig. 3.20): blocks of passes until the target."""

    target_mgt: float | None = Field(None, gt=0, le=1e6)
    target_days: float | None = Field(None, gt=0, le=1e6)
    first_block_mgt: float = Field(1.0, gt=0, le=1e6, description="tonnage of the first block")
    max_increment: Q("m", gt=0, description="cap on the largest settlement increment of a block") = 0.5e-3
    growth: float = Field(1.5, ge=1, le=100, description="factor by which a block may grow on the next")
    tamping: Tamping | None = None
    static_force: Literal["settled", "fresh"] = Field(
        "settled", description="the static ballast force F_b,stat a law divides by (Eq. 8.1's F_max / F_stat): "
        "settled, the settled track's own (its redistribution cancels in the ratio), which falls towards 0 at an "
        "end that comes to hang and makes the ratio diverge (warned); fresh, the as-built track's, which keeps it "
        "bounded (the dynamic amplification over the design static load)")

    @model_validator(mode="after")
    def _target(self):
        if (self.target_mgt is None) == (self.target_days is None):
            raise ValueError("give target_mgt or target_days")
        return self


class Settlement(Strict):
    laws: list[Law] = Field(min_length=1, description="the first law drives the long-term loop")
    traffic: list[TrafficItem] = Field(min_length=1)
    long_term: LongTerm | None = None


class Scenario(Strict):
    name: str = "unnamed"
    description: str = ""
    track: Track
    vehicle: Vehicle | None = None
    load: ExternalLoad | None = None
    excitation: Annotated[list[Excitation], BeforeValidator(_as_list, json_schema_input_type=Excitation | list[Excitation])
                          ] = [Smooth(kind="smooth")]
    contact: Contact = Contact()
    solver: Solver
    output: Output = Output()
    settlement: Settlement | None = None
    limits: Limits = Field(Limits(), description="size limits (vtirun.limits), e.g. {steps: 5000000}")

    @model_validator(mode="wrap")
    @classmethod
    def _within_limits(cls, data, handler):
        """Validate with this scenario's limits in effect (nested models read them),
        after checking the raw data's list lengths and size."""
        if isinstance(data, Scenario):
            return handler(data)
        limits = _limits.peek(data)
        _walk_sizes(data, limits)
        token = _CURRENT_LIMITS.set(limits)
        try:
            return handler(data)
        finally:
            _CURRENT_LIMITS.reset(token)

    @model_validator(mode="after")
    def _loaded(self):
        if (self.vehicle is None) == (self.load is None):
            raise ValueError("give a vehicle or an external load")
        return self
