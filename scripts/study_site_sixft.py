"""Issue 13, the 6ft acceptance item: is there a bearer reading, consistent with the
thesis's text, that meets both the cess (Table 6.7, measured, within 10% at bearers 2-7)
and the 6ft (Table 8.1, the thesis's model, variable stiffness, within 20% at bearers
4-7) in the vertical model with A1 (the USP in series with Table 6.8)?

    python scripts/study_site_sixft.py [--only ID ...] [--no-fit] [--3d]

Every variant is a modified copy of configs/study_site_thesis.yaml (nothing in configs/
is changed); each run is read at several points across the bearer (right = 6ft):
  cess:  "spring" (rigid: vtirun's end spring, L/sqrt(12)), "seat" (0.75 m), "geo" (0.15 m
         in from the bearer end, 1.225 m, A2), "end" (1.375 m);
  6ft:   "seat" (the 6ft rail seat, 0.75 m; node 4 of §6.5's bearer, "6ft side at node 4",
         Fig. 6.23), "geo" (1.225 m), "end" (the 6ft end of the 2.75 m through-route part,
         1.375 m, where Fig. 6.13's springs act; Table 6.6's "6ft end"), "far" (the far end
         of the 5.99 m long bearer, 4.615 m: on the flexible long bearer, and on a rigid
         bearer its 6ft end plus the roll times 3.24 m).
Beam bearers are read from the node envelopes (linear between nodes).
Sections: 1. Table 6.8's trackbed, one run per bearer model; 2. "variable 1"'s multipliers
from Table 6.4 (plain line, the thesis's model); 3. the semi-flexible (§6.5) and the 5.99 m
flexible long bearer with the cess re-tuned against Table 6.7 by the thesis's §6.3.1 rule
(§6.5: "the trackbed stiffness has been tuned again"), 6ft kept at Table 6.8 (no 6ft
measurement is tabulated); 4. Table 8.1's constant-stiffness case; 5. sensitivities.
Results and conclusion: notes/issue-13-sixft.md. About 2 minutes on an idle machine.
The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_site_diagnosis import (  # noqa: E402
    ADJ_D,
    CFG,
    T67_CESS,
    T81_6FT,
    T81_P1,
    T81_P2,
    beam_at,
    bed_k,
    bidx,
    chain,
    end_offsets,
    fmt,
    fmtp,
    log,
    pct,
    run,
)
from study_site_diagnosis import flexible_long as diagnosis_flexible_long  # noqa: E402
from study_site_diagnosis import set_cess as diagnosis_set_cess  # noqa: E402
from study_site_thesis import adjacent_vertical, load  # noqa: E402

GAUGE, THROUGH, FULL = 1.5, 2.75, 5.99
CESS_READ = {"spring": None, "seat": 0.75, "geo": 1.225, "end": 1.375}
SIX_READ = {"seat": 0.75, "geo": 1.225, "end": 1.375, "far": 1.375 + (FULL - THROUGH)}
LONG = np.arange(19, 28)          # the long bearers (thesis bearers 0-8)
V1 = [0.5, 1.0, 1.5, 1.0, 0.5]    # vtirun's "variable 1" (centre-bound), Fig. 6.8


def base() -> dict:
    return load("study_site_thesis.yaml")


def n_sl(d):
    return len(d["track"]["sleepers"]["mass"])


# ---------------------------------------------------------------- variants

def semi(pattern="constant", vertical=True, overhang=None):
    """§6.5: semi-flexible bearers (four elements, five springs = rigid K_end / 2.5 x the
    pattern), the adjacent track's roll (shipped) and vertical stiffness on the long
    bearers; ``overhang`` the 6ft external element of the long bearers [m]."""
    def f(d):
        sl = d["track"]["sleepers"]
        sl["model"], sl["pattern"] = "semi-flexible", pattern
        if overhang is not None:
            n = n_sl(d)
            cess = (THROUGH - GAUGE) / 2
            sl["six_foot_overhang"] = [f"{overhang if s in LONG else cess} m" for s in range(n)]
            sl["length"] = [f"{GAUGE + cess + overhang if s in LONG else THROUGH} m" for s in range(n)]
        return adjacent_vertical(d) if vertical else d
    return f


def rigid_vertical_only(d):
    """rigid, the adjacent track's vertical stiffness at the 6ft end, no roll."""
    d = adjacent_vertical(d)
    d["track"]["sleepers"]["adjacent_track"]["roll_stiffness"] = "0 N*m"
    return d


def flexible_long(pattern=(1.0, 1.0, 1.0, 1.0), elements=48):
    """The long bearers as the 5.99 m flexible beam of Table 6.1 (3.24 m beyond the
    through part's 6ft end, on the adjacent track's own trackbed, joint neglected as
    Table 6.1); the rest rigid. vtirun's two-end trackbed: the cess end keeps k_c; the
    6ft "end" (every node y > 0) gets k_6 + (k_c + k_6), the adjacent part's two ends as
    stiff as this bearer's (footnote 5), and the 6ft-outer multiplier is chosen so the
    through part's 6ft half keeps k_6; the other four multipliers are ``pattern``. The
    stiffnesses are the totals with the USP in series (A1), so the USP is not added again."""
    beam = diagnosis_flexible_long(pattern, elements, FULL, THROUGH, GAUGE)

    def f(d):
        d = beam(d)
        d["track"]["sleepers"].pop("adjacent_track", None)
        d["track"]["trackbed"].pop("usp")
        return d
    return f


def two_wheelsets(d):
    """Table 6.9 case (a) / §8.4.1 "two wheelset passages": two independent wheelsets,
    the axle load as an external force (no bogie, no body)."""
    v = d["vehicle"]
    v.pop("bogies")
    v.pop("car_body")
    return d


def set_cess(k_b27):
    def f(d):
        return f_adj(diagnosis_set_cess(d, k_b27))
    return f


def f_adj(d):
    """the adjacent track's vertical and roll stiffness recomputed from this trackbed
    (footnote 5: its ends as stiff as this bearer's), where the scenario has them."""
    a = d["track"]["sleepers"].get("adjacent_track")
    if a is None:
        return d
    k = bed_k(d)
    lm = np.isin(np.arange(k.shape[0]), LONG)
    if "roll_stiffness" in a and not isinstance(a["roll_stiffness"], str):
        a["roll_stiffness"] = [float(x) for x in np.where(lm, k[:, 1] * ADJ_D[0] ** 2 + k[:, 0] * ADJ_D[1] ** 2, 0)]
    if "vertical_stiffness" in a and not isinstance(a["vertical_stiffness"], str):
        a["vertical_stiffness"] = [float(x) for x in np.where(lm, k.sum(axis=1), 0)]
    return d


VARIANTS = {
    "T": ("as shipped: rigid, adjacent roll (A3)", None),
    "Rv": ("rigid, adjacent vertical only (no roll)", rigid_vertical_only),
    "RVR": ("rigid, adjacent vertical + roll", adjacent_vertical),
    "S0": ("semi-flexible, constant, adjacent roll only", semi("constant", vertical=False)),
    "S1": ("semi-flexible, constant, adjacent V + R (A3s)", semi("constant")),
    "SV1": ("semi-flexible, variable 1, adjacent V + R, USP (b)", semi(V1)),
    "SV1r": ("semi-flexible, variable 1, adjacent roll only, USP", semi(V1, vertical=False)),
    "F0": ("flexible 5.99 m long bearer, constant, USP (c)", flexible_long()),
    "FV1": ("flexible 5.99 m long bearer, variable 1, USP (c)", flexible_long(tuple(V1[:4]))),
    "SV1w": ("(b) with two independent wheelsets (Table 6.9 a)", chain(semi(V1), two_wheelsets)),
    "Tw": ("as shipped with two independent wheelsets (Table 6.9 a)", two_wheelsets),
}


# ---------------------------------------------------------------- readouts

def rigid_hist(r, prep, y):
    """histories (n_t, 6) at lateral y (right +) of rigid bearers 2-7, and their roll."""
    b = bidx(r)
    a = end_offsets(prep)[b]
    z = r.end_z.reshape(r.end_z.shape[0], -1, 2)[:, b, :]
    roll = (z[:, :, 1] - z[:, :, 0]) / (2 * a)
    return 0.5 * (z[:, :, 0] + z[:, :, 1]) + y * roll, roll


def readouts(r, prep) -> dict:
    """peak [mm] at bearers 2-7: {"cess spring": ..., "6ft seat": ...}."""
    b = bidx(r)
    after = r.time_hist >= r.lead_in_time
    beam = np.zeros(b.size, bool) if r.bearers is None else np.isin(b, r.bearers["node_sleeper"])
    out = {}
    env = r.envelopes["max_displacement"].reshape(-1, 2)[b] * 1e3
    for side, table, sign in (("cess", CESS_READ, -1), ("6ft", SIX_READ, 1)):
        for name, y in table.items():
            v = np.full(6, np.nan)
            if y is None:
                v[~beam] = env[~beam, 0]
            else:
                if np.any(~beam):
                    h, roll = rigid_hist(r, prep, sign * min(y, THROUGH / 2))
                    if y > THROUGH / 2:   # the far end of a rigid long bearer: the joint + roll x 3.24 m
                        h = h + roll * (y - THROUGH / 2)
                    v[~beam] = h[after].max(axis=0)[~beam] * 1e3
                if np.any(beam):
                    for j in np.flatnonzero(beam):
                        sel = r.bearers["node_sleeper"] == b[j]
                        ys = r.bearers["node_y"][sel]
                        if sign * y <= ys.max() + 1e-9 and sign * y >= ys.min() - 1e-9:
                            v[j] = beam_at(r, sign * y)[j]
            out[f"{side} {name}"] = v
    out["p1"], out["p2"] = float(np.nanmax(r.p1)) / 1e3, float(np.nanmax(r.p2)) / 1e3
    return out


def one(d) -> dict:
    r, prep = run(d)
    return readouts(r, prep)


def show(rid, what, x) -> dict:
    print(f"{rid:5s} {what}   P1/P2 {x['p1']:.1f}/{x['p2']:.1f} kN "
          f"({pct(x['p1'], T81_P1):+.0f}/{pct(x['p2'], T81_P2):+.0f} %)")
    rec = {"what": what, "p1": x["p1"], "p2": x["p2"]}
    for k, v in x.items():
        if not k.startswith(("cess", "6ft")) or not np.any(np.isfinite(v)):
            continue
        if k.startswith("cess"):
            d = pct(v, T67_CESS)
            ok = bool(np.all(np.abs(d) <= 10))
            print(f"      {k:11s} {fmt(v)} mm  vs T6.7 {fmtp(d)} %  {'OK' if ok else ''}")
        else:
            d = pct(v, T81_6FT)[2:]
            ok = bool(np.all(np.abs(d) <= 20))
            print(f"      {k:11s} {fmt(v)} mm  b4-7 vs T8.1 {fmtp(d)} %  {'OK' if ok else ''}")
        rec[k] = {"mm": np.round(v, 3).tolist(), "pct": d.tolist(), "ok": ok}
    return rec


T68_CESS = np.array([23.1, 21.1, 18.2, 20.4, 44.8, 9.8])
T81_CONST_6FT = np.array([np.nan, np.nan, 1.38, 0.99, 0.85, 0.61])   # Table 8.1, constant stiffness
T64 = np.array([26.0, -19.0, 1.0])  # Table 6.4, perfect track: variable 1 vs constant, end / centre / loading point [%]


def retune(make, how="cess geo", iterations=6, post=None):
    """§6.5 "the trackbed stiffness has been tuned again following §6.3.1": the cess
    ballast stiffness of bearers 2-7 updated by the thesis's linear rule k <- k z / z_meas
    against Table 6.7 (``iterations`` passes; the thesis stopped below 7% mean, these
    converge to about 1%); the 6ft kept at Table 6.8 (no 6ft measurement is tabulated);
    the adjacent track follows the trackbed (footnote 5); ``post`` edits the scenario
    after that. Returns (k, readouts)."""
    k = T68_CESS.copy()
    for it in range(iterations):
        d = f_adj(make(set_cess(k)(base())))
        x = one(post(d) if post else d)
        err = float(np.mean(np.abs(x[how] / T67_CESS - 1)))
        log(f"  re-tune {it}: mean |d| {100 * err:.1f}%  k {np.round(k, 1)}")
        if it < iterations - 1:
            k = k * x[how] / T67_CESS
    return k, x


def plain_line(pattern):
    """Table 6.3/6.4's plain line (configs/plain_line_freight.yaml on smooth rail, six
    flexible bearer elements as §6.2.2): mean peak at the end, centre and loading point
    of 10 mid-track bearers [mm]."""
    d = yaml.safe_load((CFG / "plain_line_freight.yaml").read_text())
    d["excitation"] = {"kind": "smooth"}
    sl = d["track"]["sleepers"]
    sl["model"], sl["elements"], sl["pattern"] = "flexible", 6, pattern
    d["solver"]["distance"] = "20 m"
    r, _ = run(d)
    bb = r.bearers
    mid = (bb["node_sleeper"] >= 20) & (bb["node_sleeper"] < 30)
    y = np.round(bb["node_y"], 3)
    return np.array([bb["max_deflection"][mid & (y == q)].mean() * 1e3 for q in (-1.25, 0.0, -0.75)])


def fit_variable_1():
    """The thesis gives "variable 1" only as Fig. 6.8; Table 6.4 gives its effect on the
    thesis's own plain-line model (end +26%, centre -19%, loading point +1% against the
    constant support). Grid over (end, centre) multipliers (seats 1; vtirun normalises
    each end's total, so only the ratios matter)."""
    c = plain_line("constant")
    rows = []
    for e in (0.5, 0.6, 0.65, 0.7, 0.8):
        for cc in (1.1, 1.2, 1.3, 1.5):
            dv = 100 * (plain_line([e, 1, cc, 1, e]) / c - 1)
            rows.append((float(np.sqrt(np.mean((dv - T64) ** 2))), e, cc, dv))
    rows.sort(key=lambda t: t[0])
    v1 = 100 * (plain_line("variable 1") / c - 1)
    return c, rows, v1


def static_6_2_1(pattern) -> np.ndarray:
    """§6.2.1's static bearer (configs/bearer_table_6_2.yaml: 2.75 m, seats 0.625 and
    2.125 m, 50 kN/mm/m): mean change [%] of the cess end and cess seat deflection against
    the constant bed over Table 6.2's four load cases."""
    from vtirun.model import bearer as br

    b, seats = br.Bearer(THROUGH), (0.625, 2.125)
    m = br.mesh(b, 110)

    def w(pat, loads):
        k = br.support_springs(m.y, br.pattern_modulus(50e6, pat, seats), b.length)
        st = br.static(b, k, [(seats[0], loads[0]), (seats[1], loads[1])], 110)
        return np.interp([0.0, seats[0]], st.y, st.deflection)

    cases = ((29e3, 29e3), (55e3, 55e3), (88e3, 88e3), (32e3, 64e3))
    return np.mean([100 * (w(pattern, c) / w("constant", c) - 1) for c in cases], axis=0)


def constant_trackbed(d):
    """Table 8.1's baseline: a constant 22.9 kN/mm (under the USP, A1) at both ends, the
    adjacent track's springs recomputed for it."""
    for side in ("cess", "six_foot"):
        d["track"]["trackbed"][side]["stiffness"] = {"table": {"x": ["0 m", "40 m"], "value": ["22.9 kN/mm"] * 2}}
    return d


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", help="variant ids of the Table 6.8 runs (default: all)")
    ap.add_argument("--no-fit", action="store_true", help="skip the Table 6.4 fit; take variable 1 as 0.65 1 1.2 1 0.65")
    ap.add_argument("--3d", dest="three_d", action="store_true",
                    help="also the re-tuned Rfit readings on configs/uk_crossing_thesis.yaml (needs ../shared/data)")
    args = ap.parse_args()
    print(f"Table 6.7 cess b2-7 {fmt(T67_CESS)} mm; Table 8.1 6ft b4-7 {fmt(T81_6FT[2:])} mm, "
          f"P1/P2 {T81_P1}/{T81_P2} kN. OK: every bearer within 10% (cess) / 20% (6ft)")
    out: dict = {}
    print("\n== 1. Table 6.8's trackbed (A1), one run per bearer model, every readout")
    for rid, (what, f) in VARIANTS.items():
        if args.only is not None and rid not in args.only:
            continue
        log(f"{rid}: {what}")
        d = base()
        out[rid] = show(rid, what, one(f(d) if f else d))

    print("\n== 2. 'variable 1' from Table 6.4 (plain line, the thesis's model)")
    if args.no_fit:
        fitted = [0.65, 1.0, 1.2, 1.0, 0.65]
    else:
        log("Table 6.4 fit")
        c, rows, v1 = fit_variable_1()
        print(f"constant [mm] end {c[0]:.3f} centre {c[1]:.3f} load {c[2]:.3f} (thesis 0.683 0.528 0.637)")
        print(f"vtirun 'variable 1' {V1}: end/centre/load {fmtp(v1)} % (thesis {fmtp(T64)} %)")
        for rms, e, cc, dv in rows[:5]:
            print(f"  [{e}, 1, {cc}, 1, {e}]: {fmtp(dv)} %  rms {rms:.1f}")
        fitted = [rows[0][1], 1.0, rows[0][2], 1.0, rows[0][1]]
        out["fit"] = {"vtirun_v1_pct": v1.tolist(), "best": fitted, "rows": [[r[1], r[2], r[0]] for r in rows]}
    print("§6.2.1 (static, 2.75 m bearer on 50 kN/mm/m, Table 6.2's four loads; thesis: 'up to an average of 45%' "
          "at the cess end, 16% under the cess seat), mean change against constant:")
    for pat in (V1, fitted, [0.6, 1.0, 1.3, 1.0, 0.6], [0.8, 1.0, 1.4, 1.0, 0.8]):
        print(f"  {pat}: cess end / cess seat {fmtp(static_6_2_1(pat))} %")

    print("\n== 3. semi-flexible (§6.5), adjacent V + R, USP, cess re-tuned by §6.3.1 against Table 6.7"
          " (R45: the pattern that gives §6.2.1's +45% at the cess end statically; F*: the 5.99 m flexible"
          " long bearer)")
    cases = [("Rc", "constant", "cess geo"), ("Rc", "constant", "cess end"),
             ("Rv1", V1, "cess geo"), ("Rv1", V1, "cess end"),
             ("Rfit", fitted, "cess geo"), ("Rfit", fitted, "cess end"),
             ("Rfit'", [0.8, 1.0, 1.4, 1.0, 0.8], "cess geo"), ("Rfit'", [0.8, 1.0, 1.4, 1.0, 0.8], "cess end"),
             ("R45", [0.6, 1.0, 1.3, 1.0, 0.6], "cess geo"), ("R45", [0.6, 1.0, 1.3, 1.0, 0.6], "cess end"),
             ("Fc", "flexible constant", "cess geo"), ("Fc", "flexible constant", "cess end"),
             ("Fv1", "flexible " + str(V1), "cess end"), ("Ffit", f"flexible {fitted}", "cess end")]
    flex = {"flexible constant": flexible_long(), "flexible " + str(V1): flexible_long(tuple(V1[:4])),
            f"flexible {fitted}": flexible_long(tuple(fitted[:4]))}
    for rid, pat, how in cases:
        key = f"{rid} {how.split()[1]}"
        log(f"{key}: pattern {pat}, re-tuned on the {how}")
        k, x = retune(flex[pat] if isinstance(pat, str) and pat in flex else semi(pat), how)
        print(f"{key}: pattern {pat}; cess re-tuned on the {how}: k b2-7 {fmt(k, 5, 1)} kN/mm "
              f"(x Table 6.8 {fmt(k / T68_CESS, 4, 2)})")
        what = (f"{pat} 5.99 m long bearer, USP" if isinstance(pat, str) and pat in flex
                else f"semi-flexible {pat}, V+R, USP")
        out[key] = show(key, f"{what}, cess re-tuned ({how})", x)
        out[key]["cess_k"] = np.round(k, 2).tolist()

    if args.three_d:
        print("\n== 3b. the same in 3-D (configs/uk_crossing_thesis.yaml), the vertical model's re-tuned cess")
        for key in ("Rfit geo", "Rfit end"):
            log(f"3D {key}")
            d = f_adj(semi(fitted)(set_cess(np.array(out[key]["cess_k"]))(load("uk_crossing_thesis.yaml"))))
            out[f"3D {key}"] = show(f"3D {key}", f"3-D, cess k of {key}", one(d))

    print("\n== 4. Table 8.1's constant-stiffness case (22.9 kN/mm under the USP; no re-tune involved), "
          f"thesis 6ft b4-7 {fmt(T81_CONST_6FT[2:])} mm, P1/P2 151.3/97.2 kN")
    for rid, f in (("T", None), ("RVR", adjacent_vertical), ("S1", semi("constant")), ("SV1", semi(V1)),
                   ("Sfit", semi(fitted)), ("F0", flexible_long())):
        d = constant_trackbed(base())
        d = f_adj(f(d) if f else d)
        x = one(d)
        line = [f"{rid:5s} P1/P2 {x['p1']:.1f}/{x['p2']:.1f}"]
        for k_ in ("6ft seat", "6ft end"):
            line.append(f"{k_} {fmtp(pct(x[k_], T81_CONST_6FT)[2:])} %")
        print("  ".join(line))
        out[f"const {rid}"] = {k_: np.round(x[k_], 3).tolist() for k_ in ("6ft seat", "6ft end", "cess end")}
        out[f"const {rid}"].update(p1=x["p1"], p2=x["p2"])
    rv, rc = np.array(out["Rfit geo"]["6ft seat"]["mm"]), np.array(out["const Sfit"]["6ft seat"])
    print(f"variable (Rfit geo) vs constant (Sfit), 6ft seat b4-7: {fmtp(pct(rv, rc)[2:])} % "
          f"(thesis {fmtp(pct(T81_6FT, T81_CONST_6FT)[2:])} %)")

    print("\n== 5. sensitivities of Rfit (re-tuned on the bearer end)")
    for rid, f in (("6ft x0.9", lambda d: six_scale(d, 0.9)), ("6ft x0.8", lambda d: six_scale(d, 0.8)),
                   ("wing 4.5", lambda d: wing(d, 4.5))):
        k, x = retune(chain(f, semi(fitted)), "cess end")
        out[f"Rfit end {rid}"] = show(f"Rfit end {rid}", f"{rid}", x)
    for o in (0.8, 1.0):   # §6.5: "the length of the external elements at the 6ft side varies along the track"
        k, x = retune(semi(fitted, overhang=o), "cess end")
        out[f"Rfit end overhang {o}"] = show(f"Rfit end 6ft overhang {o}", f"long bearers' 6ft element {o} m", x)
    for a in (0.2, 0.5):   # Table 6.6: the thesis's adjacent vertical spring changes next to nothing on its own
        k, x = retune(semi(fitted), "cess end", post=lambda d, a=a: vertical_scale(d, a))
        out[f"Rfit end V x{a}"] = show(f"Rfit end V x{a}", f"adjacent vertical x {a} (not grounded)", x)
    print(json.dumps(out))
    return 0


def six_scale(d, fac):
    """§6.5/Fig. 6.21: "slightly softer for the 6ft side" (the amount is not in the text)."""
    t = d["track"]["trackbed"]["six_foot"]["stiffness"]["table"]
    for j in range(1, 7):
        t["value"][j] = f"{float(str(t['value'][j]).split()[0]) * fac:.3f} kN/mm"
    return d


def vertical_scale(d, a):
    """the adjacent track's vertical springs x a."""
    at = d["track"]["sleepers"]["adjacent_track"]
    at["vertical_stiffness"] = [float(x) * a for x in at["vertical_stiffness"]]
    return d


def wing(d, mrad):
    """A5: the illustrative trajectory's wing-rail dip angle."""
    d["excitation"]["wing_angle"] = f"{mrad} mrad"
    return d


if __name__ == "__main__":
    raise SystemExit(main())
