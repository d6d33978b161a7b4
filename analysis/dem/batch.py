"""Many DEM cases in one process: one record per case, resumable per case.

A pipeline job runs a batch of cases of one engine (``run_batch``) instead of three jobs
per case, so the per-case cost outside the engine is that of rendering an input and
parsing an output, not of starting a workflow process. Each case keeps its own directory
and ``record.json`` (written atomically); a case whose record already holds the same case
for the same engine is kept, so an interrupted batch resumes where it stopped. Every case
is attempted; the failures are reported together at the end.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from analysis.dem.api import parse_case, run_case, write_case
from analysis.dem.case import DEMCase
from analysis.dem.errors import DEMError
from analysis.dem.reference import case_record
from analysis.validation import ParameterError

#: File name of a case's record inside its directory.
RECORD_FILE = "record.json"


class BatchError(DEMError):
    """Some cases of a batch failed (each named with its reason); the others have records."""


def _current(path: Path, engine: str, case: DEMCase) -> bool:
    """Whether ``path`` is a complete record of ``case`` run by ``engine``."""
    try:
        record = json.loads(path.read_text())
        return (
            record["engine"] == engine
            and record["case"] == case.to_dict()
            and record["result"]["converged"] is True
        )
    except (OSError, ValueError, KeyError, TypeError):
        return False


def write_record(path: Path, record: Mapping[str, Any]) -> None:
    """Write ``record`` to ``path`` atomically (a reader never sees half a record)."""
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(path)


def run_batch(
    engine: str,
    cases: Mapping[str, DEMCase],
    root: Path,
    *,
    np: int = 1,
    log: Callable[[str], None] = print,
) -> dict[str, Path]:
    """Run every case under ``root/<case id>/`` with ``engine``; returns the record paths.

    Raises ``BatchError`` after the last case if any case failed (a bad case or an engine
    failure), naming each; the records of the cases that succeeded stay.
    """
    records: dict[str, Path] = {}
    failures: list[str] = []
    for case_id, case in cases.items():
        workdir = Path(root) / case_id
        path = workdir / RECORD_FILE
        if _current(path, engine, case):
            log(f"{case_id}: kept (its record holds this case)")
            records[case_id] = path
            continue
        start = time.perf_counter()
        try:
            write_case(case, workdir, engine)
            run_case(workdir, np=np)
            result = parse_case(workdir)
            solving = time.perf_counter()
            record = case_record(workdir, case_id, result)
            solving = time.perf_counter() - solving
            write_record(path, record)
        except (DEMError, ParameterError) as exc:
            failures.append(f"{case_id}: {exc}")
            log(f"{case_id}: FAILED: {exc}")
            continue
        total = time.perf_counter() - start
        log(
            f"{case_id}: {result.steps} steps, engine {result.wall_time_s:.3f} s, "
            f"outside the engine {total - result.wall_time_s:.3f} s "
            f"(exact references {solving:.3f} s)"
        )
        records[case_id] = path
    if failures:
        raise BatchError(
            f"{len(failures)} of {len(cases)} {engine} cases failed: " + "; ".join(failures)
        )
    return records
