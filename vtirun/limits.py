"""Size limits on input, checked before anything is read, parsed or allocated.

A hostile or mistaken input (a 10^7-case sweep, ``speed: 1e-9 m/s`` giving 10^15
steps, a YAML alias bomb, /dev/zero given as a profile) must fail at once with
one message, not hang or exhaust memory. Every limit has a default here that no
study of the thesis comes near; each can be raised:

* for one scenario (or sweep), in its ``limits:`` block, e.g.
  ``limits: {steps: 5000000, sleepers: 8000}``;
* for every file read, with the environment variable ``VTIRUN_LIMITS``, e.g.
  ``VTIRUN_LIMITS="steps=5e6 yaml_mb=4"`` (names as below, separated by spaces
  or commas). The limits on reading the YAML file itself (``yaml_mb``,
  ``yaml_depth``) can only be raised this way, since they apply before the
  file's own ``limits:`` block is read.

The scenario's block wins over the environment, which wins over the defaults.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Mapping
from typing import Any

from vtirun.errors import InputError

#: name -> (default, what it limits); the README's "Input limits" table lists the same
LIMITS: dict[str, tuple[float, str]] = {
    "yaml_mb": (0.5, "size of a scenario or sweep YAML file [MB]"),
    "yaml_depth": (64, "nesting depth of the YAML"),
    "yaml_values": (200_000, "values in the YAML document, aliases expanded"),
    "list_length": (10_000, "items in any one list"),
    "file_mb": (32.0, "size of a data file: profile, slices, measured irregularity or calibration CSV [MB]"),
    "sleepers": (5_000, "sleepers of the track"),
    "wheelsets": (32, "wheelsets of the vehicle"),
    "dofs": (200_000, "degrees of freedom of the track model"),
    "steps": (2_000_000, "time steps of a run"),
    "history_values": (20_000_000, "values of each history a run keeps: steps x wheels, and steps / decimation x "
                                   "sleeper ends"),
    "table_points": (100_000, "points of the 3-D contact table (positions along x times lateral positions; "
                              "about 0.2 ms each to build: the demo's 34,243 take 6 s)"),
    "slices": (5_000, "slices of a crossing, measured (NSLC) or designed"),
    "frequencies": (100_000, "frequencies of a receptance curve"),
    "cases": (100_000, "cases of a sweep, even with --yes"),
}

#: limits a scenario's (or sweep's) own ``limits:`` block cannot set: they apply before it is read
ENVIRONMENT_ONLY = ("yaml_mb", "yaml_depth")

ENV = "VTIRUN_LIMITS"


def how_to_raise(name: str) -> str:
    """The hint appended to a limit's message."""
    if name in ENVIRONMENT_ONLY:
        return f"raise it with the environment variable {ENV}={name}=N"
    return f"raise it with limits.{name} in the file, or {ENV}={name}=N"


def _number(name: str, text: Any, where: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{where}: limit {name} = {str(text)[:40]!r} must be a positive number")
    return value


@functools.cache
def _from_environment(text: str) -> dict[str, float]:
    out = {}
    for item in text.replace(",", " ").split():
        name, sep, value = item.partition("=")
        if not sep or name not in LIMITS:
            raise InputError(f"{ENV}: {item[:40]!r} is not NAME=VALUE with a known limit "
                             f"(known: {', '.join(LIMITS)})")
        out[name] = _number(name, value, ENV)
    return out


def environment() -> dict[str, float]:
    """The limits set by the ``VTIRUN_LIMITS`` environment variable."""
    return _from_environment(os.environ.get(ENV, ""))


def resolve(block: Any = None) -> dict[str, float]:
    """The effective limits: defaults, then ``VTIRUN_LIMITS``, then ``block`` (a
    scenario's validated ``limits`` model, a plain mapping, or None)."""
    out = {name: default for name, (default, _) in LIMITS.items()}
    out.update(environment())
    if block is not None:
        items = block.items() if isinstance(block, Mapping) else block.model_dump().items()
        out.update({k: float(v) for k, v in items if v is not None and k in LIMITS and k not in ENVIRONMENT_ONLY})
    return out


def get(name: str, block: Any = None) -> float:
    return resolve(block)[name]


def peek(data: Any) -> dict[str, float]:
    """The effective limits of raw (not yet validated) data: the values of its
    ``limits`` mapping that are positive numbers are used, others ignored (the
    schema reports them)."""
    block = data.get("limits") if isinstance(data, Mapping) else None
    good = {}
    if isinstance(block, Mapping):
        for k, v in block.items():
            if k in LIMITS and not isinstance(v, bool) and isinstance(v, (int, float)):
                try:
                    v = float(v)
                except OverflowError:
                    continue
                if math.isfinite(v) and v > 0:
                    good[k] = v
    return resolve(good)
