"""Run one scenario: scenario -> model -> solve -> post-processing -> Result."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

import yaml

from vtirun.build import Prepared, prepare
from vtirun.config import load as config_load
from vtirun.config.schema import Scenario
from vtirun.config.yamlsource import YamlSource
from vtirun.post.solution import postprocess
from vtirun.result import Result
from vtirun.solver.coupled import solve


def scenario_text(sc: Scenario) -> str:
    """The scenario as YAML in SI units (what a Result stores when no file text exists)."""
    return yaml.safe_dump(sc.model_dump(mode="python", exclude_none=True), sort_keys=False)


def run(sc: Scenario, prep: Prepared, text: str | None = None,
        progress: Callable[[int, int], None] | None = None) -> Result:
    """Solve a prepared scenario and post-process it: the one way every command, sweep
    worker, calibration and settlement loop runs a case. ``text`` is the scenario YAML
    the Result stores (by default the scenario in SI units); progress(done, total) in
    steps. Raises NumericalFailure subclasses when the run fails."""
    sol = solve(prep.problem, progress=progress)
    return postprocess(sc, prep, sol, text if text is not None else scenario_text(sc))


def simulate(scenario: Scenario | str | os.PathLike, progress: Callable[[int, int], None] | None = None,
             source: YamlSource | None = None) -> Result:
    """Run a scenario (a Scenario object or the path of a YAML file) and return its Result.

    Raises ScenarioError for invalid input (with file, key path and line).
    """
    text = None
    if not isinstance(scenario, Scenario):
        path = Path(scenario)
        scenario, source = config_load.load(path)
        text = path.read_text()
    return run(scenario, prepare(scenario, source), text, progress)
