"""Atomic writing of text files (scenario YAML, reports), and checked reading of input files."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from vtirun.errors import InputError
from vtirun.io.files import write_atomically


class InputFileError(InputError):
    """An input file that cannot be read as text; the message reads ``FILE: reason``
    (``FILE:LINE: reason (detail)`` when a line and a detail are known). ``path``,
    ``reason``, ``line`` and ``detail`` keep them."""

    def __init__(self, path, reason: str, line: int | None = None, detail: str = ""):
        self.path, self.reason, self.line, self.detail = path, reason, line, detail
        text = f"{reason} ({detail})" if detail else reason
        super().__init__(f"{path}:{line}: {text}" if line is not None else f"{path}: {text}")


def read_input(path: str | os.PathLike, what: str = "file", limit: str = "file_mb",
               limit_mb: float | None = None) -> str:
    """The text of the input file at ``path``, checked before a byte is read.

    A path with a NUL byte, a missing file, a directory, a device or pipe (such as
    /dev/zero, which never ends), a file larger than ``limit_mb`` (default: the
    limit named ``limit`` in :mod:`vtirun.limits`), bytes that are not UTF-8, or
    a NUL character are refused with :class:`InputFileError` naming the file and,
    for decoding errors, the line and column. Messages never quote the file's
    content. A leading byte-order mark is dropped.
    """
    from vtirun import limits

    name = os.fsdecode(path) if isinstance(path, (bytes, os.PathLike)) else str(path)
    if "\x00" in name:
        raise InputFileError(name.replace("\x00", "\\0"), "the file name contains a NUL byte")
    if limit_mb is None:
        limit_mb = limits.get(limit)
    try:
        info = os.stat(name)
    except OSError as exc:
        raise InputFileError(name, f"cannot read the {what} ({exc.strerror or exc})") from None
    except ValueError as exc:  # e.g. a path too long for the platform's conversion
        raise InputFileError(name, f"cannot read the {what} ({exc})") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputFileError(name, f"is a directory, not a {what}")
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(name, f"is not a regular file (a device, pipe or socket), so not a {what}")
    cap = int(limit_mb * 1e6)
    too_big = (f"is larger than the limit of {limit_mb:g} MB for a {what} "
               f"({limits.how_to_raise(limit)})")
    if info.st_size > cap:
        raise InputFileError(name, too_big.replace("is larger", f"is {info.st_size / 1e6:.3g} MB, larger", 1))
    try:
        with open(name, "rb") as fh:
            raw = fh.read(cap + 1)
    except OSError as exc:
        raise InputFileError(name, f"cannot read the {what} ({exc.strerror or exc})") from None
    if len(raw) > cap:  # it grew, or reports no size
        raise InputFileError(name, too_big)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InputFileError(name, "the file is not UTF-8 text", line,
                             f"byte 0x{raw[exc.start]:02x} at column {column}") from None
    nul = text.find("\x00")
    if nul >= 0:
        line = text.count("\n", 0, nul) + 1
        raise InputFileError(name, "the file holds a NUL character: it is not a text file", line)
    return text.removeprefix("\ufeff")


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` under a temporary name first, then rename: a crash
    never leaves a partial file under the final name."""
    return write_atomically(path, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
