"""Issue 13 item 1: the study site as the thesis modelled it, and what each of its
assumptions changes.

    python scripts/study_site_thesis.py [--3d]

Runs configs/study_site_thesis.yaml (vertical; with --3d also configs/uk_crossing_thesis.yaml,
the same track and vehicle on the measured slices, which needs ../shared/data),
then one variant per assumption stated at the top of the file, each a modified copy of
the scenario dict (nothing in configs/ is changed). Per run: the cess peak displacement
at bearers 2-7 against Table 6.7 (the geophones), the 6ft peak at bearers 4-7 against
Table 8.1 (the thesis's model, variable stiffness), P1/P2 against Table 8.1, and the
mean |difference| from Table 6.7. Then Table 8.1's constant-versus-variable 6ft change
(the constant trackbed taken as the reference bearer's 22.9 kN/mm). The last line is
JSON. About 1 minute vertical, 6 more with --3d.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_site_diagnosis import (  # noqa: E402
    ROOT,
    SLICES,
    T67_CESS,
    T81_6FT,
    T81_CONST_6FT,
    T81_P1,
    T81_P2,
    fmt,
    fmtp,
    four_axles,
    log,
    pct,
    readout,
    run,
)

CFG = ROOT / "configs"


def load(name: str) -> dict:
    d = yaml.safe_load((CFG / name).read_text())
    d.pop("settlement", None)
    cr = d.get("contact", {}).get("crossing", {})
    if "slices" in cr:
        cr["slices"] = str(SLICES)
    else:  # shorter run, same peaks (to 0.1%): the wheels start 5.9 m before bearer 2
        d["vehicle"]["start"], d["solver"]["distance"] = "9 m", "15 m"
    return d


def three_d() -> dict:
    """configs/uk_crossing_thesis.yaml: the track of study_site_thesis.yaml (A1, A3) over
    the measured slices, with Table 6.9's rail-pad lateral stiffness."""
    return load("uk_crossing_thesis.yaml")


def no_usp(d):
    d["track"]["trackbed"].pop("usp")
    return d


def no_adjacent(d):
    d["track"]["sleepers"].pop("adjacent_track")
    return d


def adjacent_vertical(d):
    """§6.5's semi-flexible recommendation applied to the rigid bearers: the adjacent
    track's vertical stiffness too, the sum of its two ends (taken equal to this
    bearer's, USP in series), at the long bearers' 6ft end."""
    k = [16.036 * 2, 16.036 * 2, 16.134 + 18.423, 15.132 + 18.423, 13.580 + 10.970, 14.769 + 5.716,
         24.383 + 17.767, 8.283 + 12.669, 16.036 * 2]
    n = len(d["track"]["sleepers"]["mass"])
    d["track"]["sleepers"]["adjacent_track"]["vertical_stiffness"] = (
        ["0 N/m"] * 19 + [f"{v:.3f} kN/mm" for v in k] + ["0 N/m"] * (n - 28))
    return d


def semi_flexible(d):
    """§6.5: semi-flexible bearers (four elements) with the adjacent track's vertical and roll stiffness."""
    d["track"]["sleepers"]["model"] = "semi-flexible"
    return adjacent_vertical(d)


def constant_trackbed(d):
    for side in ("cess", "six_foot"):
        d["track"]["trackbed"][side]["stiffness"] = "22.9 kN/mm"
    return d


def four_axle_train(d):
    """four_axles extends the track by 15 sleepers before and 10 after: so does the roll list."""
    roll = d["track"]["sleepers"]["adjacent_track"]["roll_stiffness"]
    d["track"]["sleepers"]["adjacent_track"]["roll_stiffness"] = ["0 N*m"] * 15 + roll + ["0 N*m"] * 10
    return four_axles(d)


VARIANTS = [
    ("T", "as shipped (A1-A5)", None, "spring"),
    ("A1", "Table 6.8 as the total (no USP in series)", no_usp, "spring"),
    ("A2", "read at the geophone (0.15 m in from the bearer end)", None, "geo"),
    ("A2e", "read at the bearer end", None, "end"),
    ("A3", "no adjacent-track roll stiffness", no_adjacent, "spring"),
    ("A3v", "adjacent track's vertical stiffness too (rigid)", adjacent_vertical, "spring"),
    ("A3s", "semi-flexible bearers, adjacent vertical + roll (§6.5)", semi_flexible, "spring"),
    ("A4", "four axles: trailing bogie + next leading bogie, 7 m apart", four_axle_train, "spring"),
]


def one(d: dict, how: str) -> dict:
    r, prep = run(d)
    cess, six = readout(r, prep, how)
    return {"cess": cess.tolist(), "six": six.tolist(), "p1": float(np.nanmax(r.p1)) / 1e3,
            "p2": float(np.nanmax(r.p2)) / 1e3}


def report(rid: str, what: str, x: dict) -> None:
    dc = pct(x["cess"], T67_CESS)
    x["cess_vs_t67"], x["six_vs_t81"] = dc.tolist(), pct(x["six"], T81_6FT).tolist()
    x["mean_abs_t67"] = float(np.mean(np.abs(dc)))
    print(f"{rid:4s} {what}")
    print(f"     cess b2-7 {fmt(x['cess'])} mm  vs T6.7 {fmtp(dc)} %  (mean |d| {x['mean_abs_t67']:.1f}%)")
    print(f"     6ft  b4-7 {fmt(x['six'][2:])} mm  vs T8.1 {fmtp(x['six_vs_t81'][2:])} %   "
          f"P1/P2 {x['p1']:.1f}/{x['p2']:.1f} kN (T8.1 {T81_P1}/{T81_P2}; "
          f"{pct(x['p1'], T81_P1):+.0f}/{pct(x['p2'], T81_P2):+.0f} %)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--3d", dest="three_d", action="store_true", help="also the 3-D model on the measured slices")
    args = ap.parse_args()
    out: dict = {}
    models = [("VM", lambda: load("study_site_thesis.yaml"))] + ([("3D", three_d)] if args.three_d else [])
    for eng, make in models:
        base = make()
        for rid, what, f, how in VARIANTS:
            log(f"{eng} {rid}: {what}")
            d = copy.deepcopy(base)
            x = one(f(d) if f else d, how)
            report(f"{eng} {rid}", what, x)
            out[f"{eng} {rid}"] = x
        x = one(constant_trackbed(copy.deepcopy(base)), "spring")
        change = pct(out[f"{eng} T"]["six"], x["six"])[2:]
        thesis = pct(T81_6FT, T81_CONST_6FT)[2:]
        print(f"{eng} Table 8.1 6ft change variable vs constant, b4-7: {fmtp(change)} % "
              f"(thesis {fmtp(thesis)} %); P1/P2 constant {x['p1']:.1f}/{x['p2']:.1f} kN")
        out[f"{eng} constant"] = {**x, "six_change": change.tolist(), "thesis_change": thesis.tolist()}
    print(json.dumps(out, allow_nan=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
