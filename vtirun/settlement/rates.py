"""Settlement rates per sleeper end from a run's per-end outputs and a set of laws."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from vtirun.settlement.laws import LawInfo, law

#: VTI output (key of a run's sleeper-end arrays) behind each law input
INPUTS = {
    "displacement": "max_displacement", "velocity": "max_velocity", "acceleration": "max_acceleration",
    "ballast_force": "max_ballast_force", "static_ballast_force": "static_ballast_force",
    "ballast_energy": "max_ballast_energy", "dissipated_energy": "dissipated_energy",
    "trackbed_stiffness": "trackbed_stiffness",
}


@dataclass(frozen=True)
class LawUse:
    """A law to evaluate: registry entry, label, coefficient overrides."""

    info: LawInfo
    label: str
    coefficients: Mapping[str, Any]


def resolve(spec_laws) -> list[LawUse]:
    """Scenario law specs -> LawUse; raises KeyError (unknown name) / ValueError (coefficients)."""
    out = []
    for spec in spec_laws:
        if spec.power_product is not None:
            info = law("power_product")
            coeffs = {"A": spec.power_product.A, "exponents": dict(spec.power_product.exponents)}
        else:
            info = law(spec.name)
            coeffs = dict(spec.coefficients)
        info.coefficients(coeffs)  # checks names, signs and required ones now
        out.append(LawUse(info, spec.name, coeffs))
    return out


def law_inputs(ends: Mapping[str, np.ndarray], axle_load: float, passes) -> dict[str, np.ndarray]:
    """The law vocabulary from a run's sleeper-end arrays (2 n_s,)."""
    inputs = {name: np.asarray(ends[key]) for name, key in INPUTS.items() if key in ends}
    inputs["axle_load"] = np.full_like(inputs["ballast_force"], axle_load)
    inputs["passes"] = np.broadcast_to(np.asarray(passes, float), inputs["ballast_force"].shape)
    return inputs


def settlement_after(use: LawUse, ends, axle_load: float, passes: float | np.ndarray) -> np.ndarray:
    """Settlement [m] of each end of a fresh track after ``passes`` passes (a number, or one
    per end), shape (2 n_s,)."""
    inputs = law_inputs(ends, axle_load, passes)
    if use.info.variadic_inputs:
        exps = use.coefficients["exponents"]
        unknown = [k for k in exps if k not in inputs]
        if unknown:
            raise ValueError(f"law {use.label!r}: unknown input {unknown[0]!r}; "
                             f"the inputs are {', '.join(sorted(inputs))}")
        args = {k: inputs[k] for k in exps}
        args["passes"] = inputs["passes"]
        return use.info.evaluate(args, use.coefficients)
    return np.broadcast_to(use.info.evaluate(inputs, use.coefficients), inputs["ballast_force"].shape)
