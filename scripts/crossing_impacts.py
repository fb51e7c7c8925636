"""P1/P2 of a scenario for a list of values of one parameter.

    python scripts/crossing_impacts.py SCENARIO.yaml PATH VALUE [VALUE ...]

e.g. `configs/uk_crossing_facing.yaml vehicle.speed 20 33 45` or
`configs/parametric_crossing.yaml contact.crossing.design.topping 0.0045 0.005 0.006`.
One line per value: P1 and P2 per impact row [kN], the event positions [m] and every
wheel's largest contact force [kN]; the last line is JSON.
"""

from __future__ import annotations

import copy
import json
import sys
from pathlib import Path

import yaml

from vtirun.build import prepare
from vtirun.config.schema import Scenario
from vtirun.post.run_tables import impact_table
from vtirun.post.solution import postprocess
from vtirun.solver.coupled import solve


def main() -> int:
    if len(sys.argv) < 4:
        print(__doc__)
        return 2
    path, key, values = Path(sys.argv[1]), sys.argv[2], [float(v) for v in sys.argv[3:]]
    base = yaml.safe_load(path.read_text())
    rows = []
    for value in values:
        doc = copy.deepcopy(base)
        node = doc
        keys = key.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
        sc = Scenario.model_validate(doc)
        prep = prepare(sc, None, path.parent)
        sol = solve(prep.problem)
        imp = impact_table(postprocess(sc, prep, sol, "")).columns
        row = {key: value, "P1_kN": (imp["P1"] / 1e3).round(1).tolist(), "P2_kN": (imp["P2"] / 1e3).round(1).tolist(),
               "event_x": imp["event_x"].round(3).tolist(),
               "max_force_kN": (sol.contact_force.max(axis=0) / 1e3).round(1).tolist()}
        rows.append(row)
        print(row, flush=True)
    print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
