"""Dipped-joint P1/P2 of the model against Jenkins et al. (1974), over speed and dip angle.

    python scripts/validation_jenkins.py

Prints a table: the model's P1 and P2, the Jenkins P2 evaluated with the model's own
equivalent track (vtirun.model.receptance.equivalent_track), and their ratio. The
test suite checks 2 alpha = 10 mrad at 10, 20 and 30 m/s (tests/test_dynamics.py);
this script shows where the single-mass formula and the FE track part company.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import plain_line  # noqa: E402

from vtirun.build import prepare  # noqa: E402
from vtirun.config.schema import Scenario  # noqa: E402
from vtirun.model.receptance import equivalent_track  # noqa: E402
from vtirun.runner import simulate  # noqa: E402

JOINT, P0, MU = 12.0, 100e3, 750.0


def case(speed: float, dip: float) -> Scenario:
    return Scenario.model_validate(plain_line(**{
        "vehicle.speed": speed, "vehicle.start": 9.0, "solver.distance": 4.5,
        "excitation": {"kind": "dipped_joint", "position": JOINT, "dip_angle": dip, "half_length": 0.5}}))


def main() -> int:
    eq = equivalent_track(prepare(case(20.0, 0.01)).problem.track, JOINT)
    print(f"equivalent track: K_t = {eq.stiffness / 1e6:.1f} MN/m, M_t = {eq.mass:.0f} kg, "
          f"C_t = {eq.damping / 1e3:.1f} kN s/m (f_n = {eq.frequency:.1f} Hz, zeta = {eq.damping_ratio:.3f})")
    print(f"{'V [m/s]':>8} {'2a [mrad]':>9} {'P1 [kN]':>8} {'P2 [kN]':>8} {'Jenkins P2':>10} {'P2/Jenkins':>10}")
    for speed in (10.0, 20.0, 30.0, 40.0):
        for dip in (0.005, 0.01, 0.02):
            r = simulate(case(speed, dip))
            kt, mt, ct = eq.stiffness, eq.mass, eq.damping
            jenkins = P0 + dip * speed * np.sqrt(MU / (MU + mt)) * \
                (1 - np.pi * ct / (4 * np.sqrt(kt * (MU + mt)))) * np.sqrt(kt * MU)
            print(f"{speed:8.0f} {dip * 1e3:9.0f} {r.p1[0] / 1e3:8.1f} {r.p2[0] / 1e3:8.1f} "
                  f"{jenkins / 1e3:10.1f} {r.p2[0] / jenkins:10.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
