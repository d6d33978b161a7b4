"""The processes a test started, found by where they run (engines left behind a stop)."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path


def processes_in(directory: Path) -> list[int]:
    """Process ids whose working directory is ``directory``."""
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            with contextlib.suppress(OSError):
                if Path(os.readlink(proc / "cwd")) == directory.resolve():
                    found.append(int(proc.name))
    return found
