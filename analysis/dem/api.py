"""Running DEM cases: pick an engine from the registry, write, run, parse, simulate.

``write_case`` records the engine in ``case.json``, so ``run_case`` and ``parse_case``
need only the case directory. ``simulate`` owns its case directory for the whole
write–run–parse: it refuses a directory holding files alphatilde did not write, holds an
exclusive lock on it (a second run on the same directory is refused, never mixed in) and
checks that the case it reads back is the case it was asked to run.
"""

from __future__ import annotations

import errno
import fcntl
import os
import sys
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

from analysis.dem.case import DEMCase
from analysis.dem.engines import ENGINES, REGISTRY
from analysis.dem.engines.base import (
    CASE_FILE,
    COMPACT_SUFFIX,
    PACKING_FILE,
    Engine,
    Progress,
    load_case,
)
from analysis.dem.errors import DEMError
from analysis.dem.reference import network_unsupported, no_reference
from analysis.dem.result import DEMResult
from analysis.materials import get_material
from analysis.validation import ParameterError, choice

#: Lock file of a case directory, held by ``simulate`` from writing to parsing.
LOCK_FILE = ".alphatilde.lock"
#: Files the pipeline adds to a case directory (``workflow/rules/dem.smk``).
PIPELINE_FILES: tuple[str, ...] = ("run.done", "record.json")


class WorkdirError(OSError):
    """The case directory cannot be used: not a directory, not writable, holding foreign
    files, or in use by another run."""


class CaseMismatchError(DEMError):
    """The case read back from a case directory is not the case that was asked for."""


def engine(name: str) -> Engine:
    """The registered engine ``name`` (``ParameterError`` naming the choices)."""
    return REGISTRY[choice("engine", name, ENGINES)]


def check_engine(name: str) -> None:
    """Raise ``EngineNotFoundError``, saying how to install it, unless ``name`` can run."""
    engine(name).find_executable()


def friction_engines() -> tuple[str, ...]:
    """The registered engines whose inputs model Coulomb friction (``Laws.friction`` > 0)."""
    return tuple(n for n, e in REGISTRY.items() if e.friction)


def check_case(case: DEMCase, name: str) -> DEMCase:
    """The case as engine ``name`` runs it (its law as default), else ``ParameterError``:
    also for a packing the network solver has no model for (``network_unsupported``), whose
    run could not be checked against an exact reference. A frictional case (``no_reference``)
    is accepted by the engines that model friction and has no exact reference at all: its
    record says so and nothing is validated against the network."""
    if case.laws.friction > 0.0 and name not in friction_engines():
        raise ParameterError(
            f"friction {case.laws.friction!r}: engine {name!r} runs frictionless contacts "
            f"only; engines with Coulomb friction: {', '.join(friction_engines()) or 'none'}"
        )
    checked = engine(name).check_case(case)
    if no_reference(checked):
        return checked
    if checked.lattice_geometry is None:
        reason = network_unsupported(checked)
        if reason:
            raise ParameterError(f"a packing needs an exact reference to check the run: {reason}")
    return checked


def write_case(case: DEMCase, workdir: Path, name: str = ENGINES[0]) -> Path:
    """Write the case directory for engine ``name`` (``check_case`` first); returns the
    input path."""
    return engine(name).write_case(check_case(case, name), Path(workdir))


def run_case(
    workdir: Path,
    *,
    np: int = 1,
    progress: Callable[[Progress], None] | None = None,
    interval_s: float = 5.0,
) -> None:
    """Run the case in ``workdir`` with its engine on ``np`` MPI ranks (``progress`` is
    called with the latest convergence window every ``interval_s`` while it runs)."""
    engine(load_case(workdir)[0]).run_case(
        Path(workdir), np=np, progress=progress, interval_s=interval_s
    )


def parse_case(workdir: Path) -> DEMResult:
    """The converged result of the case in ``workdir`` (``DEMError`` unless converged)."""
    return engine(load_case(workdir)[0]).parse_case(Path(workdir))


def case_directory_files() -> frozenset[str]:
    """Every file name alphatilde writes into a case directory (any engine)."""
    names = {CASE_FILE, PACKING_FILE, LOCK_FILE, *PIPELINE_FILES}
    for eng in REGISTRY.values():
        files = eng.files  # type: ignore[attr-defined]
        names.update((files.input, files.data, files.log, files.screen, *files.outputs))
        names.update(name + COMPACT_SUFFIX for name in (files.log, files.screen))
    return frozenset(names)


def prepare_workdir(workdir: Path) -> Path:
    """Create ``workdir`` if needed; ``WorkdirError`` unless it is a writable directory
    holding only files alphatilde writes (an earlier case's may be replaced)."""
    path = Path(workdir)
    if path.exists() and not path.is_dir():
        raise WorkdirError(f"workdir {path} exists and is not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WorkdirError(f"cannot create workdir {path}: {exc.strerror}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise WorkdirError(f"workdir {path} is not writable")
    foreign = sorted(p.name for p in path.iterdir() if p.name not in case_directory_files())
    if foreign:
        shown = ", ".join(foreign[:3]) + (", …" if len(foreign) > 3 else "")
        raise WorkdirError(
            f"workdir {path} holds {len(foreign)} file(s) alphatilde did not write ({shown}); "
            "give an empty or new directory"
        )
    return path


@contextmanager
def locked(workdir: Path) -> Iterator[None]:
    """Hold an exclusive lock on the case directory (``WorkdirError`` if another process
    holds it); the lock file records the holder's process id."""
    path = Path(workdir) / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise WorkdirError(f"cannot create the lock file {path}: {exc.strerror}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "unknown"
            raise WorkdirError(
                f"workdir {workdir} is in use by another alphatilde run (pid {holder}); "
                "wait for it or give another --workdir"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)


def check_read_back(workdir: Path, case: DEMCase, name: str, result: DEMResult) -> None:
    """``CaseMismatchError`` unless ``workdir`` holds engine ``name``'s run of ``case``."""
    found_engine, found, _ = load_case(workdir)
    if found_engine != name or result.engine != name:
        raise CaseMismatchError(
            f"{workdir} holds a {found_engine} result, not the {name} run asked for"
        )
    if found.to_dict() != case.to_dict():
        raise CaseMismatchError(
            f"{workdir}/{CASE_FILE} no longer holds the case asked for (another run wrote "
            "the directory); run again in a directory of its own"
        )


def simulate(
    case: DEMCase,
    name: str = ENGINES[0],
    workdir: Path | None = None,
    np: int = 1,
    progress: Callable[[Progress], None] | None = None,
    interval_s: float = 5.0,
) -> DEMResult:
    """``write_case``, ``run_case`` and ``parse_case`` in sequence (a temp dir by default)
    under the directory's lock, checking that the result read back is this case's;
    ``progress`` and ``interval_s`` as in ``run_case``."""
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix=f"alphatilde-{name}-") as tmp:
            return simulate(case, name, Path(tmp), np, progress, interval_s)
    case = check_case(case, name)
    path = prepare_workdir(Path(workdir))
    with locked(path):
        write_case(case, path, name)
        run_case(path, np=np, progress=progress, interval_s=interval_s)
        result = parse_case(path)
        check_read_back(path, case, name, result)
    return result


def progress_printer(stream: TextIO = sys.stderr) -> Callable[[Progress], None]:
    """A ``progress`` callback printing one line per report: step, the worst convergence
    measure against the tolerance and the time left."""

    def report(p: Progress) -> None:
        stream.write(f"alphatilde: {p.describe()}\n")
        stream.flush()

    return report


def lattice_case(name: str, params: Mapping[str, Any]) -> DEMCase:
    """A simple-cubic case for engine ``name`` from typed keyword arguments (material by
    preset name), as engine ``name`` runs it; ``ParameterError`` before any engine runs if
    the case is invalid or the engine cannot run it."""
    values = dict(params)
    values["material"] = get_material(str(values["material"]))
    values["columns"] = tuple(values["columns"])
    return check_case(DEMCase.lattice(**values), name)
