"""Issue 13: why vtirun's cess displacements at the study site's bearers 2-7 are below
the geophone measurements of thesis Table 6.7 (a diagnosis, nothing is tuned).

    python scripts/study_site_diagnosis.py [--vertical-only] [--calibrate-long]

Runs the shipped study site (configs/study_site_crossing.yaml, vertical; configs/
uk_crossing_facing.yaml, 3-D on the measured slices; Table 6.8 trackbed) and one
variant per candidate cause, one run at a time, through the Python API. Nothing in
configs/ or vtirun/ is changed: every variant is a modified copy of the scenario dict.
Prints one row per run: cess and 6ft peak displacement at bearers 2-7 [mm] with the
readout used, the difference from Table 6.7 (cess, measured) and from Table 8.1
(6ft, bearers 4-7, the thesis's model), the change from the baseline, P1/P2; then the
geophone-chain factors (candidate 3) and the cess stiffness vtirun would need. The
last line is JSON: {"rows": [...], "geophone_chain": {...}, "calibration": {...}}.
Also: vtirun against the thesis's own model on plain line (Table 6.4), and the sign of
Table 8.1's constant-vs-variable 6ft change. About 2.5 minutes on the 2-core machine
(1.5 with --vertical-only, 2 more with --calibrate-long).

Readouts: "spring" = vtirun's sleeper-end output (the trackbed spring at length/sqrt(12)
= 0.794 m from the centre, or the beam bearer's spring mean); "seat" = the rail seat
(0.75 m); "geo" = the geophone, assumed 0.15 m in from the bearer edge (1.225 m;
§6.1.2 "some distance away from bearer edge", Le Pen [123] not available); "end" =
the bearer end (1.375 m). Rigid bearers: z_s + y * roll from the two end springs.

Assumptions (each one a variant's parameter, stated where used):
- Mark IV coach 23.0 m long with bogie centres 16.0 m and 2.6 m wheelbase, so the
  trailing bogie of one coach and the leading bogie of the next are 7.0 m apart (the
  thesis gives no coach dimensions); Class 91: 3.35 m wheelbase, 10.5 m bogie
  centres (§6.1.2), 19.4 m long, axle load 1.32 x Mark IV (§8.2); rear vehicle taken
  as a 19.4 m DVT with 12 m bogie centres;
- the long bearers are the shipped scenario's 394 kg bearers (sleepers 19-27, thesis
  bearers 0-8); Table 6.1: 5.99 m = 2.75 m through part + 3.24 m adjacent part;
  footnote 5 of §6.2.3: the adjacent track's ends as stiff as this bearer's, its 6ft
  end nearest the joint; its two springs at 3.24/2 -+ 3.24/sqrt(12) from the joint;
- USP 53.5 kN/mm per bearer end (§6.3.2).
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from scipy import signal

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vtirun.build import prepare  # noqa: E402
from vtirun.config import load as cload  # noqa: E402
from vtirun.post.solution import postprocess  # noqa: E402
from vtirun.solver.coupled import solve  # noqa: E402

CFG = ROOT / "configs"
SLICES = (ROOT / ".." / "shared" / "data" / "uk_crossing" / "uk_crossing.slcs").resolve()
VM, D3 = "study_site_crossing.yaml", "uk_crossing_facing.yaml"

XB = np.array([14.91, 15.62, 16.33, 17.04, 17.75, 18.46])           # thesis bearers 2-7
T67_CESS = np.array([1.232, 1.287, 1.756, 2.128, 1.210, 1.819])      # Table 6.7, measured [mm]
T68_CESS = np.array([23.1, 21.1, 18.2, 20.4, 44.8, 9.8])             # Table 6.8 [kN/mm]
T81_6FT = np.array([np.nan, np.nan, 1.62, 1.46, 0.76, 0.77])         # Table 8.1, variable stiffness [mm]
T81_P1, T81_P2 = 147.6, 101.8                                        # Table 8.1 [kN]
Y_READ = {"spring": None, "seat": 0.75, "geo": 1.225, "end": 1.375}
USP = 53.5e6
ADJ_D = (3.24 / 2 - 3.24 / np.sqrt(12), 3.24 / 2 + 3.24 / np.sqrt(12))
LONG_MASS = 394.0


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------- scenarios and runs

def base(name: str) -> dict:
    d = yaml.safe_load((CFG / name).read_text())
    d.pop("settlement", None)
    cr = d.get("contact", {}).get("crossing", {})
    if "slices" in cr:
        cr["slices"] = str(SLICES)
    if name == VM:  # shorter run, same peaks (to 0.1%): the wheels start 5.9 m before bearer 2
        d["vehicle"]["start"], d["solver"]["distance"] = "9 m", "15 m"
    return d


def run(d: dict):
    text = yaml.safe_dump(d, sort_keys=False)
    sc, src = cload.loads(text, str(ROOT / "scripts" / "_diagnosis.yaml"))
    prep = prepare(sc, src, CFG)
    sol = solve(prep.problem)
    return postprocess(sc, prep, sol, text), prep


def bed_k(d: dict) -> np.ndarray:
    sc, src = cload.loads(yaml.safe_dump(d, sort_keys=False), str(ROOT / "scripts" / "_diagnosis.yaml"))
    return prepare(sc, src, CFG).problem.track.bed_k.copy()


def masses(d):
    return np.array([float(str(m).split()[0]) for m in d["track"]["sleepers"]["mass"]])


def bidx(r):
    return np.array([int(np.argmin(np.abs(r.sleeper_x - x))) for x in XB])


# ---------------------------------------------------------------- variants

def extend(d, n_back=15, n_front=10):
    """more plain sleepers before and after (x of the crossing bearers unchanged)."""
    sl = d["track"]["sleepers"]
    sl["first"] = f"{-n_back * 0.71:.4f} m"
    sl["count"] += n_back + n_front
    sl["mass"] = [sl["mass"][0]] * n_back + sl["mass"] + [sl["mass"][-1]] * n_front
    return d


def four_axles(d, gap=7.0):
    """candidate 1: trailing bogie of the middle coach + leading bogie of the next
    (§6.3.2), bogie centres `gap` apart, on one body of 2 x 17150 kg."""
    d = extend(d)
    v = d["vehicle"]
    m = v["wheelsets"][0]["mass"]
    v["wheelsets"] = [{"x": f"{x:.3f} m", "mass": m} for x in (0.0, -2.6, -gap, -gap - 2.6)]
    b1 = copy.deepcopy(v["bogies"][0])
    b1["x"], b1["wheelsets"] = f"{-1.3 - gap:.3f} m", [2, 3]
    v["bogies"].append(b1)
    v["car_body"]["mass"] = "34300 kg"
    three_d = d.get("contact", {}).get("model") == "profiles"
    v["start"], d["solver"]["distance"] = ("6 m", "27 m") if three_d else ("9 m", "22 m")
    return d


def support_offset(a):
    def f(d):
        d["track"]["sleepers"]["support_offset"] = f"{a} m"
        return d
    return f


def adjacent(vertical=True, roll=True):
    """Fig. 6.13 as the thesis adds it: vertical k_c + k_6 at the 6ft end and roll
    k_6 d1^2 + k_c d2^2, uncoupled, on the long bearers."""
    def f(d):
        k, lm = bed_k(d), np.isclose(masses(d), LONG_MASS)
        kv = np.where(lm, k.sum(axis=1), 0.0) if vertical else 0 * lm
        kr = np.where(lm, k[:, 1] * ADJ_D[0] ** 2 + k[:, 0] * ADJ_D[1] ** 2, 0.0) if roll else 0 * lm
        d["track"]["sleepers"]["adjacent_track"] = {"vertical_stiffness": [float(x) for x in kv],
                                                    "roll_stiffness": [float(x) for x in kr]}
        return d
    return f


def coupled_adjacent(d, through=2.75):
    """The long bearer rigidly joined to its adjacent part: the part's two springs at
    their real lever arms, i.e. sum k at their centroid plus roll about it (the thesis's
    uncoupled V + R drops the sum k d term). vtirun puts the adjacent spring at a rigid
    bearer's 6ft end (length / 2), so the length becomes 2 x centroid; support offset
    and roll inertia stay those of the 2.75 m part."""
    k, lm = bed_k(d), np.isclose(masses(d), LONG_MASS)
    sl = d["track"]["sleepers"]
    kc, k6 = k[:, 0], k[:, 1]
    dbar = (k6 * ADJ_D[0] + kc * ADJ_D[1]) / (k6 + kc)
    kv = np.where(lm, kc + k6, 0.0)
    kr = np.where(lm, k6 * (ADJ_D[0] - dbar) ** 2 + kc * (ADJ_D[1] - dbar) ** 2, 0.0)
    sl["length"] = [f"{x:.4f} m" for x in np.where(lm, 2 * (through / 2 + dbar), through)]
    sl.setdefault("support_offset", f"{through / np.sqrt(12):.5f} m")
    sl["roll_inertia"] = [f"{m * through ** 2 / 12:.3f} kg*m^2" for m in masses(d)]
    sl["adjacent_track"] = {"vertical_stiffness": [float(x) for x in kv], "roll_stiffness": [float(x) for x in kr]}
    return d


def flexible_long(pattern=(1.0, 1.0, 1.0, 1.0), elements=48, full=5.99, through=2.75, gauge=1.5):
    """The long bearers as what they are (Table 6.1): flexible concrete beams 5.99 m
    long, 3.24 m of it beyond the through track's 6ft end on the adjacent track's own
    trackbed (joint neglected, as Table 6.1). vtirun spreads the 6ft end's stiffness
    over the nodes y > 0, so that end gets k_6 + (k_c + k_6) and the 6ft-outer
    multiplier is set so the through part's 6ft half keeps k_6; the other four
    multipliers are `pattern` (Fig. 6.8: constant, or variable 1 = 0.5 1 1.5 1)."""
    def f(d):
        k, lm = bed_k(d), np.isclose(masses(d), LONG_MASS)
        sl = d["track"]["sleepers"]
        cess_out = (through - gauge) / 2
        kc, k6 = k[:, 0], k[:, 1]
        right = np.where(lm, 2 * k6 + kc, k6)
        m0, m1, m2, m3 = pattern
        edge = gauge / 2 + 0.15
        inner = m2 * (gauge / 2 - 0.15) + m3 * 0.3
        x = np.where(lm, (1 - k6 / right) * inner / (k6 / right * (full - gauge / 2 - cess_out - edge)
                                                      - (through / 2 - edge)), m0)
        sl["model"] = ["flexible" if l_ else "rigid" for l_ in lm]
        sl["elements"] = elements
        sl["six_foot_overhang"] = [f"{(full - gauge - cess_out) if l_ else cess_out:.4f} m" for l_ in lm]
        sl["pattern"] = [[m0, m1, m2, m3, float(xx)] if l_ else "constant" for l_, xx in zip(lm, x)]
        sl["mass"] = [f"{2500 * 0.295 * 0.165 * full:.1f} kg" if l_ else f"{m} kg" for l_, m in zip(lm, masses(d))]
        sl["length"] = [f"{full if l_ else through} m" for l_ in lm]
        tb = d["track"]["trackbed"]
        tb["cess"]["stiffness"] = [float(v) for v in kc]
        tb["six_foot"]["stiffness"] = [float(v) for v in right]
        return d
    return f


def semi_flexible(pattern, vertical, roll):
    """§6.5: semi-flexible bearers (four elements, springs K_end / 2.5 x pattern) with the
    adjacent track's vertical and roll stiffness."""
    def f(d):
        d["track"]["sleepers"]["model"] = "semi-flexible"
        d["track"]["sleepers"]["pattern"] = pattern
        return adjacent(vertical, roll)(d) if (vertical or roll) else d
    return f


def usp_in_series(d):
    """Table 6.8 in series with a 53.5 kN/mm USP once more (§6.3.2 says Table 6.8 is
    already the total, trackbed + USP: this is the double-counting reading)."""
    for side in ("cess", "six_foot"):
        t = d["track"]["trackbed"][side]["stiffness"]["table"]
        t["value"] = [f"{k * USP / (k + USP) / 1e6:.4f} kN/mm"
                      for k in (float(str(v).split()[0]) * 1e6 for v in t["value"])]
    return d


def pads(k):
    def f(d):
        d["track"]["pads"]["vertical_stiffness"] = f"{k} kN/mm"
        return d
    return f


def sections(factor=None):
    """the crossing rail's section properties: removed (None) or I scaled."""
    def f(d):
        if factor is None:
            d["track"]["rail_sections"] = []
            return d
        for st in d["track"]["rail_sections"][0]["stations"]:
            if "i_vertical" in st:
                v, u = str(st["i_vertical"]).split(" ", 1)
                st["i_vertical"] = f"{float(v) * factor:g} {u}"
        return d
    return f


def set_cess(d, k_b27):
    t = d["track"]["trackbed"]["cess"]["stiffness"]["table"]
    for j, k in enumerate(k_b27):
        t["value"][1 + j] = f"{k:.3f} kN/mm"
    return d


def chain(*fs):
    def f(d):
        for g in fs:
            d = g(d)
        return d
    return f


# ---------------------------------------------------------------- readouts

def end_offsets(prep):
    sup = prep.problem.track.supports
    a = np.full(prep.problem.track.sleeper_x.size, np.nan)
    for k in range(sup.k.size):
        if sup.end[k] % 2 == 1:
            a[sup.end[k] // 2] = sup.y[k]
    return a


def rigid_at(r, prep, y):
    """peak [mm] at lateral position y (right +) of rigid bearers 2-7."""
    b = bidx(r)
    a = end_offsets(prep)[b]
    z = r.end_z.reshape(r.end_z.shape[0], -1, 2)[:, b, :]
    hist = 0.5 * (z[:, :, 0] + z[:, :, 1]) + y * (z[:, :, 1] - z[:, :, 0]) / (2 * a)
    return hist[r.time_hist >= r.lead_in_time].max(axis=0) * 1e3


def beam_at(r, y):
    """peak [mm] of the beam bearers 2-7 at y (node envelope, interpolated)."""
    bb = r.bearers
    out = []
    for k in bidx(r):
        sel = bb["node_sleeper"] == k
        ys, v = bb["node_y"][sel], bb["max_deflection"][sel]
        o = np.argsort(ys)
        out.append(np.interp(y, ys[o], v[o]) * 1e3)
    return np.array(out)


def readout(r, prep, how):
    e = r.envelopes["max_displacement"].reshape(-1, 2)[bidx(r)] * 1e3
    if how == "spring":
        return e[:, 0], e[:, 1]
    y = Y_READ[how]
    if r.bearers is not None and np.all(np.isin(bidx(r), r.bearers["node_sleeper"])):
        return beam_at(r, -y), beam_at(r, y)
    return rigid_at(r, prep, -y), rigid_at(r, prep, y)


# ---------------------------------------------------------------- candidate 3: geophone chain

CLASS91, MARK4, DVT = (19.4, 10.5, 3.35, 1.32), (23.0, 16.0, 2.6, 1.0), (19.4, 12.0, 2.6, 1.0)


def consist(n_coaches=9):
    off, fac, front, groups = [], [], 0.0, []
    for length, bc, wb, f in [CLASS91] + [MARK4] * n_coaches + [DVT]:
        mid, axles = front + length / 2, []
        for bog in (mid - bc / 2, mid + bc / 2):
            for a in (bog - wb / 2, bog + wb / 2):
                axles.append(len(off))
                off.append(a)
                fac.append(f)
        groups.append(axles)
        front += length
    mid = 1 + n_coaches // 2
    return np.array(off), np.array(fac), groups[mid][2:] + groups[mid + 1][:2]


def geophone(z, fs, kind):
    if kind == "raw":
        return z
    v = np.gradient(z) * fs
    if kind == "zero-phase":   # 4th-order Butterworth band-pass 1-250 Hz on velocity, forward-backward
        vf = signal.sosfiltfilt(signal.butter(4, [1.0, 250.0], btype="bandpass", fs=fs, output="sos"), v)
    else:                      # "causal": a 1 Hz moving-coil geophone (zeta 0.7) and a 250 Hz low-pass
        w0 = 2 * np.pi
        b, a = signal.bilinear([1, 0, 0], [1, 1.4 * w0, w0 ** 2], fs)
        vf = signal.sosfilt(signal.butter(4, 250.0, fs=fs, output="sos"), signal.lfilter(b, a, v))
    disp = np.cumsum(vf) / fs  # integrated, then the drift removed by a 1 Hz high-pass
    return signal.sosfiltfilt(signal.butter(2, 1.0, btype="highpass", fs=fs, output="sos"), disp)


def geophone_chain():
    """The bearer history under one Mark IV axle (vertical model), superposed over the
    whole train (a linear track), through the geophone chain; the peak under the
    middle coach's trailing bogie + the next leading bogie, and that peak minus the
    lowest level within 8 m either side (peak-to-trough)."""
    d = extend(base(VM))
    v = d["vehicle"]
    v["wheelsets"] = [{"x": "0 m", "mass": "1850 kg"}]
    v.pop("bogies")
    v.pop("car_body")
    v["axle_load"], v["start"], d["solver"]["distance"] = "114.34 kN", "4 m", "24 m"
    r, _ = run(d)
    fs = 1.0 / (r.time_hist[1] - r.time_hist[0])
    xw = np.interp(r.time_hist, r.time, r.wheel_x[:, 0])
    z = r.end_z.reshape(len(r.time_hist), -1, 2)
    off, fac, pair = consist()
    xs = off[pair]
    out = {}
    for _j, (k, xb) in enumerate(zip(bidx(r), XB)):
        s, g = xw - xb, z[:, k, 0]
        pad = 4.0
        t = np.arange(0, (off.max() + s[-1] - s[0] + 2) / 33.0 + 2 * pad, 1 / fs)
        xf = s[0] - 1 + 33.0 * (t - pad)
        zz = sum(f * np.interp(xf - o, s, g, left=0.0, right=0.0) for o, f in zip(off, fac))
        sel = (xf > xs.min() - 3) & (xf < xs.max() + 3)
        lo = (xf > xs.min() - 11) & (xf < xs.min() - 3)
        hi = (xf > xs.max() + 3) & (xf < xs.max() + 11)
        raw = zz[sel].max()
        for kind in ("raw", "zero-phase", "causal"):
            zf = geophone(zz, fs, kind)
            pk = zf[sel].max()
            out.setdefault(f"{kind} peak", []).append(pk / raw)
            out.setdefault(f"{kind} peak-to-trough", []).append((pk - min(zf[lo].min(), zf[hi].min())) / raw)
        out.setdefault("4 axles raw / 1 axle", []).append(raw / g.max())
    return {k: np.round(v, 3).tolist() for k, v in out.items()}


# ---------------------------------------------------------------- the runs

def runs(three_d: bool):
    """(id, candidate, scenario, variant, readouts)."""
    bounce = support_offset(0.01)
    rows = [
        ("B", "baseline", VM, None, ("spring", "seat", "geo", "end")),
        ("C1", "4 axles: trailing bogie + next leading bogie (§6.3.2)", VM, four_axles, ("spring",)),
        ("C4a", "trackbed springs at 0.3 m (less trackbed roll)", VM, support_offset(0.3), ("spring", "geo")),
        ("C4b", "no trackbed roll, Eq. 5.16-5.18 (springs at 0.01 m)", VM, bounce, ("spring", "geo", "end")),
        ("C4c", "adjacent roll only, uncoupled (§6.2.3 rigid)", VM, adjacent(False, True), ("spring", "geo")),
        ("C4d", "adjacent vertical only at 6ft end", VM, adjacent(True, False), ("spring", "geo")),
        ("C4e", "adjacent vertical + roll, uncoupled (Fig. 6.13)", VM, adjacent(True, True), ("spring", "geo")),
        ("C4f", "long bearer rigidly joined (adjacent springs coupled)", VM, coupled_adjacent, ("spring", "geo")),
        ("C4g", "flexible 5.99 m long bearers, constant (Table 6.1)", VM, flexible_long(), ("spring", "geo")),
        ("C4h", "flexible 5.99 m long bearers, variable 1 (§6.5)", VM, flexible_long((0.5, 1.0, 1.5, 1.0)),
         ("spring", "geo", "end")),
        ("C4i", "semi-flexible variable 1 + adjacent V+R (§6.5)", VM, semi_flexible("variable 1", True, True),
         ("spring", "end")),
        ("C4j", "USP 53.5 kN/mm in series with Table 6.8 again", VM, usp_in_series, ("spring", "geo")),
        ("C4k", "pads 35 kN/mm", VM, pads(35), ("spring",)),
        ("C4l", "pads 140 kN/mm", VM, pads(140), ("spring",)),
        ("C5a", "crossing rail sections removed", VM, sections(None), ("spring",)),
        ("C5b", "crossing rail I x 2", VM, sections(2.0), ("spring",)),
        ("C5c", "crossing rail I x 4", VM, sections(4.0), ("spring",)),
        ("K1", "no trackbed roll + long bearer rigidly joined", VM, chain(bounce, coupled_adjacent),
         ("spring", "geo", "end")),
        ("K3", "adjacent roll + USP again (fit, not grounded)", VM, chain(usp_in_series, adjacent(False, True)),
         ("spring", "geo")),
    ]
    if three_d:
        rows += [
            ("B", "baseline", D3, None, ("spring", "geo", "end")),
            ("C1", "4 axles", D3, four_axles, ("spring",)),
            ("C4b", "no trackbed roll (springs at 0.01 m)", D3, bounce, ("spring", "geo")),
            ("C4f", "long bearer rigidly joined", D3, coupled_adjacent, ("spring", "geo")),
            ("C4g", "flexible 5.99 m long bearers, constant", D3, flexible_long(), ("spring", "geo")),
            ("C4h", "flexible 5.99 m long bearers, variable 1", D3, flexible_long((0.5, 1.0, 1.5, 1.0)),
             ("spring", "geo", "end")),
            ("C4j", "USP in series again", D3, usp_in_series, ("spring", "geo")),
            ("C5a", "crossing rail sections removed", D3, sections(None), ("spring",)),
            ("C5b", "crossing rail I x 2", D3, sections(2.0), ("spring",)),
            ("C5c", "crossing rail I x 4", D3, sections(4.0), ("spring",)),
            ("K1", "no trackbed roll + long bearer rigidly joined", D3, chain(bounce, coupled_adjacent),
             ("spring", "geo", "end")),
            ("K3", "adjacent roll + USP again (fit)", D3, chain(usp_in_series, adjacent(False, True)), ("spring", "geo")),
        ]
    return [r_ for r_ in rows if r_[4]]


def pct(a, b):
    return np.round(100 * (np.asarray(a) / np.asarray(b) - 1), 1)


def fmt(v, w=6, p=3):
    return " ".join("   -  " if not np.isfinite(x) else f"{x:{w}.{p}f}" for x in v)


def fmtp(v):
    return " ".join("   - " if not np.isfinite(x) else f"{x:+5.0f}" for x in v)


def plain_line_check():
    """Table 6.3/6.4 (the thesis's model, plain line, constant trackbed, perfect track):
    bearer end 0.683, centre 0.528, under the loading point 0.637 mm. vtirun: the shipped
    plain_line_freight.yaml (pads 140 kN/mm assumed there) on smooth rail, 6 flexible
    bearer elements as §6.2.2; mean over 20 mid-track bearers."""
    d = yaml.safe_load((CFG / "plain_line_freight.yaml").read_text())
    d["excitation"] = {"kind": "smooth"}
    d["track"]["sleepers"]["model"], d["track"]["sleepers"]["elements"] = "flexible", 6
    r, _ = run(d)
    bb = r.bearers
    mid = (bb["node_sleeper"] >= 25) & (bb["node_sleeper"] < 45)
    y = np.round(bb["node_y"], 3)
    at = {q: float(bb["max_deflection"][mid & (y == q)].mean() * 1e3) for q in (-1.25, 0.0, -0.75)}
    return {"vtirun_mm": {"end": round(at[-1.25], 3), "centre": round(at[0.0], 3), "loading_point": round(at[-0.75], 3)},
            "thesis_mm": {"end": 0.683, "centre": 0.528, "loading_point": 0.637}}


T81_CONST_6FT = np.array([np.nan, np.nan, 1.38, 0.99, 0.85, 0.61])   # Table 8.1 baseline (constant)


def constant_vs_variable():
    """Table 8.1: 6ft change variable vs constant stiffness at bearers 4-7 (thesis +17 +47
    -11 +26 %); the constant value is not given, 22.9 kN/mm (the reference) assumed."""
    def const(d):
        for side in ("cess", "six_foot"):
            d["track"]["trackbed"][side]["stiffness"] = "22.9 kN/mm"
        return d
    cases = [("B", None, "spring"), ("C4b", support_offset(0.01), "geo"), ("C4c", adjacent(False, True), "spring"),
             ("C4f", coupled_adjacent, "geo"), ("C4h", flexible_long((0.5, 1.0, 1.5, 1.0)), "seat")]
    out = {"thesis_pct": pct(T81_6FT, T81_CONST_6FT)[2:].tolist()}
    for rid, f, how in cases:
        six = []
        for g in (lambda d: d, const):
            d = g(base(VM))
            d = f(d) if f is not None else d
            r, prep = run(d)
            six.append(readout(r, prep, how)[1])
        out[f"{rid} {how}"] = pct(six[0], six[1])[2:].tolist()
    return out


def nan_to_none(x):
    if isinstance(x, dict):
        return {k: nan_to_none(v) for k, v in x.items()}
    if isinstance(x, list):
        return [nan_to_none(v) for v in x]
    return None if isinstance(x, float) and not np.isfinite(x) else x


def calibration():
    """cess stiffness at bearers 2-7 that makes the baseline vertical model (spring
    readout, Table 6.8 6ft) hit Table 6.7: k <- k (z / z_meas)^2, six passes."""
    k = T68_CESS.copy()
    for _ in range(7):
        r, prep = run(set_cess(base(VM), k))
        z = readout(r, prep, "spring")[0]
        k = k * (z / T67_CESS) ** 2
    r, prep = run(set_cess(base(VM), k))
    return k, readout(r, prep, "spring")[0]


def calibration_long():
    k = T68_CESS.copy()
    for _ in range(4):
        r, prep = run(flexible_long((0.5, 1.0, 1.5, 1.0))(set_cess(base(VM), k)))
        k = k * (readout(r, prep, "geo")[0] / T67_CESS) ** 2
    r, prep = run(flexible_long((0.5, 1.0, 1.5, 1.0))(set_cess(base(VM), k)))
    return k, readout(r, prep, "geo")[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vertical-only", action="store_true", help="skip the 3-D runs")
    ap.add_argument("--calibrate-long", action="store_true",
                    help="also calibrate the flexible long-bearer model (about 45 s more)")
    args = ap.parse_args()
    t_start = time.time()
    table, baseline = [], {}
    for rid, what, model, variant, reads in runs(not args.vertical_only):
        eng = "3D" if model == D3 else "VM"
        log(f"{eng} {rid}: {what}")
        d = base(model)
        if variant is not None:
            d = variant(d)
        r, prep = run(d)
        for how in reads:
            cess, six = readout(r, prep, how)
            if rid == "B" and how == "spring":
                baseline[eng] = cess
            table.append(dict(id=rid, engine=eng, what=what, readout=how, cess=np.round(cess, 3).tolist(),
                              cess_vs_t67=pct(cess, T67_CESS).tolist(), cess_vs_base=pct(cess, baseline[eng]).tolist(),
                              six=np.round(six, 3).tolist(), six_vs_t81=pct(six, T81_6FT).tolist(),
                              p1=round(float(np.nanmax(r.p1)) / 1e3, 1), p2=round(float(np.nanmax(r.p2)) / 1e3, 1)))
    log("geophone chain")
    gc = geophone_chain()
    log("plain line (Table 6.4) and Table 8.1 sign check")
    pl = plain_line_check()
    cv = constant_vs_variable()
    log("calibration")
    k_need, z_cal = calibration()
    cal = {"baseline_vm_spring": {"cess_kN_per_mm": np.round(k_need, 1).tolist(),
                                  "ratio_to_t68": np.round(k_need / T68_CESS, 2).tolist(),
                                  "residual_pct": pct(z_cal, T67_CESS).tolist()}}
    if args.calibrate_long:
        k2, z2 = calibration_long()
        cal["flexible_long_variable1_vm_geo"] = {"cess_kN_per_mm": np.round(k2, 1).tolist(),
                                                 "ratio_to_t68": np.round(k2 / T68_CESS, 2).tolist(),
                                                 "residual_pct": pct(z2, T67_CESS).tolist()}

    print("Study site, bearers 2-7. cess vs Table 6.7 (measured), 6ft b4-7 vs Table 8.1 (thesis model, "
          f"P1/P2 {T81_P1}/{T81_P2} kN); 'vs base' = vs the same engine's baseline spring readout.")
    print(f"Table 6.7 cess [mm]: {fmt(T67_CESS)}   Table 8.1 6ft b4-7 [mm]: {fmt(T81_6FT[2:])}")
    hdr = f"{'id':4s} {'eng':3s} {'read':6s} | {'cess b2..b7 [mm]':41s} | {'vs T6.7 [%]':35s} | {'vs base [%]':35s}"
    print(hdr)
    print("     " + " " * 10 + f"| {'6ft b2..b7 [mm]':41s} | {'6ft b4-7 vs T8.1 [%]':35s} | P1/P2 [kN]")
    print("-" * len(hdr))
    last = None
    for x in table:
        if (x["id"], x["engine"]) != last:
            print(f"{x['id']} ({x['engine']}): {x['what']}")
            last = (x["id"], x["engine"])
        print(f"{x['id']:4s} {x['engine']:3s} {x['readout']:6s} | {fmt(x['cess'])} | {fmtp(x['cess_vs_t67'])} | "
              f"{fmtp(x['cess_vs_base'])}")
        print(f"{'':15s}| {fmt(x['six'])} | {fmtp(x['six_vs_t81'][2:]):23s} | {x['p1']:.1f} / {x['p2']:.1f}")
    print("\nCandidate 3, geophone chain on a full train (Class 91 + 9 Mark IV + DVT, 33 m/s), cess, ratio to the "
          "raw peak under the same 4 axles, bearers 2-7:")
    for k, v in gc.items():
        print(f"  {k:28s} {fmt(v, 6, 3)}")
    print("\nPlain line, Table 6.4 (thesis model) vs vtirun [mm]: " + ", ".join(
        f"{k} {pl['vtirun_mm'][k]:.3f} vs {pl['thesis_mm'][k]:.3f}" for k in pl["thesis_mm"]))
    print("Table 8.1 6ft change variable vs constant (22.9 kN/mm), bearers 4-7 [%]:")
    for k, v in cv.items():
        print(f"  {k:12s} {fmtp(v)}")
    print("\nCess stiffness [kN/mm] that makes vtirun hit Table 6.7 (Table 6.8's 6ft kept):")
    for k, v in cal.items():
        print(f"  {k:34s} k {fmt(v['cess_kN_per_mm'], 6, 1)} | x Table 6.8 {fmt(v['ratio_to_t68'], 5, 2)} | "
              f"residual % {fmtp(v['residual_pct'])}")
    log(f"done in {time.time() - t_start:.0f} s")
    print(json.dumps(nan_to_none({"rows": table, "geophone_chain": gc, "calibration": cal, "plain_line": pl,
                                  "constant_vs_variable_6ft": cv,
                                  "t67_cess": T67_CESS.tolist(), "t81_six": T81_6FT.tolist(),
                                  "t81_p1_p2": [T81_P1, T81_P2]}), allow_nan=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
