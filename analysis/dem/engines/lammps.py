"""LAMMPS backend: write, run and parse a ``DEMCase`` with the PyPI ``lammps`` wheel.

The input is rendered from ``lammps_inputs/lammps/steady_state.in.j2`` (Jinja2, strict
undefined) with every value baked in as a validated number, so ``lmp -in in.lammps`` in
the case directory reproduces the run. LAMMPS itself runs the steady-state loop and the
convergence test and writes JSON/YAML output (``analysis.dem.output`` reads it).

Mapping of the case onto LAMMPS (checked against the LAMMPS sources and manual):

* ``hertz/material E damp nu`` gives F = 4/3 E_eff √(R_eff) δ^{3/2} with
  E_eff = E/(2(1 − ν²)) for a wall and for a ``pair_coeff i j`` set explicitly, and the
  flat-wall R_eff = R_particle. We pass Emod = 2(1 − ν²) E^{mn} so that E_eff equals the
  paper's reduced modulus E^{mn} (Eq 5) for any pair or wall model (``rigid``: E_w = ∞).
* ``heat radius k`` gives Q = 2 k a (T_j − T_i), a = √(R_eff δ) (Eqs 7, 9). LAMMPS
  mixes unlike types with the geometric mean √(k_i k_j); we set every pair (and wall)
  explicitly to the case's conductance law, k = H/(2a), so no LAMMPS mixing is used.
* ``fix heat/flow`` updates T += Δt Q/(m c_p) (explicit Euler); ``fix set`` resets the
  diameters from the temperatures every ``expansion_every`` steps (``atom_style sphere 1``
  communicates the changed radii to ghost atoms; ``set`` leaves masses unchanged).
"""

from __future__ import annotations

import importlib.metadata
import math
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.contact import conductance, contact_radius
from analysis.dem.case import (
    DEMCase,
    DEMError,
    DEMResult,
    EngineFailedError,
    EngineNotFoundError,
    Numerics,
    UnconvergedError,
    assemble_result,
)
from analysis.dem.cluster import mpi_launcher
from analysis.dem.engines.base import (
    LOST_ATOMS,
    NON_NUMERIC,
    CaseFiles,
    check_ranks,
    common_values,
    error_lines,
    find_executable,
    input_count,
    input_number,
    launch,
    read_converged,
    render,
    write_case_dir,
)
from analysis.dem.output import read_atoms_yaml, read_history, read_result
from analysis.geometry.lattice import Packing
from analysis.materials import thermal_radius_expression
from analysis.validation import ParameterError

DIALECT = "lammps"
TEMPLATE = "steady_state.in.j2"
INPUT_FILE = "in.lammps"
DATA_FILE = "data.lammps"
LOG_FILE = "log.lammps"
SCREEN_FILE = "screen.txt"
HISTORY_FILE = "history.jsonl"
RESULT_FILE = "result.json"
ATOMS_FILE = "particles.yaml"
FILES = CaseFiles(
    INPUT_FILE, DATA_FILE, LOG_FILE, HISTORY_FILE, RESULT_FILE, ATOMS_FILE, SCREEN_FILE
)

#: Environment variable naming an ``lmp`` executable to use instead of the wheel's.
LMP_ENV = "ALPHATILDE_LMP"

INSTALL_HINT = "install the LAMMPS wheel with MPI support: pip install 'lammps[mpi]'"

#: Exit status of the input when the step limit is reached (``quit 3``).
UNCONVERGED_STATUS = 3


def effective_conductivity(law: str, k_m: float, k_n: float) -> float:
    """k such that ``heat radius k`` (Q = 2 k a ΔT) reproduces the conductance law H.

    Raises ``ParameterError`` if the law is not of the form H = 2 a k(k_m, k_n).
    """
    r, overlaps = 1.0, np.array([1e-4, 1e-2])
    h = conductance(law, k_m, k_n, r, r, overlaps)
    k = h / (2.0 * contact_radius(overlaps, 0.5 * r))
    if not math.isclose(k[0], k[1], rel_tol=1e-12):
        raise ParameterError(
            f"conductance law {law!r} is not H = 2 a k: LAMMPS `heat radius` cannot represent it"
        )
    return float(k[0])


def _lammps_modulus(e_red: float, nu: float) -> float:
    """Emod such that LAMMPS's E_eff = Emod/(2(1 − ν²)) equals the reduced modulus E^{mn}."""
    return 2.0 * (1.0 - nu**2) * e_red


def render_input(case: DEMCase, numerics: Numerics) -> str:
    """The LAMMPS input for ``case`` with every value baked in."""
    mat = case.material
    wall = case.walls[0]
    nu = mat.poisson_ratio
    e_pair = 1.0 / (2.0 * (1.0 - nu**2) / mat.youngs_modulus)
    e_wall = 1.0 / (
        (1.0 - nu**2) / mat.youngs_modulus + (1.0 - wall.poisson_ratio**2) / wall.youngs_modulus
    )
    k_pair = effective_conductivity(case.conductance, mat.conductivity, mat.conductivity)
    k_wall = effective_conductivity(case.conductance, mat.conductivity, wall.conductivity)
    walls = [
        {
            "type": input_count(1),
            "emod": input_number(_lammps_modulus(e_wall, nu)),
            "nu": input_number(nu),
            "k": input_number(k_wall),
        }
    ]
    pairs = [
        {
            "i": input_count(1),
            "j": input_count(1),
            "emod": input_number(_lammps_modulus(e_pair, nu)),
            "nu": input_number(nu),
            "k": input_number(k_pair),
        }
    ]

    def total(column: int, sign: str) -> str:
        terms = [f"c_walls[{4 * i + column}]" for i in range(len(walls))]
        return f"{sign}({'+'.join(terms)})"

    return render(
        DIALECT,
        TEMPLATE,
        **common_values(case, numerics, FILES),
        pairs=pairs,
        walls=walls,
        heat_capacities=[input_number(numerics.heat_capacity_J_kgK)],
        radius_law=thermal_radius_expression(
            "d_rref", "d_alpha", "c_temp", input_number(case.t_ref)
        ),
        force_cold_expr=total(1, ""),
        heat_cold_expr=total(2, "-"),
        force_hot_expr=total(3, "-"),
        heat_hot_expr=total(4, ""),
    )


def _sections(packing: Packing, numerics: Numerics, expansion: float) -> dict[str, np.ndarray]:
    """Per-atom data-file sections: ``Reference`` (R_ref, α) and ``Thermal`` (T, heat flow)."""
    n = packing.n
    alpha = np.full(n, expansion)
    return {
        "Reference": np.column_stack((packing.radii_ref, alpha)),
        "Thermal": np.column_stack((numerics.initial_temperature_K, np.zeros(n))),
    }


def check_case(case: DEMCase) -> DEMCase:
    """The case if LAMMPS can run it, else ``ParameterError`` (before anything is written).

    ``heat radius`` represents only conductance laws of the form H = 2 a k(k_m, k_n).
    """
    if case.engine != "lammps":
        raise ParameterError(f"lammps_engine cannot run a case for engine {case.engine!r}")
    k = case.material.conductivity
    effective_conductivity(case.conductance, k, k)
    effective_conductivity(case.conductance, k, case.walls[0].conductivity)
    return case


def write_case(case: DEMCase, workdir: Path) -> Path:
    """Write data file, input and ``case.json`` into ``workdir``; returns the input path."""
    check_case(case)
    alpha = case.material.expansion
    return write_case_dir(
        case, workdir, FILES, render_input, lambda p, num: _sections(p, num, alpha)
    )


def find_lmp() -> Path:
    """The ``lmp`` executable: $ALPHATILDE_LMP, else next to this Python, else on PATH."""
    return find_executable("lmp", LMP_ENV, INSTALL_HINT, [Path(sys.executable).parent / "lmp"])


def find_mpiexec() -> Path:
    """``mpiexec`` of the ``mpich`` wheel LAMMPS is linked against, else the one on PATH."""
    beside = Path(sys.executable).parent / "mpiexec"
    if beside.is_file() and os.access(beside, os.X_OK):
        return beside
    try:
        files = importlib.metadata.files("mpich") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for f in files:
        if f.name == "mpiexec":
            path = Path(str(f.locate())).resolve()
            if path.is_file() and os.access(path, os.X_OK):
                return path
    found = shutil.which("mpiexec")
    if found is None:
        raise EngineNotFoundError(f"`mpiexec` not found for an MPI run; {INSTALL_HINT}")
    return Path(found)


def _explain(errors: list[str]) -> str:
    text = " ".join(errors)
    if "Lost atoms" in text or "Out of range atoms" in text:
        return LOST_ATOMS
    if "Non-numeric" in text or "nan" in text.lower():
        return NON_NUMERIC
    if "Invalid diameter" in text:
        return (
            "a radius computed from a temperature became invalid (T diverged): the run became "
            "numerically unstable"
        )
    return "LAMMPS stopped with an error"


def run_case(workdir: Path, *, np: int = 1) -> None:
    """Run ``lmp -in in.lammps`` in ``workdir`` (under ``mpiexec -np np`` if np > 1).

    Raises ``EngineNotFoundError`` if LAMMPS is missing, ``EngineFailedError`` on an engine
    ERROR (lost atoms, non-numeric values), ``UnconvergedError`` at the step limit.
    """
    workdir = Path(workdir)
    check_ranks(np)
    cmd = [str(find_lmp()), "-in", INPUT_FILE, "-log", LOG_FILE, "-nocite"]
    if np > 1:
        cmd = [*mpi_launcher("lammps", np, lambda: [str(find_mpiexec()), "-np", str(np)]), *cmd]
    status = launch(cmd, workdir, FILES, np, dict(os.environ, OMP_NUM_THREADS="1"))
    if status == 0:
        return
    result = workdir / RESULT_FILE
    if status == UNCONVERGED_STATUS and result.exists():
        info = read_result(result)
        raise UnconvergedError(
            f"LAMMPS case in {workdir} did not converge within {info['steps']} steps "
            f"(max_steps {info['max_steps']}): worst relative residual {info['worst']:.3e} "
            f"> tolerance {info['tolerance']:g}; raise max_steps or check the case"
        )
    errors = error_lines(workdir, FILES)
    detail = "; ".join(errors) if errors else f"exit status {status}, no ERROR line"
    raise EngineFailedError(f"LAMMPS failed in {workdir}: {_explain(errors)} ({detail})")


def parse_case(workdir: Path) -> DEMResult:
    """Read a converged case's output into a ``DEMResult`` (raises unless converged)."""
    workdir = Path(workdir)
    meta, info = read_converged(workdir, FILES, "LAMMPS")
    history = read_history(workdir / HISTORY_FILE)
    atoms = read_atoms_yaml(workdir / ATOMS_FILE)
    pk = meta["packing"]
    n_cols, n_layers = int(pk["n_columns"]), int(pk["n_layers"])
    if len(atoms) != pk["n"]:
        raise DEMError(f"{ATOMS_FILE} has {len(atoms)} particles, expected {pk['n']}")
    atoms = atoms.assign(
        column=np.asarray(pk["columns"])[atoms["id"].to_numpy() - 1],
        layer=np.asarray(pk["layers"])[atoms["id"].to_numpy() - 1],
    ).sort_values(["column", "layer"])

    def grid(name: str) -> np.ndarray:
        return atoms[name].to_numpy().reshape(n_cols, n_layers)

    def wall(side: str, column: int) -> pd.Series:
        names = [c for c in atoms.columns if c.startswith(f"f_wall_{side}_")]
        return atoms[[c for c in names if c.endswith(f"[{column}]")]].sum(axis=1)

    by_column = atoms["column"]
    col_force = 0.5 * (wall("cold", 2) - wall("hot", 2)).groupby(by_column).sum().to_numpy()
    col_heat = 0.5 * (wall("hot", 9) - wall("cold", 9)).groupby(by_column).sum().to_numpy()
    layers = {"temperature": grid("c_temp"), "x": grid("x"), "radius": grid("radius")}
    return assemble_result("lammps", workdir, meta, info, history, layers, col_force, col_heat)
