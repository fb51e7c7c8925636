"""SIMPACK wheel (``.prw``) and rail (``.prr``) profile files.

Layout (``!`` starts a comment)::

    header.begin
      version = 1
      type    = 1              ! 0 = rail, 1 = wheel
    header.end
    spline.begin
      shift.y = ... shift.z = ... rotate = ...     ! processing of the points
      bound.y.min/max, bound.z.min/max, mirror.y, mirror.z, inversion,
      units.len.f = 1000       ! user length unit per metre (1000: mm)
      point.begin
        y  z  [weight]
      point.end
    spline.end

The points are the *original* data; SIMPACK applies the processing flags in
the order the file's comments number them, which is also what CONTACT's
reader (E. Vollebregt, github eve70a/CONTACT, matlab/read_simpack.m) does:
1 drop points closer than point.dist.min in y; 2 shift; 3 rotate about the
origin by ``rotate`` (y' = c y - s z, z' = s y + c z); 4 drop points outside
[bound.y.min, bound.y.max] and clip z to [bound.z.min, bound.z.max] (each
only when min < max); 5 mirror y and/or z; 6 reverse the order; 7 convert
lengths with units.len.f (or units.len; millimetres if neither is given).
The weights and ``approx.smooth`` (spline smoothing) are read but not used:
vtirun keeps the points.

Coordinate convention, established from the Manchester benchmark files and
assumed for SIMPACK profiles in general: after that processing a profile is
in SIMPACK's profile frame, z downward (the UIC convention SIMPACK uses for
wheel-rail models) and y toward the field side of a right-hand wheel or
rail. Evidence: the benchmark S1002 ends up with its flange at negative y,
the flange back at -70 mm, the taping line at 0 and the flange tip at
z = +28 mm, exactly the standard's local frame; the UIC60 rail has its top at
(0, 0), faces going down to z = +38 mm, and the point 14 mm below its top
on the gauge side at y = -43.03 mm, as CONTACT's benchmark script states. That
is vtirun's local right-hand frame (:mod:`vtirun.profiles.polyline`), so no
further conversion is applied; the order is made ascending in y (SIMPACK
stores wheels descending).
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from vtirun.io.profile_text import read_profile_text
from vtirun.profiles.checks import build_profile
from vtirun.profiles.polyline import ProfileError, excerpt

SECTIONS = {"header": None, "spline": None, "point": "spline"}  # section -> required parent
INT_KEYS = {"version", "type", "file.mtime", "mirror.y", "mirror.z", "inversion"}
REAL_KEYS = {"approx.smooth", "point.dist.min", "shift.y", "shift.z", "rotate", "bound.y.min",
             "bound.y.max", "bound.z.min", "bound.z.max", "units.len.f", "units.ang.f"}
LENGTH_UNITS = {"m": 1.0, "dm": 10.0, "cm": 100.0, "mm": 1000.0}   # user units per metre
ANGLE_UNITS = {"rad": 1.0, "deg": 180.0 / math.pi}                 # user units per radian
KIND_OF_TYPE = {0: "rail", 1: "wheel"}
KIND_OF_SUFFIX = {".prr": "rail", ".prw": "wheel"}
_BLOCK = re.compile(r"([A-Za-z_][\w.]*)\.(begin|end)")


def _strip_comment(line: str) -> str:
    """The line without its ``!`` comment (a ``!`` inside quotes is text)."""
    quoted = False
    for i, ch in enumerate(line):
        if ch == "'":
            quoted = not quoted
        elif ch == "!" and not quoted:
            return line[:i].strip()
    return line.strip()


def _value(key: str, text: str, path, number):
    try:
        if key in INT_KEYS:
            return int(float(text))
        if key in REAL_KEYS:
            return float(text)
    except ValueError:
        raise ProfileError(f"{excerpt(key)} = {excerpt(text.strip())} is not a number", path, number) from None
    return text.strip().strip("'\"")


def _parse(path: Path, max_mb: float | None = None):
    """(header dict, spline dict, points (n, 2) in user units, line numbers (n,)).

    Lines of the file are quoted in messages only as short excerpts, and only
    once the file has shown itself a SIMPACK profile (a ``*.begin`` line)."""
    blocks: dict[str, dict[str, Any]] = {"header": {}, "spline": {}}
    seen: set[str] = set()
    stack: list[str] = []
    points: list[Any] = []
    lines: list[int] = []
    begin_line = None
    with io.StringIO(read_profile_text(path, max_mb), newline=None) as fh:
        for number, raw in enumerate(fh, start=1):
            text = _strip_comment(raw)
            if not text:
                continue
            block = _BLOCK.fullmatch(text)
            if block:
                name, what = block.groups()
                if what == "begin":
                    if name not in SECTIONS:
                        raise ProfileError(f"unsupported SIMPACK section {excerpt(name)}", path, number)
                    parent = stack[-1] if stack else None
                    if SECTIONS[name] != parent or name in seen:
                        raise ProfileError(f"misplaced {excerpt(text)}", path, number)
                    stack.append(name)
                    seen.add(name)
                    begin_line = number if name == "point" else begin_line
                elif not stack or stack[-1] != name:
                    raise ProfileError(f"{excerpt(text)} without a matching {excerpt(name)}.begin", path, number)
                else:
                    stack.pop()
                continue
            section = stack[-1] if stack else None
            if section == "point":
                fields = text.split()
                try:
                    values = [float(f) for f in fields]
                except ValueError:
                    raise ProfileError(f"not a profile point: {excerpt(text)} is not numeric", path, number) from None
                if len(values) not in (2, 3):
                    raise ProfileError(f"not a profile point: {len(values)} columns, expected "
                                       "2 (y z) or 3 (y z weight)", path, number)
                points.append(values[:2])
                lines.append(number)
            elif section in blocks and "=" in text:
                key, _, val = text.partition("=")
                key = key.strip()
                blocks[section][key] = _value(key, val, path, number)
            elif not seen:  # not (yet) a SIMPACK file: say so without quoting it
                raise ProfileError("not a SIMPACK profile: the first line that is not a comment is not a "
                                   "'header.begin' block", path, number)
            else:
                raise ProfileError(f"not a SIMPACK profile: unexpected line {excerpt(text)}", path, number)
    if stack:
        raise ProfileError(f"{stack[-1]}.begin is never closed by {stack[-1]}.end", path)
    if "header" not in seen or "point" not in seen:
        raise ProfileError("not a SIMPACK profile: no header.begin ... header.end and "
                           "point.begin ... point.end blocks", path)
    if not points:
        raise ProfileError(f"empty profile: no points in the point.begin block of line {begin_line}", path)
    return blocks["header"], blocks["spline"], np.array(points, float), np.array(lines)


def _kind(header: dict, path: Path) -> str:
    by_suffix = KIND_OF_SUFFIX.get(path.suffix.lower())
    if "type" not in header:
        if by_suffix is None:
            raise ProfileError("header has no 'type' (0 rail, 1 wheel) and the suffix is not "
                               ".prr or .prw", path)
        return by_suffix
    kind = KIND_OF_TYPE.get(header["type"])
    if kind is None:
        raise ProfileError(f"header type = {header['type']}: expected 0 (rail) or 1 (wheel)", path)
    if by_suffix is not None and by_suffix != kind:
        raise ProfileError(f"header type = {header['type']} ({kind}) contradicts the suffix "
                           f"{path.suffix} ({by_suffix})", path)
    return kind


def _unit(opts: dict, key: str, table: dict, default: float, path) -> float:
    """User units per SI unit from ``key.f`` or the name ``key``."""
    if key + ".f" in opts:
        factor = opts[key + ".f"]
        if not factor > 0.0:
            raise ProfileError(f"{key}.f = {factor} must be > 0", path)
        return factor
    if key in opts:
        name = str(opts[key]).lower()
        if name not in table:
            raise ProfileError(f"{key} = {opts[key]!r}: expected one of {sorted(table)}", path)
        return table[name]
    return default


def read_simpack(path, name: str | None = None, *, max_mb: float | None = None):
    """Read a SIMPACK ``.prw`` (wheel) or ``.prr`` (rail) file as a Profile in
    vtirun's local right-hand frame [m] (see the module docstring).

    Raises :class:`ProfileError` naming the file (and line) for a file that is
    not a SIMPACK profile, an empty or too short point block, a point line that
    is not 2 or 3 numbers, or points not monotonic in y after processing.
    """
    path = Path(path)
    header, opts, pts, lines = _parse(path, max_mb)
    kind = _kind(header, path)
    y, z = pts[:, 0], pts[:, 1]
    dist = opts.get("point.dist.min", 0.0)
    if dist > 0.0:
        keep = [0]
        for i in range(1, y.size):
            if abs(y[i] - y[keep[-1]]) > dist:
                keep.append(i)
        y, z, lines = y[keep], z[keep], lines[keep]
    y = y + opts.get("shift.y", 0.0)
    z = z + opts.get("shift.z", 0.0)
    angle = opts.get("rotate", 0.0) / _unit(opts, "units.ang", ANGLE_UNITS, 1.0, path)
    if angle:
        c, s = math.cos(angle), math.sin(angle)
        y, z = c * y - s * z, s * y + c * z
    lo, hi = opts.get("bound.y.min", 1.0), opts.get("bound.y.max", 0.0)
    if lo < hi:
        inside = (y >= lo) & (y <= hi)
        y, z, lines = y[inside], z[inside], lines[inside]
    lo, hi = opts.get("bound.z.min", 1.0), opts.get("bound.z.max", 0.0)
    if lo < hi:
        z = np.clip(z, lo, hi)
    if opts.get("mirror.y", 0) == 1:
        y = -y
    if opts.get("mirror.z", 0) == 1:
        z = -z
    if opts.get("inversion", 0) == 1:
        y, z, lines = y[::-1], z[::-1], lines[::-1]
    per_metre = _unit(opts, "units.len", LENGTH_UNITS, 1000.0, path)
    return build_profile(y / per_metre, z / per_metre, lines, kind, path, name)
