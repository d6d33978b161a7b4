"""What the DEM engines share: typed input values, templates, case files and launching.

Every value taken from a case that reaches an engine input goes through ``input_number``
or ``input_count``, which accept only finite numbers or integers, so no configuration
string can become an engine command; the few strings in the inputs (boundary flags, file
names, wall-sum expressions) are built in code. Templates are Jinja2 with ``StrictUndefined``: a missing value is an error,
never an empty string.
"""

from __future__ import annotations

import importlib.resources
import json
import math
import os
import shutil
import subprocess
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import jinja2
import numpy as np
from numpy.typing import NDArray

from analysis.dem.case import (
    CASE_FILE,
    RUN_FILE,
    DEMCase,
    DEMError,
    EngineNotFoundError,
    Numerics,
    UnconvergedError,
    choose_numerics,
)
from analysis.dem.output import read_result
from analysis.geometry.lattice import Packing, write_lammps_data
from analysis.validation import ParameterError


def input_number(x: float) -> str:
    """A finite float as the shortest text that reads back exactly (nothing else passes)."""
    if isinstance(x, bool) or not isinstance(x, int | float | np.floating | np.integer):
        raise ParameterError(f"engine input values must be numbers, got {x!r}")
    v = float(x)
    if not math.isfinite(v):
        raise ParameterError(f"engine input values must be finite, got {x!r}")
    return repr(v)


def input_count(x: int) -> str:
    """An integer (not a bool) as text."""
    if isinstance(x, bool) or not isinstance(x, int | np.integer):
        raise ParameterError(f"engine input counts must be integers, got {x!r}")
    return str(int(x))


#: The package holding the engine input templates (``lammps_inputs/`` in the source tree).
TEMPLATES = "analysis.lammps_inputs"


def _template_source(name: str) -> tuple[str, str, Callable[[], bool]]:
    """Jinja2 loader function: ``<dialect>/<template>`` read from the installed package."""
    path = importlib.resources.files(TEMPLATES).joinpath(name)
    if not path.is_file():
        raise jinja2.TemplateNotFound(name)
    return path.read_text(encoding="utf-8"), str(path), lambda: True


_ENVIRONMENT = jinja2.Environment(
    loader=jinja2.FunctionLoader(_template_source),
    undefined=jinja2.StrictUndefined,
    autoescape=False,
    keep_trailing_newline=True,
)


def render(dialect: str, template: str, **values: object) -> str:
    """Render the template ``<dialect>/<template>`` with every value required."""
    try:
        return _ENVIRONMENT.get_template(f"{dialect}/{template}").render(**values)
    except jinja2.TemplateNotFound:
        raise DEMError(
            f"engine input template {dialect}/{template} is not in the installed package "
            f"{TEMPLATES}: reinstall alphatilde"
        ) from None


@dataclass(frozen=True)
class CaseFiles:
    """File names of one engine's case directory."""

    input: str
    data: str
    log: str
    history: str
    result: str
    atoms: str
    screen: str = "screen.txt"

    @property
    def outputs(self) -> tuple[str, ...]:
        """Files a run writes (removed before a new run)."""
        return (self.history, self.result, self.atoms, RUN_FILE)


def common_values(case: DEMCase, numerics: Numerics, files: CaseFiles) -> dict[str, object]:
    """Template values both engine dialects take: geometry, loads, numerics, criterion."""
    packing = case.packing()
    window = numerics.window_steps
    return {
        "n_columns": input_count(case.n_columns),
        "n_layers": input_count(case.n_particles),
        "gap": input_number(case.gap),
        "t_cold": input_number(case.t_cold),
        "t_hot": input_number(case.t_hot),
        "t_ref": input_number(case.t_ref),
        "boundary": " ".join("p" if p else "f" for p in packing.periodic),
        "x_lo": input_number(packing.box_lo[0]),
        "x_hi": input_number(packing.box_hi[0]),
        "input_name": files.input,
        "data_file": files.data,
        "history_file": files.history,
        "result_file": files.result,
        "atoms_file": files.atoms,
        "skin": input_number(0.1 * case.radius),
        "expansion_every": int(input_count(case.expansion_every)),
        "damping": input_number(numerics.damping_kg_s),
        "timestep": input_number(numerics.timestep_s),
        "force_floor": input_number(numerics.force_floor_N),
        "heat_floor": input_number(numerics.heat_floor_W),
        "tolerance": input_number(case.tolerance),
        "window_steps": input_count(window),
        "max_windows": input_count(numerics.max_steps // window),
        "max_steps": input_count(numerics.max_steps),
        "heat_capacity_scale": input_number(numerics.heat_capacity_scale),
    }


def read_converged(workdir: Path, files: CaseFiles, engine: str) -> tuple[dict, dict]:
    """``case.json`` and the engine's final record of a converged run (else raises)."""
    workdir = Path(workdir)
    meta = json.loads((workdir / CASE_FILE).read_text())
    result_path = workdir / files.result
    if not result_path.exists():
        raise DEMError(f"{result_path} missing: the case has not run (or failed)")
    info = read_result(result_path)
    if info.get("converged") is not True:
        raise UnconvergedError(f"{engine} case in {workdir} is not converged: {info}")
    return meta, info


def write_case_dir(
    case: DEMCase,
    workdir: Path,
    files: CaseFiles,
    render_input: Callable[[DEMCase, Numerics], str],
    sections: Callable[[Packing, Numerics], Mapping[str, NDArray[np.float64]]] | None = None,
) -> Path:
    """Write the data file, the input and ``case.json`` into ``workdir``; returns the input.

    The data file holds the packing at the initial radii; ``sections`` adds per-atom
    sections an engine reads from it. ``case.json`` records the case, the numerics chosen
    for it and the column and layer of every atom.
    """
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    for name in (*files.outputs, files.log, files.screen):
        (workdir / name).unlink(missing_ok=True)
    numerics = choose_numerics(case)
    packing = case.packing()
    write_lammps_data(
        packing,
        workdir / files.data,
        densities={1: case.material.density},
        radii=case.radius_at(numerics.initial_temperature_K),
        sections=None if sections is None else dict(sections(packing, numerics)),
        title=f"alphatilde {case.n_columns} x {case.n_particles} simple cubic, strain {case.strain!r}",
    )
    path = workdir / files.input
    path.write_text(render_input(case, numerics))
    meta = {
        "case": case.to_dict(),
        "numerics": numerics.to_dict(),
        "packing": {
            "n": packing.n,
            "n_columns": packing.n_columns,
            "n_layers": packing.n_layers,
            "columns": packing.columns.tolist(),
            "layers": packing.layers.tolist(),
        },
        "files": {"input": files.input, "data": files.data},
    }
    (workdir / CASE_FILE).write_text(json.dumps(meta, indent=1))
    return path


def find_executable(name: str, override_env: str, hint: str, beside: Sequence[Path] = ()) -> Path:
    """``$override_env`` if set, else the first executable of ``beside``, else ``name`` on PATH."""
    override = os.environ.get(override_env)
    if override is not None:
        path = Path(override)
        if path.is_file() and os.access(path, os.X_OK):
            return path
        raise EngineNotFoundError(f"{override_env}={override} is not an executable; {hint}")
    for path in beside:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    found = shutil.which(name)
    if found is None:
        raise EngineNotFoundError(f"executable `{name}` not found; {hint}")
    return Path(found)


def launch(
    cmd: list[str],
    workdir: Path,
    files: CaseFiles,
    np: int,
    env: Mapping[str, str],
    prefix: Sequence[str] = (),
) -> int:
    """Run ``prefix + cmd`` in ``workdir`` with output to the screen file; returns the status.

    Old outputs are removed first; ``run.json`` records the command, status, wall time and
    MPI ranks.
    """
    workdir = Path(workdir)
    if not (workdir / files.input).exists():
        raise DEMError(f"{workdir / files.input} does not exist; call write_case first")
    for name in files.outputs:
        (workdir / name).unlink(missing_ok=True)
    start = time.perf_counter()
    with (workdir / files.screen).open("w") as screen:
        proc = subprocess.run(
            [*prefix, *cmd],
            cwd=workdir,
            stdout=screen,
            stderr=subprocess.STDOUT,
            env=dict(env),
            check=False,
        )
    wall = time.perf_counter() - start
    (workdir / RUN_FILE).write_text(
        json.dumps({"command": cmd, "returncode": proc.returncode, "wall_time_s": wall, "np": np})
    )
    return proc.returncode


def check_ranks(np: int) -> int:
    """MPI ranks: an integer ≥ 1."""
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise ParameterError(f"np (MPI ranks) must be an integer >= 1, got {np!r}")
    return np


def error_lines(workdir: Path, files: CaseFiles) -> list[str]:
    """The distinct ``ERROR`` lines of the screen output and the log, in order."""
    lines: list[str] = []
    for name in (files.screen, files.log):
        path = Path(workdir) / name
        if path.exists():
            lines += [ln.strip() for ln in path.read_text(errors="replace").splitlines()]
    return list(dict.fromkeys(ln for ln in lines if ln.startswith("ERROR")))


LOST_ATOMS = (
    "particles left the box between the walls: the case is mechanically unstable "
    "(overlaps too large for the strain, or the time step too large)"
)
NON_NUMERIC = "non-numeric values (NaN/inf): the run became numerically unstable"
