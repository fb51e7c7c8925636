"""How long the commands that do not simulate take to answer (issue 14: <= 1 s each).

    python scripts/latency.py [--repeat 5]

Each command runs as a new process, as a user types it: ``vtirun --help``, ``validate``,
``summary``, ``table forces``, ``table settlement``, ``study info`` and ``compare``, on a
small run and a small study this script makes first (in a temporary folder). "cold" is
the first run after the package's bytecode caches are removed (every module compiled
again: what a fresh install sees once); "warm" is the median of the next runs. The
last line is machine-readable: ``latency: <command>=<warm s> ... worst=<s>``.

Each command's wall time is measured against ``python -c pass`` in the same run, which
is printed too, so that figures from a slower or busier machine can be compared.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VTIRUN = [sys.executable, "-m", "vtirun.cli"]


def timed(cmd: list[str], cwd: Path) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}")
    return elapsed


def drop_bytecode() -> None:
    for cache in (ROOT / "vtirun").rglob("__pycache__"):
        shutil.rmtree(cache, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="warm runs per command (the median is reported)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        # a run and a study to read: the chapter 7 stationary load (a few seconds) and a
        # two-case sweep of it
        scenario = ROOT / "configs" / "ch7_stationary_load.yaml"
        run = work / "run.h5"
        subprocess.run([*VTIRUN, "simulate", str(scenario), "-o", str(run), "-q"], cwd=ROOT, check=True,
                       capture_output=True)
        sweep = work / "sweep.yaml"
        sweep.write_text(f"name: latency\nbase: {scenario}\naxes:\n  - path: load.amplitude\n"
                         "    name: amplitude\n    values: [60 kN, 100 kN]\n")
        study = work / "study.h5"
        subprocess.run([*VTIRUN, "sweep", str(sweep), "-o", str(study)], cwd=ROOT, check=True, capture_output=True)
        commands = {
            "help": ["--help"],
            "validate": ["validate", str(ROOT / "configs" / "plain_line_60E1.yaml")],
            # a 3-D scenario: validating it builds (or reads from the cache) its contact table
            "validate_3d": ["validate", str(ROOT / "configs" / "parametric_crossing.yaml")],
            "summary": ["summary", str(run)],
            "table_forces": ["table", "forces", str(study)],
            "table_settlement": ["table", "settlement", str(run)],
            "study_info": ["study", "info", str(study)],
            "compare": ["compare", str(run), str(run)],
        }
        python = statistics.median(timed([sys.executable, "-c", "pass"], ROOT) for _ in range(args.repeat))
        print(f"{'command':<18} {'cold [s]':>9} {'warm [s]':>9} {'warm / python start':>20}")
        warm_of = {}
        for name, cmd in commands.items():
            drop_bytecode()
            cold = timed([*VTIRUN, *cmd], ROOT)
            warm = statistics.median(timed([*VTIRUN, *cmd], ROOT) for _ in range(args.repeat))
            warm_of[name] = warm
            print(f"{name:<18} {cold:9.2f} {warm:9.2f} {warm / python:20.1f}")
        print(f"(python -c pass: {python:.3f} s)")
        figures = " ".join(f"{k}={v:.2f}" for k, v in warm_of.items())
        print(f"latency: {figures} worst={max(warm_of.values()):.2f} python_s={python:.3f}")


if __name__ == "__main__":
    main()
