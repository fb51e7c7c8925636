"""The HDF5 run file: the only module that knows its layout.

Layout (every dataset has a ``unit`` attribute; ``""`` for counts and indices)::

    /                      attrs: format, vtirun_version, name, created_utc,
                                  six_foot_side, filter_cutoff [Hz]
    /scenario              the scenario YAML text
    /time                  (n_t,) s
    /wheels/x              (n_t, n_w) m        wheel positions along the track
    /wheels/contact_force  (n_t, n_w) N        raw Hertz force
    /wheels/contact_force_filtered             low-pass filtered (the P2 basis)
    /wheels/displacement   (n_t, n_w) m        wheel at the contact point, down positive
    /wheels/rail_displacement                  rail under the wheel
    /wheels/irregularity   (n_t, n_w) m        rail-surface input, down positive
    /wheels/rail, /wheels/wheelset (n_w,)      0 left, 1 right; wheelset index
    /wheels/static_load    (n_w,) N
    /sleepers/x            (n_s,) m
    /summary/wheels/{rail, wheelset, static_load, max_raw, max_filtered, min_filtered}  (n_w,)
    /summary/impacts/{wheel, x, p1, t_p1, p2, t_p2}     one row per (wheel, event)
    /summary/sleeper_ends/{max_displacement, max_velocity, max_acceleration,
        max_ballast_force, max_ballast_energy, dissipated_energy, max_ballast_power,
        static_ballast_force, trackbed_stiffness}  (n_s, 2) [left, right]
    /summary/pad_force_max (n_s, 2) N
    /summary/supports/{sleeper, side, y, nonlinear, gap, preload, max_compression,
        min_compression, max_force, min_force, lift_offs, gap_closures,
        first_closure_time}  (n_sup,) one row per trackbed spring (forces relative to rest)
    /summary/contact/{max_normal_force, max_lateral_force, max_peak_pressure, max_t_gamma,
        max_rcf_damage, max_fatigue_index, max_radius_difference, min_y_rail, max_y_rail,
        max_wheelset_y}  (n_w,)     3-D contact only
    /wheels/contact/{normal_force, contact_angle, y_rail, y_wheel, rolling_radius,
        longitudinal_force, lateral_force, longitudinal_creepage, lateral_creepage, spin,
        lateral_creep_force, peak_pressure, wheelset_y, wheelset_yaw, gap, semi_axis_a,
        semi_axis_b, spin_moment, t_gamma, rcf_damage, fatigue_index}  (n_t, n_w)  3-D only
    /summary/bearers/{node_sleeper, node_y, max_deflection, min_deflection}  (n_bn,)
                    /{element_sleeper, element_y, max_moment, min_moment, max_stress,
                      min_stress}  (n_be,)    beam bearers only
    /histories/time        (n_h,) s            every `decimation` steps
    /histories/end_displacement, ballast_force, pad_force  (n_h, n_s, 2)
    /diagnostics/iterations (n_t,)             Newton iterations per step; attrs: timings

The file is written under a temporary name in the target folder and renamed
when complete, so a crash never leaves a partial file under the final name.
"""

from __future__ import annotations

import datetime as _dt
import os
import tempfile
from pathlib import Path

import h5py
import numpy as np

from vtirun import __version__
from vtirun.result import UNITS, Result, RunSummary
from vtirun.errors import InputError

FORMAT = "vtirun-run/1"
WHEELS = {"x": "wheel_x", "contact_force": "contact_force", "contact_force_filtered": "contact_force_filtered",
          "displacement": "wheel_z", "rail_displacement": "rail_z", "irregularity": "irregularity",
          "rail": "wheel_rail", "wheelset": "wheel_set", "static_load": "static_wheel_load"}
WHEEL_SUMMARY = {"rail": "wheel_rail", "wheelset": "wheel_set", "static_load": "static_wheel_load",
                 "max_raw": "max_raw", "max_filtered": "max_filtered", "min_filtered": "min_filtered"}
IMPACTS = {"wheel": "impact_wheel", "x": "impact_x", "p1": "p1", "t_p1": "t_p1", "p2": "p2", "t_p2": "t_p2"}
HISTORIES = {"end_displacement": "end_z", "ballast_force": "ballast_force", "pad_force": "pad_force"}


def _put(group: h5py.Group, name: str, data, unit: str):
    ds = group.create_dataset(name, data=np.asarray(data), compression="gzip" if np.size(data) > 4096 else None)
    ds.attrs["unit"] = unit


def _pairs(a: np.ndarray) -> np.ndarray:
    """(..., 2 n_s) ordered [s0 left, s0 right, ...] -> (..., n_s, 2)."""
    return a.reshape(a.shape[:-1] + (a.shape[-1] // 2, 2))


def write_summary(root: h5py.Group, s: RunSummary):
    """The summary groups of a run (also one case of a study) under ``root``."""
    root.attrs.update({"name": s.name, "six_foot_side": s.six_foot_side, "filter_cutoff": s.filter_cutoff})
    _put(root.require_group("sleepers"), "x", s.sleeper_x, "m")
    g = root.create_group("summary")
    gw = g.create_group("wheels")
    for name, attr in WHEEL_SUMMARY.items():
        _put(gw, name, getattr(s, attr), UNITS[attr])
    gi = g.create_group("impacts")
    for name, attr in IMPACTS.items():
        _put(gi, name, getattr(s, attr), UNITS[attr])
    ge = g.create_group("sleeper_ends")
    for name, arr in s.envelopes.items():
        _put(ge, name, _pairs(arr), UNITS[name])
    _put(g, "pad_force_max", _pairs(s.pad_force_max), "N")
    for name in ("lead_in", "lead_in_time", "loaded_span"):
        _put(g, name, getattr(s, name), UNITS[name])
    for group, data in (("supports", s.supports), ("bearers", s.bearers), ("contact", s.contact_summary)):
        if data is not None:
            gg = g.create_group(group)
            for name, arr in data.items():
                _put(gg, name, arr, UNITS[name])


def write_histories(root: h5py.Group, result: Result, decimation: int = 1):
    """Sleeper and pad histories, and the wheel forces every ``decimation`` steps."""
    h = root.create_group("histories")
    _put(h, "time", result.time_hist, "s")
    for name, attr in HISTORIES.items():
        _put(h, name, _pairs(getattr(result, attr)), UNITS[attr])
    if decimation > 1:
        _put(h, "wheel_time", result.time[::decimation], "s")
        _put(h, "contact_force", result.contact_force[::decimation], "N")


def write(result: Result, path: str | os.PathLike) -> Path:
    """Write ``result`` atomically to ``path``; returns the path."""

    def fill(f: h5py.File):
        f.attrs.update({"format": FORMAT, "vtirun_version": result.version,
                        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")})
        f.create_dataset("scenario", data=result.scenario_yaml, dtype=h5py.string_dtype())
        _put(f, "time", result.time, "s")
        g = f.create_group("wheels")
        for name, attr in WHEELS.items():
            _put(g, name, getattr(result, attr), UNITS[attr])
        if result.contact is not None:
            gc = g.create_group("contact")
            for name, arr in result.contact.items():
                _put(gc, name, arr, UNITS[name])
        write_summary(f, result.summary())
        write_histories(f, result)
        d = f.create_group("diagnostics")
        _put(d, "iterations", result.iterations, "")
        d.attrs.update({k: float(v) for k, v in result.timing.items()})

    return atomic_write(path, fill)


def atomic_write(path: str | os.PathLike, fill) -> Path:
    """Create an HDF5 file by ``fill(h5py.File)`` under a temporary name in the
    target folder, then rename it to ``path``: readers never see a partial file."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            fill(f)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes the file private; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


class RunFileError(InputError, ValueError):
    """The file is not a readable vtirun run file."""


def open_file(path: str | os.PathLike, fmt: str) -> h5py.File:
    """Open a vtirun HDF5 file for reading, checking its format; RunFileError otherwise."""
    try:
        f = h5py.File(path, "r")
    except (OSError, FileNotFoundError) as exc:
        raise RunFileError(f"{path}: cannot open as HDF5 ({exc})") from None
    found = f.attrs.get("format")
    if found != fmt:
        f.close()
        raise RunFileError(f"{path}: not a vtirun {fmt.split('/')[0].split('-')[1]} file (format {found!r})")
    return f


def _flat(a: np.ndarray) -> np.ndarray:
    """(..., n_s, 2) -> (..., 2 n_s), the in-memory order."""
    return np.asarray(a).reshape(a.shape[:-2] + (a.shape[-2] * a.shape[-1],))


def read_summary(root: h5py.Group) -> RunSummary:
    s = root["summary"]
    kw = {attr: s["wheels"][name][()] for name, attr in WHEEL_SUMMARY.items()}
    kw.update({attr: s["impacts"][name][()] for name, attr in IMPACTS.items()})
    return RunSummary(
        name=str(root.attrs["name"]), six_foot_side=str(root.attrs["six_foot_side"]),
        filter_cutoff=float(root.attrs["filter_cutoff"]), sleeper_x=root["sleepers/x"][()],
        envelopes={k: _flat(v[()]) for k, v in s["sleeper_ends"].items()},
        pad_force_max=_flat(s["pad_force_max"][()]),
        supports={k: v[()] for k, v in s["supports"].items()} if "supports" in s else None,
        bearers={k: v[()] for k, v in s["bearers"].items()} if "bearers" in s else None,
        contact_summary={k: v[()] for k, v in s["contact"].items()} if "contact" in s else None,
        **{k: s[k][()] for k in ("lead_in", "lead_in_time", "loaded_span") if k in s}, **kw)


def read(path: str | os.PathLike) -> Result:
    """Read a run file written by :func:`write`."""
    with open_file(path, FORMAT) as f:
        s = read_summary(f)
        kw = {attr: f["wheels"][name][()] for name, attr in WHEELS.items()}
        kw.update({attr: _flat(f["histories"][name][()]) for name, attr in HISTORIES.items()})
        return Result(
            name=s.name, scenario_yaml=f["scenario"][()].decode(), version=str(f.attrs["vtirun_version"]),
            six_foot_side=s.six_foot_side, filter_cutoff=s.filter_cutoff, time=f["time"][()],
            sleeper_x=s.sleeper_x, impact_wheel=s.impact_wheel, impact_x=s.impact_x, p1=s.p1, t_p1=s.t_p1,
            p2=s.p2, t_p2=s.t_p2, envelopes=s.envelopes, pad_force_max=s.pad_force_max,
            supports=s.supports, bearers=s.bearers, contact_summary=s.contact_summary,
            lead_in=s.lead_in, lead_in_time=s.lead_in_time, loaded_span=s.loaded_span,
            contact={k: v[()] for k, v in f["wheels/contact"].items()} if "wheels/contact" in f else None,
            time_hist=f["histories/time"][()], iterations=f["diagnostics/iterations"][()],
            timing=dict(f["diagnostics"].attrs), **kw)


def read_run_summary(path: str | os.PathLike) -> RunSummary:
    """Only the summary of a run file (or of the last block of a settlement file)."""
    try:
        f = open_file(path, FORMAT)
    except RunFileError:
        f = open_file(path, SETTLE_FORMAT)
    with f:
        return read_summary(f)


SETTLE_FORMAT = "vtirun-settle/1"


def write_settle(res, scenario_yaml: str, path: str | os.PathLike) -> Path:
    """Write a long-term settlement result (vtirun.settle.SettleResult) atomically.

    Layout: attrs format=vtirun-settle/1, law, passes_per_day, passes_per_mgt;
    /scenario; /blocks/{passes, d_passes, mgt, days, tamped} (n_b,);
    /blocks/settlement (n_b, n_s, 2) m after each block; /blocks/increment (n_b, n_s, 2) m;
    /blocks/outputs/<name> (n_b,); /profiles (n_b + 1, 2, n_nodes) m rail-top level
    before each block and after the last, at /nodes_x (n_nodes,) m; and the
    summary groups of the last block's VTI run, as in a run file.
    """
    tr = res.traffic

    def fill(f: h5py.File):
        f.attrs.update({"format": SETTLE_FORMAT, "vtirun_version": __version__, "law": res.law,
                        "passes_per_day": tr.passes_per_day, "passes_per_mgt": tr.passes_per_mgt,
                        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")})
        f.create_dataset("scenario", data=scenario_yaml, dtype=h5py.string_dtype())
        b = f.create_group("blocks")
        passes = np.array([blk.passes + blk.d_passes for blk in res.blocks])
        _put(b, "passes", passes, "")
        _put(b, "d_passes", np.array([blk.d_passes for blk in res.blocks]), "")
        _put(b, "mgt", passes / tr.passes_per_mgt, "MGT")
        _put(b, "days", passes / tr.passes_per_day, "d")
        _put(b, "tamped", np.array([blk.tamped for blk in res.blocks]), "")
        _put(b, "settlement", _pairs(np.array([blk.settlement for blk in res.blocks])), "m")
        _put(b, "increment", _pairs(np.array([blk.increment for blk in res.blocks])), "m")
        o = b.create_group("outputs")
        for name in res.blocks[0].outputs:
            _put(o, name, np.array([blk.outputs[name] for blk in res.blocks]), "m" if "displacement" in name else "N")
        _put(f, "profiles", res.profiles, "m")
        _put(f, "nodes_x", res.nodes_x, "m")
        write_summary(f, res.last)

    return atomic_write(path, fill)


#: datasets that differ between identical runs (timings)
VOLATILE = ("cases/run_time", "cases/traceback")


def datasets(path: str | os.PathLike, only: list[str] | None = None) -> dict[str, np.ndarray]:
    """Every dataset of a run or study file by its path (optionally only under the
    groups in ``only``), without the volatile ones; for :mod:`vtirun.post.compare`."""
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise RunFileError(f"{path}: cannot open as HDF5 ({exc})") from None
    out: dict[str, np.ndarray] = {}
    with f:
        if not str(f.attrs.get("format", "")).startswith("vtirun-"):
            raise RunFileError(f"{path}: not a vtirun file")

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset) or name in VOLATILE:
                return
            if only and not any(name == g or name.startswith(g.rstrip("/") + "/") for g in only):
                return
            data = obj[()]
            if isinstance(data, bytes):
                data = np.array(data.decode())
            elif obj.dtype.kind == "O":
                data = np.array([v.decode() if isinstance(v, bytes) else v for v in np.ravel(data)])
            out[name] = np.asarray(data)

        f.visititems(visit)
    return out


def scenario_text(path: str | os.PathLike, case: str | None = None) -> str:
    """The scenario YAML stored in a run file, or in one case of a study file."""
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise RunFileError(f"{path}: cannot open as HDF5 ({exc})") from None
    with f:
        ds = f["scenario"] if case is None else f["case"][case]["scenario"]
        data = ds[()]
        return data.decode() if isinstance(data, bytes) else str(data)


RECEPTANCE_FORMAT = "vtirun-receptance/1"


def write_receptance(path, freqs: np.ndarray, h: np.ndarray, kind: str, rail: str, x: float,
                     modes: dict[str, tuple[float, np.ndarray]]) -> Path:
    """Receptance curve and modes: /frequency Hz, /receptance (magnitude m/N, phase rad),
    /mobility (magnitude m/(N s)), /modes/<name> shape with attribute frequency [Hz]."""

    def fill(f: h5py.File):
        f.attrs.update({"format": RECEPTANCE_FORMAT, "vtirun_version": __version__, "kind": kind,
                        "rail": rail, "x": x})
        _put(f, "frequency", freqs, "Hz")
        g = f.create_group("receptance")
        _put(g, "magnitude", np.abs(h), "m/N")
        _put(g, "phase", np.angle(h), "rad")
        _put(f.create_group("mobility"), "magnitude", np.abs(2j * np.pi * freqs * h), "m/(N*s)")
        m = f.create_group("modes")
        for name, (freq, shape) in modes.items():
            _put(m, name, shape, "")
            m[name].attrs["frequency"] = freq
    return atomic_write(path, fill)
