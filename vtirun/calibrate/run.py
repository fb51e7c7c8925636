"""Calibration against a scenario: the model as a callable, and the calibrated scenario."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import cast

import numpy as np
import yaml

from vtirun.build import prepare
from vtirun.config import schema
from vtirun.config.yamlsource import YamlSource
from vtirun.runner import run


@dataclass(frozen=True)
class TrackbedModel:
    """The scenario's sleeper ends: x (2 n_s,) [m], starting stiffness k0 (2 n_s,) [N/m];
    end index = 2 * sleeper + (0 left, 1 right); ``cess_is_left``."""

    scenario: schema.Scenario
    source: YamlSource | None
    x: np.ndarray
    k0: np.ndarray
    cess_is_left: bool

    def end_index(self, sleeper: np.ndarray, side: np.ndarray) -> np.ndarray:
        """Index of (sleeper, side 0 cess / 1 6ft) in the per-end arrays."""
        rail = side if self.cess_is_left else 1 - side
        return 2 * np.asarray(sleeper) + rail

    def with_stiffness(self, k: np.ndarray) -> schema.Scenario:
        """The scenario with trackbed stiffness k per end; its USP, voids, tensionless flag
        and lateral trackbed stay."""
        left, right = k[0::2], k[1::2]
        cess, six = (left, right) if self.cess_is_left else (right, left)
        tb = self.scenario.track.trackbed
        # the validator gives either both, or cess and six_foot
        damp_c = cast(schema.TrackbedSide, tb.both or tb.cess).damping.model_dump(mode="python", exclude_none=True)
        damp_6 = cast(schema.TrackbedSide, tb.both or tb.six_foot).damping.model_dump(mode="python", exclude_none=True)
        kept = tb.model_dump(mode="python", exclude_none=True, exclude={"both", "cess", "six_foot"})
        new = schema.Trackbed.model_validate({**kept,
                                              "cess": {"stiffness": [float(v) for v in cess], "damping": damp_c},
                                              "six_foot": {"stiffness": [float(v) for v in six], "damping": damp_6}})
        return self.scenario.model_copy(update={"track": self.scenario.track.model_copy(update={"trackbed": new})})

    def simulate(self, k: np.ndarray) -> np.ndarray:
        """Peak downward displacement per sleeper end (2 n_s,) [m] with stiffness k."""
        sc = self.with_stiffness(k)
        prep = prepare(sc, self.source)
        return run(sc, prep, "").envelopes["max_displacement"]


def trackbed_model(sc: schema.Scenario, source: YamlSource | None) -> TrackbedModel:
    """The unknowns are the trackbed springs' own stiffness: with a USP
    (``track.trackbed.usp``) that is the ballast under it, the USP stays as given."""
    bare = sc.track.trackbed.model_copy(update={"usp": None})
    tr = prepare(sc.model_copy(update={"track": sc.track.model_copy(update={"trackbed": bare})}), source).problem.track
    return TrackbedModel(sc, source, np.repeat(tr.sleeper_x, 2), tr.bed_k.ravel().copy(),
                         sc.track.six_foot_side == "right")


def calibrated_yaml(source_data: dict, model: TrackbedModel, k: np.ndarray, note: str) -> str:
    """The scenario's YAML data with the trackbed replaced by per-sleeper stiffness in kN/mm."""
    data = copy.deepcopy(source_data)
    left, right = k[0::2], k[1::2]
    cess, six = (left, right) if model.cess_is_left else (right, left)
    old = data["track"]["trackbed"]
    damp_c = (old.get("both") or old.get("cess"))["damping"]
    damp_6 = (old.get("both") or old.get("six_foot"))["damping"]
    kept = {key: v for key, v in old.items() if key not in ("both", "cess", "six_foot")}
    data["track"]["trackbed"] = {
        "cess": {"stiffness": [f"{v / 1e6:.4g} kN/mm" for v in cess], "damping": damp_c},
        "six_foot": {"stiffness": [f"{v / 1e6:.4g} kN/mm" for v in six], "damping": damp_6}, **kept}
    data["description"] = (data.get("description", "") + " " + note).strip()
    return yaml.safe_dump(data, sort_keys=False)
