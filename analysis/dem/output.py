"""Readers of the structured output DEM engines write (JSON, JSON lines, LAMMPS YAML dumps).

Nothing here scrapes logs: the engine inputs print JSON objects and write YAML dumps
themselves, and these functions turn them into dicts and pandas objects.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
import yaml


class OutputFormatError(ValueError):
    """An engine output file is missing, empty or not in the expected format."""


def read_result(path: Path) -> dict[str, Any]:
    """The summary JSON object an engine wrote at the end of a run."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise OutputFormatError(f"{path}: not a JSON result file: {exc}") from None
    if not isinstance(data, dict) or "converged" not in data:
        raise OutputFormatError(f"{path}: a result object with a 'converged' key was expected")
    return data


def read_history(path: Path) -> pd.DataFrame:
    """Convergence history: one JSON object per line (blank lines skipped), one row each."""
    path = Path(path)
    try:
        lines = [ln for ln in path.read_text().splitlines() if ln.strip()]
        rows = [json.loads(ln) for ln in lines]
    except (OSError, ValueError) as exc:
        raise OutputFormatError(f"{path}: not a JSON-lines history: {exc}") from None
    if not rows:
        raise OutputFormatError(f"{path}: the history is empty")
    return pd.DataFrame(rows)


#: PyYAML's safe loader, in C (libyaml) where the wheel has it: the per-atom dumps are
#: parsed once per case, and the pure-Python scanner took most of a case's parse time.
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def read_atoms_yaml(path: Path) -> pd.DataFrame:
    """Per-atom table of a LAMMPS ``dump yaml``/``write_dump yaml`` file (last frame).

    Columns are the dump's keywords (``id``, ``x``, ``c_temp``, ``f_ID[2]``, …); ``id``
    and ``type`` are integers.
    """
    path = Path(path)
    try:
        frames = [d for d in yaml.load_all(path.read_text(), Loader=_SAFE_LOADER) if d]
    except (OSError, yaml.YAMLError) as exc:
        raise OutputFormatError(f"{path}: not a YAML dump: {exc}") from None
    if not frames or "keywords" not in frames[-1] or "data" not in frames[-1]:
        raise OutputFormatError(f"{path}: no dump frame with 'keywords' and 'data'")
    frame = frames[-1]
    table = pd.DataFrame(frame["data"], columns=frame["keywords"])
    for name in ("id", "type"):
        if name in table:
            table[name] = table[name].astype(int)
    return table
