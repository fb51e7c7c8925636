"""CONTACT slice files (``.slcs`` rail, ``.slcw`` wheel): a profile that varies
along the track, given as cross-sections at increasing positions.

Layout, as read by CONTACT (E. Vollebregt, github eve70a/CONTACT,
matlab/read_slices.m); ``%`` starts a comment::

    U_OFFSET  S_SCALE        first value line: offset [usr], scale [mm/usr]
    NSLC                     number of slices
    NFEAT NKINK NACCEL       feature, kink and acceleration counts
    U_INTPOL                 1 interpolate, 2 approximate between slices
    U_1  'file_1'            NSLC lines: position [usr] and profile file
    ...
    (kinks, accelerations, feature positions: not used here)

A slice's position is ``S_SCALE * (U + U_OFFSET)`` mm, so S_SCALE = 1000
means U is in metres. Each slice file is a two-column text profile
(:func:`vtirun.profiles.text.read_text`), looked up relative to the folder of
the slices file, then its parent folder (CONTACT's test bank keeps the
``.slcs`` beside the folder its names start with), then by bare file name.

Coordinate convention, established from the UK crossing data and assumed
for CONTACT rail slices: y toward the field side of a right-hand rail, z
down into the rail (as CONTACT's rail profile coordinates), i.e. vtirun's
local right-hand frame with no conversion. Evidence: the plain 56E1 slices
are an upright head with its crown top at z = 0 and centred within 0.13 mm
of y = 0, its gauge face (measured deeper) at -y; through the crossing the
wing rail moves away toward +y while the nose grows in on the -y side of the
flangeway, which is where the nose lies relative to the wing rail for a
wheel whose flange is on its -y side.
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from vtirun.io.profile_text import read_profile_text, read_text
from vtirun.profiles.polyline import ProfileError, excerpt
from vtirun.profiles.sliceset import SliceSet

KIND_OF_SUFFIX = {".slcs": "rail", ".slcw": "wheel"}
_SLICE_LINE = re.compile(r"""^\s*([^\s,]+)\s*,?\s*(['"])(.+?)\2\s*$""")


def _value_lines(path: Path, max_mb: float | None = None):
    """(line number, text) of the non-empty lines with ``%`` comments removed."""
    with io.StringIO(read_profile_text(path, max_mb), newline=None) as fh:
        for number, raw in enumerate(fh, start=1):
            text = raw.split("%", 1)[0].strip()
            if text:
                yield number, text


def _numbers(text: str, count: int, what: str, path, number) -> list[float]:
    fields = text.replace(",", " ").split()
    try:
        values = [float(f) for f in fields[:count]]
    except ValueError:
        values = []
    if len(values) < count:
        # the header is where a file that is no slices file at all fails: it is not quoted
        raise ProfileError(f"not a slices file: expected {what} here", path, number)
    return values


def _find(folder: Path, name: str) -> Path | None:
    for candidate in (folder / name, folder.parent / name, folder / Path(name).name):
        if candidate.is_file():
            return candidate
    return None


def read_slices(path, units: str = "m", *, max_slices: float = math.inf, max_mb: float | None = None) -> SliceSet:
    """Read a CONTACT slices file and every slice profile it lists.

    ``units`` ("m" or "mm") are those of the slice profile files (the UK
    crossing data are in metres; CONTACT's own default is mm, so say which).
    Raises :class:`ProfileError` naming the slices file and line for a bad
    header, a missing or unreadable slice file, fewer slice lines than NSLC,
    or positions that do not increase; errors inside a slice file name that
    file and line too. NSLC may be at most ``max_slices``, and the slice files
    together at most ``max_mb`` (default: the ``file_mb`` limit, vtirun.limits):
    the same file may be named by every slice.
    """
    from vtirun import limits

    path = Path(path)
    kind = KIND_OF_SUFFIX.get(path.suffix.lower(), "rail")
    budget = (limits.get("file_mb") if max_mb is None else max_mb) * 1e6
    lines = _value_lines(path, max_mb)

    def next_line(what):
        try:
            return next(lines)
        except StopIteration:
            raise ProfileError(f"not a slices file: it ends before {what}", path) from None

    number, text = next_line("U_OFFSET, S_SCALE")
    u_offset, s_scale = _numbers(text, 2, "U_OFFSET S_SCALE", path, number)
    if not s_scale > 0.0:
        raise ProfileError(f"S_SCALE = {s_scale} must be > 0 [mm per position unit]", path, number)
    number, text = next_line("NSLC")
    (nslc,) = _numbers(text, 1, "NSLC (the number of slices)", path, number)
    if not math.isfinite(nslc) or nslc != int(nslc) or nslc < 1:
        raise ProfileError(f"NSLC = {excerpt(text)} must be a positive integer", path, number)
    if nslc > max_slices:
        raise ProfileError(f"NSLC = {nslc:.4g} slices is more than the limit of {max_slices:.4g} "
                           f"({limits.how_to_raise('slices')})", path, number)
    number, text = next_line("NFEAT NKINK NACCEL")
    _numbers(text, 1, "NFEAT NKINK NACCEL", path, number)
    number, text = next_line("U_INTPOL")
    _numbers(text, 1, "U_INTPOL", path, number)

    x: list[float] = []
    profiles: list[Any] = []
    at_line: list[int] = []
    for k in range(int(nslc)):
        number, text = next_line(f"slice {k + 1} of NSLC = {int(nslc)}")
        match = _SLICE_LINE.match(text)
        if not match:
            raise ProfileError(f"slice {k + 1}: expected a position and a quoted file name, "
                               f"got {excerpt(text)}", path, number)
        try:
            u = float(match.group(1))
        except ValueError:
            raise ProfileError(f"slice {k + 1}: position {excerpt(match.group(1))} is not a number",
                               path, number) from None
        pos = s_scale * (u + u_offset) * 1e-3
        if x and pos <= x[-1]:
            raise ProfileError(f"slice {k + 1} at x = {pos:.6g} m is not after slice {k} at "
                               f"x = {x[-1]:.6g} m (line {at_line[-1]}): positions must increase",
                               path, number)
        found = _find(path.parent, match.group(3))
        if found is None:
            raise ProfileError(f"slice {k + 1}: profile file {excerpt(match.group(3))} not found next to "
                               "the slices file or in its parent folder", path, number)
        try:
            size = found.stat().st_size
        except (OSError, ValueError):
            size = 0
        budget -= size
        if budget < 0:
            raise ProfileError(f"slice {k + 1}: the slice files together are larger than the limit of "
                               f"{(limits.get('file_mb') if max_mb is None else max_mb):g} MB "
                               f"({limits.how_to_raise('file_mb')})", path, number)
        try:
            profiles.append(read_text(found, kind, units, max_mb=max_mb))
        except ProfileError as err:
            raise ProfileError(f"slice {k + 1} (x = {pos:.6g} m): {err}", path, number) from err
        x.append(pos)
        at_line.append(number)
    return SliceSet(np.array(x), tuple(profiles), source=path)
