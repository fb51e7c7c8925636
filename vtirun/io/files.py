"""Files written whole or not at all: temporaries named for the host and process that
writes them, renamed into place when complete, and removed by the next writer into
the folder when their process died (a killed run leaves no litter)."""

from __future__ import annotations

import os
import re
import socket
import tempfile
from pathlib import Path
from typing import Callable

_HOST = re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:32]
#: .<final name>.<host>-<pid>.<mkstemp's random part>.tmp
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.(?P<host>[A-Za-z0-9]*)-(?P<pid>\d+)\.[A-Za-z0-9_]+\.tmp$")


def temporary_file(path: str | os.PathLike) -> tuple[int, str]:
    """A new temporary file (fd, name) next to ``path``, named for this host and
    process, after removing the stale temporaries of that folder."""
    path = Path(path)
    folder = path.parent
    remove_stale_temporaries(folder)
    return tempfile.mkstemp(prefix=f".{path.name}.{_HOST}-{os.getpid()}.", suffix=".tmp", dir=folder)


def alive(pid: int) -> bool:
    """Whether process ``pid`` of this host exists (a zombie does not count)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError, OSError):
        return True  # someone else's process, or not a PID we can ask about: keep its files
    try:
        line = Path(f"/proc/{pid}/stat").read_text()  # "pid (name) state ...": Z is a zombie
        return line[line.rindex(")") + 2:].split(" ", 1)[0] != "Z"
    except (OSError, ValueError, IndexError):
        return True


def remove_stale_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporaries (see :func:`temporary_file`) in ``folder`` that were
    left by processes of this host that no longer exist, e.g. a killed run;
    returns the files removed. Temporaries of other hosts (a shared network
    folder) and of live processes are kept; nothing here raises."""
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = _TEMPORARY.match(entry.name)
        if m is None or m["host"] != _HOST or alive(int(m["pid"])):
            continue
        try:
            if entry.is_file(follow_symlinks=False):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            pass
    return removed


def write_atomically(path: str | os.PathLike, write: Callable[[str], object]) -> Path:
    """Call ``write(temporary_name)`` and rename the file it wrote to ``path``: readers
    never see a partial file, and a failure leaves none."""
    path = Path(path)
    fd, tmp = temporary_file(path)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes the file private; results are ordinary files
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
