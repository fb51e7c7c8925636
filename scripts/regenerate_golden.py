"""Regenerate the golden run files of the regression test, on purpose.

    python scripts/regenerate_golden.py            # rewrites tests/golden/*.h5
    python scripts/regenerate_golden.py --out DIR  # writes them elsewhere (what the test does)

Each golden file is a shortened run of a shipped scenario. Regenerate them only
when a change of results is intended, and say why in the commit.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from vtirun.build import prepare
from vtirun.config import load
from vtirun.io import hdf5
from vtirun.runner import run as run_case

ROOT = Path(__file__).resolve().parents[1]
#: scenario file -> changes (vehicle start [m], distance [m]) that keep the run short
CASES = {
    "plain_line_60E1": {"vehicle.start": 6.0, "solver.distance": 0.5},
    "plain_line_freight": {"vehicle.start": 25.0, "solver.distance": 1.5},
    "study_site_crossing": {"vehicle.start": 15.0, "solver.distance": 2.0},
}
#: every golden run keeps the summary and the wheel histories, not the sleeper histories
OUTPUT = {"histories": False}


def shortened_text(name: str) -> str:
    data = yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text())
    for path, value in CASES[name].items():
        block, key = path.split(".")
        data[block][key] = value
    data["output"] = {**data.get("output", {}), **OUTPUT}
    return yaml.safe_dump(data, sort_keys=False)


def run(name: str, out_dir: Path) -> Path:
    text = shortened_text(name)
    sc, source = load.loads(text, f"{name}.yaml")
    prep = prepare(sc, source, base_dir=ROOT / "configs")
    return hdf5.write(run_case(sc, prep, text), out_dir / f"{name}.h5")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "tests" / "golden")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name in CASES:
        print(run(name, args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
