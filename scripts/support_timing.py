"""Step-loop time of the plain-line test track with rigid, semi-flexible and flexible
bearers, voids and a tensionless trackbed (best of three runs each).

    python scripts/support_timing.py

Last line: `support_timing: none_s=X voids_s=X tensionless_s=X semi_s=X flexible_s=X`.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from conftest import plain_line  # noqa: E402  (the test suite's plain-line scenario)

from vtirun.build import prepare  # noqa: E402
from vtirun.config.schema import Scenario  # noqa: E402
from vtirun.solver.coupled import solve  # noqa: E402

CASES = {"none": {}, "voids": {"track.trackbed.voids": [{"sleeper": s, "gap": 2e-4} for s in (18, 20, 22)]},
         "tensionless": {"track.trackbed.tensionless": True}, "semi": {"track.sleepers.model": "semi-flexible"},
         "flexible": {"track.sleepers.model": "flexible"}}


def loop_time(changes: dict) -> float:
    return solve(prepare(Scenario.model_validate(plain_line(**changes))).problem).timing["loop_s"]


def main() -> int:
    loop_time({})  # compiled
    best = {name: min(loop_time(ch) for _ in range(3)) for name, ch in CASES.items()}
    for name, t in best.items():
        print(f"{name}: {t:.3f} s")
    print("support_timing: " + " ".join(f"{name}_s={t:.3f}" for name, t in best.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
