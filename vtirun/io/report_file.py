"""Writing an HTML report folder."""

from __future__ import annotations

import os
from pathlib import Path

from vtirun.io.text import write_text


def write_report(folder: str | os.PathLike, page: str) -> Path:
    """Write ``page`` as folder/index.html (the folder is created if needed), atomically;
    a folder made here is removed again if the page cannot be written (no partial output)."""
    folder = Path(folder)
    made = not folder.exists()
    folder.mkdir(parents=True, exist_ok=True)
    try:
        return write_text(folder / "index.html", page)
    except BaseException:
        if made:
            try:
                folder.rmdir()  # only if still empty
            except OSError:
                pass
        raise
