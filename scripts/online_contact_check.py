"""Issue 13 item 3: the default (tabulated) crossing contact against the online search.

    python scripts/online_contact_check.py [SCENARIO] [--online-range 0.5] [--lateral-range 8]

Runs the scenario (default configs/uk_crossing_facing.yaml, which needs ../shared/data)
with contact.crossing.search: table and: online, then samples both contact tables along
the online run's trajectory of each crossing-rail wheel through the transfer and prints
the largest gap, rolling-radius and contact-position differences, and P1/P2 of both
runs. The last line is JSON. About 5 minutes for the UK crossing on the 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtirun.build import prepare  # noqa: E402
from vtirun.config import load  # noqa: E402
from vtirun.contact import track_table as tt  # noqa: E402
from vtirun.runner import run  # noqa: E402

SLICES = ROOT.parent / "shared" / "data" / "uk_crossing" / "uk_crossing.slcs"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "configs" / "uk_crossing_facing.yaml"))
    ap.add_argument("--online-range", type=float, default=0.5, help="[m] online search before/after the transfer")
    ap.add_argument("--lateral-range", type=float, default=8.0, help="[mm] the tables' lateral range (both runs)")
    ap.add_argument("--window", type=float, default=0.3, help="[m] compared around each wheel's transfer")
    args = ap.parse_args()
    d0 = yaml.safe_load(Path(args.scenario).read_text())
    d0.pop("settlement", None)
    if "slices" in d0["contact"]["crossing"]:
        d0["contact"]["crossing"]["slices"] = str(SLICES)
    d0["contact"]["lateral_range"] = f"{args.lateral_range} mm"
    d0["limits"] = {"table_points": 5_000_000}
    runs, seconds = {}, {}
    for mode in ("table", "online"):
        d = yaml.safe_load(yaml.safe_dump(d0))
        d["contact"]["crossing"].update(search=mode, online_range=f"{args.online_range} m")
        sc, src = load.loads(yaml.safe_dump(d), args.scenario)
        t0 = time.perf_counter()
        prep = prepare(sc, src)
        runs[mode] = (run(sc, prep, ""), prep.problem.contact3d)
        seconds[mode] = time.perf_counter() - t0
        print(f"{mode}: {prep.problem.contact3d.x_tab.size} table positions, {seconds[mode]:.0f} s", file=sys.stderr)
    (r_on, c_on), (r_tab, c_tab) = runs["online"], runs["table"]
    side = 1 if d0["contact"]["crossing"].get("hand", "RH") == "RH" else 0
    report = {"p1_table": (r_tab.p1 / 1e3).round(2).tolist(), "p1_online": (r_on.p1 / 1e3).round(2).tolist(),
              "p2_table": (r_tab.p2 / 1e3).round(2).tolist(), "p2_online": (r_on.p2 / 1e3).round(2).tolist(),
              "seconds": {k: round(v, 1) for k, v in seconds.items()}, "wheels": {}}
    for w in np.flatnonzero(r_on.wheel_rail == side):
        x, y = r_on.wheel_x[:, w], r_on.contact["wheelset_y"][:, w]
        at = np.abs(x - r_on.impact_x[np.flatnonzero(r_on.impact_wheel == w)[0]]) < args.window
        on = tt.sample(c_on.packed, c_on.x_tab, c_on.y_start, c_on.y_step, c_on.nominal_radius, x[at], y[at])
        tab = tt.sample(c_tab.packed, c_tab.x_tab, c_tab.y_start, c_tab.y_step, c_tab.nominal_radius, x[at], y[at])
        diff = np.abs(tab - on)[:, :, side]
        report["wheels"][int(w)] = {
            "gap_max_um": round(float(np.nanmax(diff[:, tt.GAP])) * 1e6, 2),
            "gap_p99_um": round(float(np.nanpercentile(diff[:, tt.GAP], 99)) * 1e6, 2),
            "radius_median_um": round(float(np.nanmedian(diff[:, tt.RADIUS])) * 1e6, 2),
            "y_rail_over_1mm": int(np.count_nonzero(diff[:, tt.Y_RAIL] > 1e-3)), "samples": int(at.sum())}
    for k, v in report.items():
        print(f"{k}: {v}")
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
