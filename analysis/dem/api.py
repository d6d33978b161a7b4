"""Running DEM cases: pick an engine from the registry, write, run, parse, simulate.

``write_case`` records the engine in ``case.json``, so ``run_case`` and ``parse_case``
need only the case directory.
"""

from __future__ import annotations

import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from analysis.dem.case import DEMCase
from analysis.dem.engines import ENGINES, REGISTRY
from analysis.dem.engines.base import Engine, load_case
from analysis.dem.result import DEMResult
from analysis.materials import get_material
from analysis.validation import choice


def engine(name: str) -> Engine:
    """The registered engine ``name`` (``ParameterError`` naming the choices)."""
    return REGISTRY[choice("engine", name, ENGINES)]


def check_engine(name: str) -> None:
    """Raise ``EngineNotFoundError``, saying how to install it, unless ``name`` can run."""
    engine(name).find_executable()


def check_case(case: DEMCase, name: str) -> DEMCase:
    """The case as engine ``name`` runs it (its law as default), else ``ParameterError``."""
    return engine(name).check_case(case)


def write_case(case: DEMCase, workdir: Path, name: str = ENGINES[0]) -> Path:
    """Write the case directory for engine ``name``; returns the input path."""
    return engine(name).write_case(case, Path(workdir))


def run_case(workdir: Path, *, np: int = 1) -> None:
    """Run the case in ``workdir`` with its engine on ``np`` MPI ranks."""
    engine(load_case(workdir)[0]).run_case(Path(workdir), np=np)


def parse_case(workdir: Path) -> DEMResult:
    """The converged result of the case in ``workdir`` (``DEMError`` unless converged)."""
    return engine(load_case(workdir)[0]).parse_case(Path(workdir))


def simulate(
    case: DEMCase, name: str = ENGINES[0], workdir: Path | None = None, np: int = 1
) -> DEMResult:
    """``write_case``, ``run_case`` and ``parse_case`` in sequence (a temp dir by default)."""
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix=f"alphatilde-{name}-") as tmp:
            return simulate(case, name, Path(tmp), np)
    write_case(case, Path(workdir), name)
    run_case(Path(workdir), np=np)
    return parse_case(Path(workdir))


def lattice_case(name: str, params: Mapping[str, Any]) -> DEMCase:
    """A simple-cubic case for engine ``name`` from typed keyword arguments (material by
    preset name), as engine ``name`` runs it; ``ParameterError`` before any engine runs if
    the case is invalid or the engine cannot run it."""
    values = dict(params)
    values["material"] = get_material(str(values["material"]))
    values["columns"] = tuple(values["columns"])
    return check_case(DEMCase.lattice(**values), name)
