"""Plain two-column profile files: MiniProf-style exports, CSV, CONTACT slices.

Format: one point per line, ``y z``, separated by whitespace and/or a comma
(or semicolon); ``#`` starts a comment; blank lines are skipped. Lines before
the first point that are not numbers (column titles, export headers) are
skipped as a header; after the first point every non-blank line must be a
point of exactly two numbers.

Units are an explicit argument, ``"mm"`` by default because MiniProf exports
are in millimetres; nothing is guessed from the magnitudes (but an absurd
width is reported as a probable units error). The coordinates must already
be in vtirun's local right-hand frame (y to the field side, z down, see
:mod:`vtirun.profiles.polyline`); ``mirror_y`` and ``z_up`` flip files that
use the other side or an upward z. Points may come in either y order.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np

from vtirun.io.text import InputFileError, read_input
from vtirun.profiles.checks import build_profile, length_factor
from vtirun.profiles.polyline import Profile, ProfileError, excerpt

_SPLIT = re.compile(r"[\s,;]+")


def read_profile_text(path, max_mb: float | None = None) -> str:
    """The text of a profile or slices file, checked first (a regular UTF-8 text
    file within the ``file_mb`` limit, or ``max_mb``); ProfileError otherwise."""
    try:
        return read_input(path, "profile file", limit_mb=max_mb)
    except InputFileError as exc:
        reason = f"{exc.reason} ({exc.detail})" if exc.detail else exc.reason
        raise ProfileError(reason, exc.path, exc.line) from None


def _numbers(fields: list[str]) -> list[float] | None:
    try:
        return [float(f) for f in fields]
    except ValueError:
        return None


def read_text(path, kind: str, units: str = "mm", *, name: str | None = None,
              mirror_y: bool = False, z_up: bool = False, max_mb: float | None = None) -> Profile:
    """Read a two-column profile file as a ``kind`` ("wheel" or "rail") Profile.

    ``units`` ("mm" or "m") are the file's; the result is in metres.
    Raises :class:`ProfileError` naming the file and line for a line that is
    not two numbers, an empty file, too few points or points not monotonic in y,
    and for a file that is not a regular UTF-8 text file of at most ``max_mb``
    (default: the ``file_mb`` limit, vtirun.limits).
    """
    path = Path(path)
    scale = length_factor(units, path)
    ys: list[float] = []
    zs: list[float] = []
    lines: list[int] = []
    header = 0
    with io.StringIO(read_profile_text(path, max_mb), newline=None) as fh:
        for number, raw in enumerate(fh, start=1):
            fields = [f for f in _SPLIT.split(raw.split("#", 1)[0].strip()) if f]
            if not fields:
                continue
            values = _numbers(fields)
            if values is None:
                if not ys:
                    header += 1  # a header line before the data
                    continue
                raise ProfileError(f"not a profile point: {excerpt(raw.strip())} is not numeric", path, number)
            if len(values) != 2:
                raise ProfileError(f"not a profile point: {len(values)} columns, expected 2 (y z)",
                                   path, number)
            ys.append(values[0])
            zs.append(values[1])
            lines.append(number)
    if not ys:
        if header:
            raise ProfileError(f"not a profile: {header} line(s) of text and no points (y z)", path)
        raise ProfileError("empty profile: the file holds no points", path)
    y = np.array(ys) * scale
    z = np.array(zs) * scale
    if mirror_y:
        y = -y
    if z_up:
        z = -z
    return build_profile(y, z, lines, kind, path, name, units)
