"""Thesis Table 6.6: fully flexible vs semi-flexible vs rigid bearer (§6.2.3).

    python scripts/table_6_6.py

Prints vtirun's displacements under the cess load, under the 6ft load and at the
6ft end of the through-route part (passenger loads, "variable 2" trackbed, no /
vertical / roll / vertical + roll adjacent-track stiffness) next to the thesis's,
each with its difference w.r.t. its own fully flexible model, (x - flexible) /
flexible, as the thesis gives them; then the rows that two other readings change: the
literal "k d" roll stiffness, and the semi-flexible springs on vtirun's unscaled
pattern multipliers. The assumptions are in vtirun.model.bearer.table_6_6. The last
line is JSON: {"ours": .., "ours_k_d": .., "ours_semi_unscaled": .., "thesis": ..,
"thesis_percent": ..}, displacements in mm.
"""

from __future__ import annotations

import json

import numpy as np

from vtirun import bearer_study as bs
from vtirun.model import bearer as br

COLUMNS = ("cess load", "6ft load", "6ft end")


def percent(row: np.ndarray, flexible: np.ndarray) -> np.ndarray:
    return 100 * (row - flexible) / flexible


def main() -> int:
    ours = bs.table_6_6()
    others = {"roll = sum k d (the thesis's words taken literally)": bs.table_6_6(roll="k d"),
              "semi-flexible springs K_end / 2.5 x vtirun's multipliers as they are": bs.table_6_6(semi_scaled=False)}
    k_end = 50e6 * bs.THROUGH / 2
    offset = bs.ADJACENT / np.sqrt(12)
    d = [bs.ADJACENT / 2 - offset, bs.ADJACENT / 2 + offset]
    vertical, roll = br.adjacent_stiffness([k_end, k_end], d)
    print(f"K_end = {k_end / 1e6:.2f} MN/m; adjacent track: vertical {vertical / 1e6:.1f} MN/m, roll "
          f"{roll / 1e6:.0f} MN m/rad (k d^2, d = {d[0]:.3f}, {d[1]:.3f} m; k d reading: "
          f"{br.adjacent_stiffness([k_end, k_end], d, 'k d')[1] / 1e6:.0f})")
    thesis = {k: np.asarray(v) for k, v in bs.TABLE_6_6_THESIS.items()}
    head = " ".join(f"{c:>15}" for c in COLUMNS)
    print(f"{'displacement [mm]':<20} | {'vtirun':^47} | {'thesis Table 6.6':^47}")
    print(f"{'':<20} | {head} | {head}")
    for name, row in ours.items():
        if name == "fully flexible":
            mine = " ".join(f"{v * 1e3:15.3f}" for v in row)
            theirs = " ".join(f"{v * 1e3:15.2f}" for v in thesis[name])
        else:
            mine = " ".join(f"{v * 1e3:8.3f} {p:+5.0f}%" for v, p in zip(row, percent(row, ours["fully flexible"])))
            theirs = " ".join(f"{v * 1e3:8.2f} {p:+5.0f}%" for v, p in zip(thesis[name],
                                                                         bs.TABLE_6_6_THESIS_PERCENT[name]))
        print(f"{name:<20} | {mine} | {theirs}")
    for title, other in others.items():
        print(f"{title}, the rows it changes:")
        for name, row in other.items():
            if not np.allclose(row, ours[name], rtol=1e-9, atol=0.0):
                print(f"{name:<20} | " + " ".join(f"{v * 1e3:8.3f} {p:+5.0f}%" for v, p in
                                                  zip(row, percent(row, other["fully flexible"]))))
    mm = lambda table: {k: [round(float(v) * 1e3, 4) for v in row] for k, row in table.items()}  # noqa: E731
    kd, unscaled = others.values()
    print(json.dumps({"ours": mm(ours), "ours_k_d": mm(kd), "ours_semi_unscaled": mm(unscaled), "thesis": mm(thesis),
                      "thesis_percent": bs.TABLE_6_6_THESIS_PERCENT}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
