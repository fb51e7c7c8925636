"""Sweep workers that end when the sweep that started them dies.

A loky worker finishes the case it is running even when its parent was killed
(SIGKILL leaves no chance to shut the pool down), and a case can run for an hour:
each worker watches its parent and exits as soon as it is gone.
"""

from __future__ import annotations

import os
import threading
import time

_started: set[int] = set()
#: seconds between two looks at the parent
POLL = 0.5


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # it exists, owned by someone else
        return True
    try:  # a killed parent that its own parent has not reaped yet is a zombie
        with open(f"/proc/{pid}/stat", "rb") as fh:
            return fh.read().rsplit(b")", 1)[1].split()[0] != b"Z"
    except OSError:
        return True


def exit_with(parent_pid: int) -> None:
    """In a worker process: exit (status 1, at once) when ``parent_pid`` ends or this
    process is handed to another parent. Idempotent; a no-op in the parent itself."""
    if parent_pid == os.getpid() or parent_pid in _started:
        return
    _started.add(parent_pid)
    ppid = os.getppid()

    def watch():
        while True:
            time.sleep(POLL)
            if not _alive(parent_pid) or (ppid == parent_pid and os.getppid() != ppid):
                os._exit(1)

    threading.Thread(target=watch, name="vtirun-parent-watch", daemon=True).start()
