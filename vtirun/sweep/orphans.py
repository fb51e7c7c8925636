"""Sweep workers that end when the sweep that started them dies.

A loky worker finishes the case it is running even when its parent was killed
(SIGKILL leaves no chance to shut the pool down), and a case can run for an hour:
each worker watches its parent and exits as soon as it is gone.
"""

from __future__ import annotations

import os
import threading
import time

from vtirun.io.files import alive

_started: set[int] = set()
#: seconds between two looks at the parent
POLL = 0.5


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
            if not alive(parent_pid) or (ppid == parent_pid and os.getppid() != ppid):
                os._exit(1)

    threading.Thread(target=watch, name="vtirun-parent-watch", daemon=True).start()
