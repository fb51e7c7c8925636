"""Issue 13 item 5: does every parametric crossing of the design space build and run?

    python scripts/crossing_design_space.py [--samples 200] [-j 2] [--keep DIR]

Runs `vtirun sweep` (3-D contact, the Mark IV bogie of configs/parametric_crossing.yaml
at 33 m/s, facing, 10 m from x = 10 m so that both wheelsets pass the nose and the
loaded span covers it) over a Latin hypercube of the design space the optimiser
explores: crossing angle 1:7-1:20, topping 3-8 mm over 0.1-0.6 m, wing rise 0-3 mm,
nose tip 0.05-0.2 m, flangeway 38-45 mm, with the plain rails inclined 1:20 or upright.
Then two one-at-a-time sweeps from the default design: topping 3-8 mm, and the
crossing angle 1:7-1:20. Prints the failures (none is the contract), the P1/P2 range,
and whether P1 rises with the topping and with the crossing angle (falls with n): one at
a time from the default, and over the whole hypercube as standardised rank regression
coefficients (SRRC, the least-squares fit of P1's ranks on the factors' ranks, all
factors at once; |t| > 2 is a trend the sample resolves). The last line is
machine-readable: ``design_space: samples= failed= p1_min_kN= p1_max_kN=
topping_monotone= angle_monotone= srrc_topping= t_topping= srrc_angle= t_angle=``.
About 10 s per case on the 2-core machine with -j 2.
"""

from __future__ import annotations

import argparse
import csv
import io
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml
from scipy.stats import rankdata

ROOT = Path(__file__).resolve().parents[1]
VTIRUN = [sys.executable, "-m", "vtirun.cli"]
DESIGN = "contact.crossing.design"

LHS_AXES = [
    {"path": f"{DESIGN}.n", "name": "n", "range": {"start": 7, "stop": 20, "num": 1000}},
    {"path": f"{DESIGN}.topping", "name": "topping", "range": {"start": "3 mm", "stop": "8 mm", "num": 1000}},
    {"path": f"{DESIGN}.topping_length", "name": "topping_length",
     "range": {"start": "0.1 m", "stop": "0.6 m", "num": 1000}},
    {"path": f"{DESIGN}.wing_rise", "name": "wing_rise", "range": {"start": "0 mm", "stop": "3 mm", "num": 1000}},
    {"path": f"{DESIGN}.nose_tip", "name": "nose_tip", "range": {"start": "0.05 m", "stop": "0.2 m", "num": 1000}},
    {"path": f"{DESIGN}.flangeway", "name": "flangeway", "range": {"start": "38 mm", "stop": "45 mm", "num": 1000}},
    {"path": "contact.inclination", "name": "inclination", "values": ["1:20", None]},
]


def base_scenario(folder: Path) -> Path:
    data = yaml.safe_load((ROOT / "configs" / "parametric_crossing.yaml").read_text())
    data["name"] = "crossing design space"
    data["vehicle"]["start"] = "10 m"
    data["solver"]["distance"] = "10 m"
    path = folder / "base.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def sweep(folder: Path, name: str, spec: dict, jobs: int) -> list[dict]:
    """Run the sweep; its cases as dicts of the forces table (strings), failures with 'error'."""
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"name": name, "base": "base.yaml", **spec}, sort_keys=False))
    study = folder / f"{name}.h5"
    run = subprocess.run([*VTIRUN, "sweep", str(path), "-o", str(study), "-j", str(jobs), "--yes"],
                         capture_output=True, text=True)
    if run.returncode not in (0, 1):
        raise SystemExit(f"vtirun sweep {path} exited {run.returncode}:\n{run.stderr[-2000:]}")
    table = subprocess.run([*VTIRUN, "table", "forces", str(study), "--format", "csv"], capture_output=True,
                           text=True, check=True).stdout
    rows = list(csv.DictReader(io.StringIO(table)))
    failed = [line for line in run.stdout.splitlines() + run.stderr.splitlines() if " failed: " in line]
    return rows + [{"error": line} for line in failed]


def p1(rows: list[dict], by: str) -> list[tuple[float, float]]:
    """(axis value as a number, P1 [kN]) sorted by the value."""
    out = []
    for r in rows:
        if "error" in r or not r.get("P1 [kN]"):
            continue
        out.append((float(r[by].split()[0]), float(r["P1 [kN]"])))
    return sorted(out)


def rank_regression(rows: list[dict]) -> dict[str, tuple[float, float]]:
    """Standardised rank regression coefficient and its t statistic of each LHS factor
    for P1 over the cases that ran: the crossing angle as 1/n, the inclination as 1 (1:20)
    or 0 (upright)."""
    ok = [r for r in rows if "error" not in r and r.get("P1 [kN]")]
    names = [a["name"] for a in LHS_AXES]

    def value(r: dict, name: str) -> float:
        if name == "inclination":
            return 1.0 if r[name] not in ("", "None", "null") else 0.0
        v = float(r[name].split()[0])
        return 1.0 / v if name == "n" else v

    x = np.array([[value(r, n) for n in names] for r in ok])
    y = np.array([float(r["P1 [kN]"]) for r in ok])
    z = np.column_stack([rankdata(c) for c in x.T])
    z = (z - z.mean(axis=0)) / z.std(axis=0)
    zy = rankdata(y)
    zy = (zy - zy.mean()) / zy.std()
    coef, *_ = np.linalg.lstsq(z, zy, rcond=None)
    dof = max(len(y) - len(names) - 1, 1)
    s2 = float(np.sum((zy - z @ coef) ** 2)) / dof
    se = np.sqrt(np.diag(s2 * np.linalg.inv(z.T @ z)))
    return {("angle" if n == "n" else n): (float(c), float(c / e)) for n, c, e in zip(names, coef, se)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=200)
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--keep", type=Path, help="keep the sweeps and studies in this folder")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        base_scenario(folder)
        lhs = sweep(folder, "design_space", {"combine": "lhs", "samples": args.samples, "seed": 13, "axes": LHS_AXES},
                    args.jobs)
        topping = sweep(folder, "topping", {"axes": [{"path": f"{DESIGN}.topping", "name": "topping",
                                                      "values": ["3 mm", "4.5 mm", "6 mm", "7.5 mm"]}]}, args.jobs)
        angle = sweep(folder, "angle", {"axes": [{"path": f"{DESIGN}.n", "name": "n",
                                                  "values": [7, 9.25, 13, 20]}]}, args.jobs)
    failures = [r["error"] for r in lhs + topping + angle if "error" in r]
    for line in failures:
        print(line)
    forces = [float(r["P1 [kN]"]) for r in lhs if "error" not in r and r.get("P1 [kN]")]
    by_topping, by_n = p1(topping, "topping"), p1(angle, "n")
    print("P1 by topping [mm, kN]:", by_topping)
    print("P1 by n [-, kN]:", by_n)
    rising = all(b[1] > a[1] for a, b in zip(by_topping, by_topping[1:])) and len(by_topping) == 4
    falling = all(b[1] < a[1] for a, b in zip(by_n, by_n[1:])) and len(by_n) == 4
    srrc = rank_regression(lhs)
    print("P1 over the hypercube, SRRC (t):", ", ".join(f"{k} {c:+.2f} ({t:+.1f})" for k, (c, t) in srrc.items()))
    print(f"design_space: samples={args.samples} failed={len(failures)} p1_min_kN={min(forces, default=0):.1f} "
          f"p1_max_kN={max(forces, default=0):.1f} topping_monotone={rising} angle_monotone={falling} "
          f"srrc_topping={srrc['topping'][0]:.3f} t_topping={srrc['topping'][1]:.1f} "
          f"srrc_angle={srrc['angle'][0]:.3f} t_angle={srrc['angle'][1]:.1f}")


if __name__ == "__main__":
    main()
