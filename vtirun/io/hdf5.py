"""The HDF5 run file: the only module that knows its layout.

Layout (every dataset has a ``unit`` attribute; ``""`` for counts and indices)::

    /                      attrs: format, vtirun_version, name, created_utc,
                                  six_foot_side, filter_cutoff [Hz]
    /scenario              the scenario YAML text
    /time                  (n_t,) s            each step's time (a multi-rate run's steps vary)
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
    /summary/pad_force_max (n_s, 2) N           the rail pads'
    /summary/baseplate_pad_force_max (n_s, 2) N indirect fixings only; NaN at a direct fixing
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
    /histories/time        (n_h,) s            every `decimation` steps (of the coarse step: round(decimation / m))
    /histories/end_displacement, ballast_force, pad_force  (n_h, n_s, 2)
    /histories/baseplate_pad_force (n_h, n_s, 2) N  indirect fixings only; NaN at a direct fixing
    /diagnostics/iterations (n_t,)             Newton iterations per step; attrs: timings

The file is written under a temporary name in the target folder and renamed
when complete, so a crash never leaves a partial file under the final name. The
temporary name holds the writer's host and PID (``.run.h5.<host>-<pid>.<random>.tmp``);
every write into a folder first removes the temporaries there of processes of this
host that no longer exist (a killed run), see :func:`remove_stale_temporaries`.

Readers check the file before they use it (:func:`open_file`, :func:`kind_of` and the
layout checks at the end of this module): a file that is not the vtirun file a
command wants (not HDF5, empty, truncated, damaged, a foreign HDF5 file, a vtirun
file of another kind, or one with missing or wrongly shaped datasets) raises
:class:`RunFileError` with one message saying what the file is and what was wanted.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import re
import stat
from pathlib import Path
from typing import Literal, NoReturn, overload

import h5py
import numpy as np

from vtirun import __version__
from vtirun.errors import InputError, NumericalFailure
from vtirun.io import journal
from vtirun.result import UNITS, Result, RunSummary, TrafficRuns

FORMAT = "vtirun-run/1"
STUDY_FORMAT = "vtirun-study/1"  # written by vtirun.io.study
WHEELS = {"x": "wheel_x", "contact_force": "contact_force", "contact_force_filtered": "contact_force_filtered",
          "displacement": "wheel_z", "rail_displacement": "rail_z", "irregularity": "irregularity",
          "rail": "wheel_rail", "wheelset": "wheel_set", "static_load": "static_wheel_load"}
WHEEL_SUMMARY = {"rail": "wheel_rail", "wheelset": "wheel_set", "static_load": "static_wheel_load",
                 "max_raw": "max_raw", "max_filtered": "max_filtered", "min_filtered": "min_filtered"}
IMPACTS = {"wheel": "impact_wheel", "x": "impact_x", "p1": "p1", "t_p1": "t_p1", "p2": "p2", "t_p2": "t_p2"}
HISTORIES = {"end_displacement": "end_z", "ballast_force": "ballast_force", "pad_force": "pad_force"}


def _put(group: h5py.Group, name: str, data, unit: str):
    # checksummed (fletcher32: a damaged chunk is refused and named, never read as numbers)
    # but not compressed: gzip, which also caught damage, shrank a run's float histories by
    # 3% and took 0.9-1.3 s of a 4 s run (scripts/bench.py long)
    large = np.size(data) > 4096
    ds = group.create_dataset(name, data=np.asarray(data), chunks=True if large else None, fletcher32=large)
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
    if s.baseplate_pad_force_max is not None:
        _put(g, "baseplate_pad_force_max", _pairs(s.baseplate_pad_force_max), UNITS["baseplate_pad_force_max"])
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
    if result.baseplate_pad_force is not None:
        _put(h, "baseplate_pad_force", _pairs(result.baseplate_pad_force), UNITS["baseplate_pad_force"])
    if decimation > 1:
        _put(h, "wheel_time", result.time[::decimation], "s")
        _put(h, "contact_force", result.contact_force[::decimation], "N")


def write(result: Result, path: str | os.PathLike, traffic: TrafficRuns | None = None) -> Path:
    """Write ``result`` atomically to ``path``; returns the path. ``traffic``: the other
    vehicle types of a traffic mix, written under /traffic (:func:`write_traffic`)."""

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
        if traffic is not None:
            write_traffic(f, traffic)

    return atomic_write(path, fill)


def write_traffic(root: h5py.Group, t: TrafficRuns) -> None:
    """/traffic, attrs names (type 0 first), of_item; /traffic/type<k>/ the summary groups
    of vehicle type k >= 1 (as a run file's)."""
    g = root.create_group("traffic")
    g.attrs["names"] = list(t.names)
    g.attrs["of_item"] = np.asarray(t.of_item, dtype=np.int64)
    for k, s in enumerate(t.summaries, start=1):
        write_summary(g.create_group(f"type{k}"), s)


def read_traffic(path: str | os.PathLike, command: str | None = None) -> TrafficRuns | None:
    """The other vehicle types of a run file's traffic mix, None when it has none."""
    with open_file(path, (FORMAT, SETTLE_FORMAT), command) as f:
        return traffic_of(f)


def traffic_of(root: h5py.Group) -> TrafficRuns | None:
    """The /traffic group under ``root`` (a run file, or one case of a study), None without one."""
    if "traffic" not in root:
        return None
    g = root["traffic"]
    names = tuple(str(n) for n in g.attrs["names"])
    return TrafficRuns(names, tuple(int(k) for k in g.attrs["of_item"]),
                       tuple(read_summary(g[f"type{k}"]) for k in range(1, len(names))))


def atomic_write(path: str | os.PathLike, fill) -> Path:
    """Create an HDF5 file by ``fill(h5py.File)`` under a temporary name in the
    target folder, then rename it to ``path``: readers never see a partial file."""
    def write(tmp: str):
        with h5py.File(tmp, "w") as f:
            fill(f)

    return write_atomically(path, write)


from vtirun.io.files import remove_stale_temporaries, temporary_file, write_atomically  # noqa: E402,F401


class RunFileError(InputError, ValueError):
    """The file is not the readable vtirun file a command wants (exit code 2); the
    message names the file, what it is and what was wanted."""


@contextlib.contextmanager
def open_file(path: str | os.PathLike, fmt: str | tuple[str, ...] | None, command: str | None = None,
              writes_elsewhere: bool = False):
    """Open a vtirun HDF5 file for reading (``with open_file(...) as f``), checking
    that its format is ``fmt`` (one format, a tuple of them, or None for any vtirun
    format). Anything that goes wrong while the file is open (a damaged dataset, a
    missing group) is turned into RunFileError naming the file; ``command`` (e.g.
    "summary") is named in the message when the file is of another kind.
    ``writes_elsewhere``: the body also writes another file (a copy), so an OSError
    while every object of this one reads is that file's, and passes unchanged."""
    with _opened(path, fmt, command, writes_elsewhere) as (f, _):
        yield f


def kind_of(path: str | os.PathLike, accept: tuple[str, ...] | None = None, command: str | None = None) -> str:
    """The format of the vtirun file ``path`` (FORMAT, STUDY_FORMAT, SETTLE_FORMAT,
    RECEPTANCE_FORMAT), if it is one of ``accept`` (None: any); RunFileError, saying
    what the file is and what ``command`` reads, otherwise."""
    with _opened(path, accept, command) as (_, found):
        return found


def _flat(a: np.ndarray) -> np.ndarray:
    """(..., n_s, 2) -> (..., 2 n_s), the in-memory order."""
    return np.asarray(a).reshape(a.shape[:-2] + (a.shape[-2] * a.shape[-1],))


def read_summary(root: h5py.Group) -> RunSummary:
    """The summary of a run file, a settlement file or one case of a study (``root``
    its group), after checking its layout (:func:`check_summary`)."""
    check_summary(root)
    s = root["summary"]
    kw = {attr: s["wheels"][name][()] for name, attr in WHEEL_SUMMARY.items()}
    kw.update({attr: s["impacts"][name][()] for name, attr in IMPACTS.items()})
    return RunSummary(
        name=str(root.attrs["name"]), six_foot_side=str(root.attrs["six_foot_side"]),
        filter_cutoff=float(root.attrs["filter_cutoff"]), sleeper_x=root["sleepers/x"][()],
        envelopes={k: _flat(v[()]) for k, v in s["sleeper_ends"].items()},
        pad_force_max=_flat(s["pad_force_max"][()]),
        baseplate_pad_force_max=_flat(s["baseplate_pad_force_max"][()]) if "baseplate_pad_force_max" in s else None,
        supports={k: v[()] for k, v in s["supports"].items()} if "supports" in s else None,
        bearers={k: v[()] for k, v in s["bearers"].items()} if "bearers" in s else None,
        contact_summary={k: v[()] for k, v in s["contact"].items()} if "contact" in s else None,
        # a file from before vtirun 0.2 has no loaded span: it is unknown (NaN), so no
        # end counts as loaded and settlement is not evaluated, rather than every end
        loaded_span=s["loaded_span"][()] if "loaded_span" in s else np.full(2, np.nan),
        **{k: s[k][()] for k in ("lead_in", "lead_in_time") if k in s}, **kw)


def read(path: str | os.PathLike, command: str | None = None) -> Result:
    """Read a run file written by :func:`write` (RunFileError if it is not one;
    ``command`` is named in that message)."""
    with open_file(path, FORMAT, command) as f:
        s = read_summary(f)
        _check_run(f, s)
        kw = {attr: f["wheels"][name][()] for name, attr in WHEELS.items()}
        kw.update({attr: _flat(f["histories"][name][()]) for name, attr in HISTORIES.items()})
        return Result(
            name=s.name, scenario_yaml=f["scenario"][()].decode(), version=str(f.attrs["vtirun_version"]),
            six_foot_side=s.six_foot_side, filter_cutoff=s.filter_cutoff, time=f["time"][()],
            sleeper_x=s.sleeper_x, impact_wheel=s.impact_wheel, impact_x=s.impact_x, p1=s.p1, t_p1=s.t_p1,
            p2=s.p2, t_p2=s.t_p2, envelopes=s.envelopes, pad_force_max=s.pad_force_max,
            baseplate_pad_force_max=s.baseplate_pad_force_max,
            baseplate_pad_force=(_flat(f["histories/baseplate_pad_force"][()])
                                 if "histories/baseplate_pad_force" in f else None),
            supports=s.supports, bearers=s.bearers, contact_summary=s.contact_summary,
            lead_in=s.lead_in, lead_in_time=s.lead_in_time, loaded_span=s.loaded_span,
            contact={k: v[()] for k, v in f["wheels/contact"].items()} if "wheels/contact" in f else None,
            time_hist=f["histories/time"][()], iterations=f["diagnostics/iterations"][()],
            timing=dict(f["diagnostics"].attrs), **kw)


def read_run_summary(path: str | os.PathLike, command: str | None = None) -> RunSummary:
    """Only the summary of a run file (or of the last block of a settlement file)."""
    with open_file(path, (FORMAT, SETTLE_FORMAT), command) as f:
        return read_summary(f)


SETTLE_FORMAT = "vtirun-settle/1"


def write_settle(res, scenario_yaml: str, path: str | os.PathLike) -> Path:
    """Write a long-term settlement result (vtirun.settle.SettleResult) atomically.

    Layout: attrs format=vtirun-settle/1, law, passes_per_day, passes_per_mgt;
    /scenario; /blocks/{passes, d_passes, mgt, days, tamped} (n_b,);
    /blocks/settlement (n_b, n_s, 2) m after each block; /blocks/increment (n_b, n_s, 2) m;
    /blocks/outputs/<name> (n_b,); /profiles (n_b + 1, 2, n_nodes) m rail-top level
    before each block and after the last, at /nodes_x (n_nodes,) m; and the
    summary groups of the last block's VTI run, as in a run file; for a traffic mix
    /traffic, the last block's runs of the other vehicle types (:func:`write_traffic`).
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
        if getattr(res, "last_types", None) is not None:
            write_traffic(f, res.last_types)

    return atomic_write(path, fill)


#: datasets that differ between identical runs (timings)
VOLATILE = ("cases/run_time", "cases/traceback")


def datasets(path: str | os.PathLike, only: list[str] | None = None,
             command: str | None = None) -> dict[str, np.ndarray]:
    """Every dataset of a vtirun file by its path (optionally only under the
    groups in ``only``), without the volatile ones; for :mod:`vtirun.post.compare`.
    A dataset that cannot be read raises RunFileError naming it."""
    out: dict[str, np.ndarray] = {}
    with _opened(path, None, command) as (f, found):

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset) or name in VOLATILE:
                return
            if only and not any(name == g or name.startswith(g.rstrip("/") + "/") for g in only):
                return
            try:
                data = obj[()]
                if isinstance(data, bytes):
                    data = np.array(data.decode())
                elif obj.dtype.kind == "O":
                    data = np.array([v.decode() if isinstance(v, bytes) else v for v in np.ravel(data)])
                out[name] = np.asarray(data)
            except _READ_ERRORS as exc:
                raise RunFileError(f"{path}: a damaged vtirun {kind_name(found)} file: {name} cannot be read "
                                   f"({_reason(exc)})") from None

        f.visititems(visit)
    return out


def scenario_text(path: str | os.PathLike, case: str | None = None, command: str | None = None) -> str:
    """The scenario YAML stored in a run or settlement file, or in one case of a study file."""
    accept = (FORMAT, SETTLE_FORMAT) if case is None else (STUDY_FORMAT,)
    with _opened(path, accept, command) as (f, found):
        root = f if case is None else study_case(f, case)
        c = Layout(root, kind_name(found))
        data = c.dataset("scenario", (), "text")[()]
        try:
            return data.decode() if isinstance(data, bytes) else str(data)
        except UnicodeDecodeError:
            c.fail(f"{c.where('scenario')} is not UTF-8 text")


def study_case(f: h5py.File, case: str) -> h5py.Group:
    """The group of case ``case`` of an open study file; RunFileError naming the
    cases there are if it has none of that id."""
    cases = Layout(f, "study").group("case")
    obj = cases.get(str(case)) if str(case) and "/" not in str(case) else None
    if not isinstance(obj, h5py.Group):
        ids = sorted(cases)
        listed = ", ".join(ids[:8]) + (f" and {len(ids) - 8} more" if len(ids) > 8 else "")
        raise RunFileError(f"{f.filename}: no finished case {str(case)[:40]!r} in this study"
                           + (f"; its finished cases are {listed}" if ids else " (it has no finished case)")
                           + f" (`vtirun study info {f.filename}`)")
    return obj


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


def read_receptance(path: str | os.PathLike, command: str | None = None) -> dict:
    """A receptance file: frequency [Hz] and magnitude [m/N] (n_f,), and the
    attributes kind, rail and x [m]."""
    with open_file(path, RECEPTANCE_FORMAT, command) as f:
        c = Layout(f, "receptance")
        out = {name: c.attr(name, "text") for name in ("kind", "rail")}
        out["x"] = c.attr("x", "number")
        c.dataset("frequency", ("n_f",))
        c.dataset("receptance/magnitude", ("n_f",))
        return {**out, "frequency": f["frequency"][()], "magnitude": f["receptance/magnitude"][()]}


# -- what a file is, and checking that it holds what a reader needs -------------------

#: each vtirun file format: what it is, the command that writes it, how to read it
_KINDS = {
    FORMAT: ("run", "vtirun simulate", "`vtirun summary {path}`"),
    STUDY_FORMAT: ("study", "vtirun sweep", "`vtirun table forces {path}` or `vtirun study info {path}`"),
    SETTLE_FORMAT: ("settlement", "vtirun settle", "`vtirun table settlement {path}`"),
    RECEPTANCE_FORMAT: ("receptance", "vtirun receptance -o", "`vtirun plot {path} receptance -o plot.png`"),
}
#: every vtirun file format this version reads
FORMATS = tuple(_KINDS)
#: what reading a damaged HDF5 file raises (h5py, numpy, decoding)
_READ_ERRORS = (OSError, KeyError, IndexError, ValueError, TypeError, UnicodeDecodeError, RuntimeError,
                AttributeError, OverflowError, MemoryError)
_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def kind_name(fmt) -> str:
    """"run", "study", "settlement" or "receptance" for a vtirun format; "vtirun" otherwise."""
    return _KINDS[fmt][0] if isinstance(fmt, str) and fmt in _KINDS else "vtirun"


def _wanted(accept: tuple[str, ...] | None) -> str:
    """'run', 'run or settlement', ... (the kinds in ``accept``)."""
    if accept is None:
        return "vtirun"
    names = [kind_name(f) for f in accept]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]


def _asks(accept, command) -> str:
    """What the command wants: "`vtirun summary` needs a run or settlement file"."""
    wanted = "a vtirun file" if accept is None else f"a {_wanted(accept)} file"
    return f"`vtirun {command}` needs {wanted}" if command else f"wanted {wanted}"


def _reason(exc: BaseException) -> str:
    """The useful part of an h5py/numpy error message, short."""
    text = " ".join(str(exc).split()).strip("'\"")  # one line
    m = re.match(r"^(?:Unable to|Can't|Cannot)[^(]*\((.+)\)\s*$", text)  # h5py: "Unable to read (why)"
    text = m[1] if m and m[1] else text
    return (text[:160] + "...") if len(text) > 160 else text or type(exc).__name__


def _not_hdf5(path, exc: BaseException, accept, command) -> str:
    """Why ``path`` could not be opened as HDF5, in words."""
    asks = _asks(accept, command)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return f"{path}: no such file ({asks})"
    except (OSError, ValueError) as err:
        return f"{path}: cannot be read ({getattr(err, 'strerror', None) or err}; {asks})"
    if os.path.isdir(path):
        return f"{path}: a folder, not a file ({asks})"
    if st.st_size == 0:
        return f"{path}: the file is empty (0 bytes), not a vtirun file ({asks})"
    try:
        with open(path, "rb") as fh:
            head = fh.read(2056)
    except OSError as err:
        return f"{path}: cannot be read ({err.strerror or err}; {asks})"
    if not any(head[o:o + 8] == _SIGNATURE for o in (0, 512, 1024, 2048)):
        what = ("a zip or npz file" if head.startswith(b"PK\x03\x04") else "a PNG image" if head.startswith(b"\x89PNG")
                else "a text file" if b"\0" not in head else "some other binary file")
        return f"{path}: not an HDF5 file (it is {what}); {asks}"
    m = re.search(r"stored_eof = (\d+)", str(exc))
    if "truncated" in str(exc):
        return (f"{path}: the HDF5 file is truncated ({st.st_size} bytes" + (f" of {m[1]}" if m else "") +
                f"), e.g. by an interrupted copy; {asks}")
    return f"{path}: a damaged HDF5 file that cannot be opened ({_reason(exc)}); {asks}"


def _format_of(path, f: h5py.File, accept, command) -> str:
    """The vtirun format of the open file ``f``, if ``accept`` (None: any) has it."""
    found = f.attrs.get("format")
    if isinstance(found, bytes):
        found = found.decode("utf-8", "replace")
    if not isinstance(found, str):
        found = None
    if found is not None and (found in accept if accept is not None else found.startswith("vtirun-")):
        return found
    asks = _asks(accept, command)
    if found is None or not found.startswith("vtirun-"):
        raise RunFileError(f"{path}: an HDF5 file, but not one written by vtirun (it has no vtirun `format` "
                           f"attribute); {asks}")
    if found not in _KINDS:
        raise RunFileError(f"{path}: a vtirun file of format {found[:40]!r}, which vtirun {__version__} does not "
                           f"read; {asks}")
    kind, writer, use = _KINDS[found]
    raise RunFileError(f"{path}: this is a vtirun {kind} file (from `{writer}`); {asks} — use "
                       f"{use.format(path=path)}")


@contextlib.contextmanager
def _opened(path, accept, command, writes_elsewhere: bool = False):
    """(the open file, its format), every read error inside turned into RunFileError."""
    accept = (accept,) if isinstance(accept, str) else None if accept is None else tuple(accept)
    try:
        regular = stat.S_ISREG(os.stat(path).st_mode)
    except (OSError, ValueError):
        regular = True  # missing, unreadable, a NUL in the name: _not_hdf5 says which
    if not regular:  # a folder, a device that never ends, a pipe that would block
        raise RunFileError(f"{path}: not a regular file (a folder, a device or a pipe); {_asks(accept, command)}")
    with journal.committed(path) as source:  # a study mid-commit, or after a killed one: as last committed
        try:
            f = h5py.File(source, "r")
        except Exception as exc:  # OSError mostly; a damaged superblock can give others
            raise RunFileError(_not_hdf5(path, exc, accept, command)) from None
        with f:
            with guard(path, f, "HDF5"):
                found = _format_of(path, f, accept, command)
            with guard(path, f, kind_name(found), writes_elsewhere):
                yield f, found


@contextlib.contextmanager
def guard(path, f: h5py.File | None = None, kind: str = "vtirun", writes_elsewhere: bool = False):
    """Turn any error of reading a damaged file (h5py, KeyError, IndexError,
    OSError, ValueError, TypeError, UnicodeDecodeError, ...) raised inside into
    RunFileError naming ``path`` and, if ``f`` is given, the first dataset of it
    that cannot be read. The package's own errors pass unchanged, and so does an
    OSError when ``writes_elsewhere`` and every object of ``f`` reads."""
    try:
        yield
    except (InputError, NumericalFailure):
        raise
    except _READ_ERRORS as exc:
        where = _unreadable(f) if f is not None else None
        if writes_elsewhere and where is None and isinstance(exc, OSError):
            raise  # every object of the file reads: an I/O error elsewhere (e.g. the disk a copy goes to is full)
        what = ("unexpected content" if where is None else "its structure cannot be read" if where == "/"
                else f"{where} cannot be read")
        kind = kind if kind in ("HDF5", "vtirun") else f"vtirun {kind}"
        raise RunFileError(f"{path}: a damaged {kind} file: {what} ({_reason(exc)})") from None


def _unreadable(f: h5py.File) -> str | None:
    """The first object of ``f`` that cannot be opened or read (for a message): its
    name, "/" if the file's structure cannot be walked, None if everything reads."""
    found = []
    try:
        dict(f.attrs)
    except Exception:
        return "/"

    def visit(name):
        try:
            obj = f[name]
            dict(obj.attrs)
            if isinstance(obj, h5py.Dataset):
                obj[()]
        except Exception:
            found.append(name)
            return True
        return None

    try:
        f.visit(visit)
    except Exception:
        return found[0] if found else "/"
    return found[0] if found else None


#: what each dimension of a layout counts (for messages), and its least size
_DIMS = {"n_t": ("time steps", 1), "n_w": ("wheels", 1), "n_s": ("sleepers", 1), "n_i": ("impact rows", 0),
         "n_h": ("history samples", 0), "n_sup": ("trackbed springs", 0), "n_bn": ("bearer nodes", 0),
         "n_be": ("bearer elements", 0), "n_c": ("cases", 0), "n_f": ("frequencies", 1)}
_DTYPES = {"num": ("fiub", "numbers"), "int": ("iu", "integers"), "text": (None, "text")}


class Layout:
    """The datasets and attributes a reader needs under one group (``root``) of a
    vtirun file of kind ``kind`` ("run", "study", ...), checked one by one: each
    must exist, be of its type (numbers, integers or text) and have its shape,
    whose named dimensions (n_t, n_w, n_s, ...) are bound to the first size seen.
    The first problem raises RunFileError naming the file and the dataset."""

    def __init__(self, root: h5py.Group, kind: str, dims: dict[str, int] | None = None):
        self.root, self.kind = root, kind
        self.path = root.file.filename
        self.prefix = root.name.strip("/")
        self.dims = dict(dims or {})

    def where(self, name: str) -> str:
        return f"{self.prefix}/{name}" if self.prefix else name

    def fail(self, problem: str) -> NoReturn:
        raise RunFileError(f"{self.path}: not a complete vtirun {self.kind} file (damaged, or written by another "
                           f"program): {problem}")

    @overload
    def group(self, name: str, optional: Literal[False] = False) -> h5py.Group: ...
    @overload
    def group(self, name: str, optional: bool) -> h5py.Group | None: ...

    def group(self, name: str, optional: bool = False) -> h5py.Group | None:
        obj = self.root.get(name)
        if obj is None and optional:
            return None
        if not isinstance(obj, h5py.Group):
            self.fail(f"no group {self.where(name)}" if obj is None else f"{self.where(name)} is not a group")
        return obj

    @overload
    def dataset(self, name: str, shape: tuple, dtype: str = "num", optional: Literal[False] = False) -> h5py.Dataset: ...
    @overload
    def dataset(self, name: str, shape: tuple, dtype: str = "num", *, optional: bool) -> h5py.Dataset | None: ...

    def dataset(self, name: str, shape: tuple, dtype: str = "num", optional: bool = False) -> h5py.Dataset | None:
        """The dataset ``name`` after checking it; ``shape`` holds ints, dimension
        names or None (any size)."""
        obj = self.root.get(name)
        if obj is None and optional:
            return None
        if not isinstance(obj, h5py.Dataset):
            self.fail(f"no dataset {self.where(name)}" if obj is None else f"{self.where(name)} is a group, "
                      "not a dataset")
        kinds, words = _DTYPES[dtype]
        ok = h5py.check_string_dtype(obj.dtype) is not None if kinds is None else obj.dtype.kind in kinds
        if not ok:
            self.fail(f"{self.where(name)} holds {obj.dtype}, expected {words}")
        if len(obj.shape) == len(shape) and all(self._fits(d, n) for d, n in zip(shape, obj.shape)):
            for d, n in zip(shape, obj.shape):
                if isinstance(d, str):
                    self.dims.setdefault(d, n)
            for d in shape:
                if isinstance(d, str) and self.dims[d] < _DIMS.get(d, ("", 0))[1]:
                    self.fail(f"{self.where(name)} is empty (no {_DIMS[d][0]})")
            return obj
        self.fail(f"{self.where(name)} has shape {tuple(obj.shape)}, expected {self._expected(shape)}")

    @overload
    def members(self, name: str, shape: tuple, dtype: str = "num", required: tuple[str, ...] = (),
                optional: Literal[False] = False) -> h5py.Group: ...
    @overload
    def members(self, name: str, shape: tuple, dtype: str = "num", required: tuple[str, ...] = (),
                *, optional: bool) -> h5py.Group | None: ...

    def members(self, name: str, shape: tuple, dtype: str = "num", required: tuple[str, ...] = (),
                optional: bool = False) -> h5py.Group | None:
        """A group whose every member is a dataset of ``shape`` (``required`` ones must be there)."""
        g = self.group(name, optional)
        if g is None:
            return None
        for member in sorted(set(g) | set(required)):
            self.dataset(f"{name}/{member}", shape, dtype)
        return g

    def attr(self, name: str, kind: str | tuple[str, ...]):
        """An attribute of ``root``: "text", "number" (finite) or one of a tuple of words."""
        value = self.root.attrs.get(name)
        if isinstance(value, bytes):
            value = value.decode("utf-8", "replace")
        if value is None:
            self.fail(f"no attribute {name!r} on {self.where('') or '/'}")
        if kind == "number":
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
                    or not np.isfinite(value):
                self.fail(f"attribute {name!r} is {str(value)[:40]!r}, expected a number")
            return float(value)
        if not isinstance(value, str):
            self.fail(f"attribute {name!r} is {str(value)[:40]!r}, expected text")
        if isinstance(kind, tuple) and value not in kind:
            self.fail(f"attribute {name!r} is {value[:40]!r}, expected {' or '.join(kind)}")
        return value

    def index(self, name: str, bound: int | str):
        """The integers of dataset ``name`` (checked before) lie in 0 .. bound - 1."""
        n = self.dims[bound] if isinstance(bound, str) else bound
        data = np.asarray(self.root[name][()])
        bad = data[(data < 0) | (data >= n)]
        if bad.size:
            self.fail(f"{self.where(name)} holds {bad.flat[0]}, expected 0 to {n - 1}")

    def finite(self, name: str):
        """The numbers of dataset ``name`` (checked before) are all finite."""
        data = np.asarray(self.root[name][()], dtype=float)
        bad = data[~np.isfinite(data)]
        if bad.size:
            self.fail(f"{self.where(name)} holds {bad.flat[0]}, expected finite numbers")

    def _fits(self, d, n: int) -> bool:
        return d is None or (d == n if isinstance(d, int) else self.dims.get(d, n) == n)

    def _expected(self, shape: tuple) -> str:
        names = ["any" if d is None else str(d) if isinstance(d, int) else _DIMS.get(d, (d,))[0] for d in shape]
        sizes = ["any" if d is None else str(d if isinstance(d, int) else self.dims.get(d, "?")) for d in shape]
        text = "(" + ", ".join(names) + ("," if len(shape) == 1 else "") + ")"
        return text if names == sizes else f"{text} = (" + ", ".join(sizes) + ("," if len(shape) == 1 else "") + ")"


#: the sleeper-end envelopes every summary holds (n_s, 2), and the optional groups' members
SLEEPER_ENDS = ("max_displacement", "max_velocity", "max_acceleration", "max_ballast_force", "max_ballast_energy",
                "dissipated_energy", "max_ballast_power", "static_ballast_force", "trackbed_stiffness")
SUPPORTS = ("sleeper", "side", "y", "nonlinear", "gap", "preload", "max_compression", "min_compression",
            "max_force", "min_force", "lift_offs", "gap_closures", "first_closure_time")
BEARER_NODES = ("node_sleeper", "node_y", "max_deflection", "min_deflection")
BEARER_ELEMENTS = ("element_sleeper", "element_y", "max_moment", "min_moment", "max_stress", "min_stress")
CONTACT_SUMMARY = ("max_normal_force", "max_lateral_force", "max_peak_pressure", "max_t_gamma", "max_rcf_damage",
                   "max_fatigue_index", "max_radius_difference", "min_y_rail", "max_y_rail", "max_wheelset_y")


def check_summary(root: h5py.Group, kind: str | None = None) -> Layout:
    """Check the summary groups of a run, a settlement file or a study case
    (``root``; see the module docstring); RunFileError at the first problem."""
    if kind is None:
        kind = kind_name(root.file.attrs.get("format"))
    c = Layout(root, kind)
    c.attr("name", "text")
    c.attr("six_foot_side", ("left", "right"))
    c.attr("filter_cutoff", "number")
    c.dataset("sleepers/x", ("n_s",))
    c.group("summary")
    for name in WHEEL_SUMMARY:
        c.dataset(f"summary/wheels/{name}", ("n_w",), "int" if name in ("rail", "wheelset") else "num")
    c.index("summary/wheels/rail", 2)
    c.index("summary/wheels/wheelset", "n_w")  # wheelsets are counted (np.bincount): at most one per wheel
    for name in IMPACTS:
        c.dataset(f"summary/impacts/{name}", ("n_i",), "int" if name == "wheel" else "num")
    c.index("summary/impacts/wheel", "n_w")
    ends = c.members("summary/sleeper_ends", ("n_s", 2), required=SLEEPER_ENDS)
    c.dataset("summary/pad_force_max", ("n_s", 2))
    c.dataset("summary/baseplate_pad_force_max", ("n_s", 2), optional=True)  # NaN at a direct fixing
    # the inputs of settlement laws and fits: a run is never written with non-finite ones
    for name in ["sleepers/x", "summary/wheels/static_load", "summary/pad_force_max",
                 *(f"summary/sleeper_ends/{m}" for m in sorted(ends))]:
        c.finite(name)
    for name, shape in (("lead_in", ()), ("lead_in_time", ()), ("loaded_span", (2,))):
        c.dataset(f"summary/{name}", shape, optional=True)
    if c.members("summary/supports", ("n_sup",), required=SUPPORTS, optional=True) is not None:
        for name in ("sleeper", "side"):
            c.dataset(f"summary/supports/{name}", ("n_sup",), "int")
        c.index("summary/supports/sleeper", "n_s")
        c.index("summary/supports/side", 2)
    if c.group("summary/bearers", optional=True) is not None:
        for names, dim in ((BEARER_NODES, "n_bn"), (BEARER_ELEMENTS, "n_be")):
            for name in names:
                c.dataset(f"summary/bearers/{name}", (dim,), "int" if name.endswith("_sleeper") else "num")
        c.index("summary/bearers/node_sleeper", "n_s")
        c.index("summary/bearers/element_sleeper", "n_s")
    c.members("summary/contact", ("n_w",), required=CONTACT_SUMMARY, optional=True)
    return c


def _check_run(f: h5py.File, s: RunSummary):
    """Check the histories of a run file whose summary ``s`` was read."""
    c = Layout(f, "run", {"n_w": s.wheel_rail.size, "n_s": s.sleeper_x.size})
    c.attr("vtirun_version", "text")
    c.dataset("scenario", (), "text")
    c.dataset("time", ("n_t",))
    for name in WHEELS:
        per_wheel = name in ("rail", "wheelset", "static_load")
        c.dataset(f"wheels/{name}", ("n_w",) if per_wheel else ("n_t", "n_w"),
                  "int" if name in ("rail", "wheelset") else "num")
    c.index("wheels/rail", 2)
    if "contact" in c.group("wheels"):
        c.members("wheels/contact", ("n_t", "n_w"))
    c.dataset("histories/time", ("n_h",))
    for name in HISTORIES:
        c.dataset(f"histories/{name}", ("n_h", "n_s", 2))
    c.dataset("histories/baseplate_pad_force", ("n_h", "n_s", 2), optional=True)
    c.dataset("diagnostics/iterations", ("n_t",))
