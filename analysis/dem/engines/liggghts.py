"""LIGGGHTS backend: write, run and parse a ``DEMCase`` with LIGGGHTS 3.8 (``liggghts``).

The input is rendered from ``lammps_inputs/liggghts/steady_state.in.j2`` (Jinja2, strict
undefined) with every value baked in as a validated number, so ``liggghts -in
in.liggghts`` in the case directory reproduces the run. LIGGGHTS runs the steady-state
loop and the convergence test itself and prints JSON output (read with
``analysis.dem.output``). The numerics (time step, heat-capacity scaling, damping, window,
initial temperatures) are ``analysis.dem.choose_numerics`` of the case under the
``liggghts`` conductance law, as for LAMMPS.

What LIGGGHTS 3.8 computes (CFDEMproject/LIGGGHTS-PUBLIC 3.8.0, commit 84ba3d7; see
docs/engine-liggghts.md for the derivation):

* Hertz (``normal_model_hertz.h``): F = 4/3 Y* √(R* δ) δ, Y* = [(1 − ν_i²)/Y_i +
  (1 − ν_j²)/Y_j]⁻¹ (``global_properties.cpp``, createYeff), R* = R_i R_j/(R_i + R_j) and
  R* = R_i at a wall, whose Y and ν are those of its atom type: Eqs 3–5 with the PMA's
  ``same`` wall.
* Conduction (``fix_heat_gran_conduction.cpp``, ``fix_wall_gran.cpp`` addHeatFlux):
  Q = 4 k_i k_j/(k_i + k_j) √A ΔT with A the area of the circle in which the undeformed
  bodies intersect: the ``liggghts`` law of ``analysis.contact``.
* Temperatures (``fix_scalar_transport_equation.cpp``): T += Δt Q/(m c), explicit.
* ``set diameter`` (``set.cpp``) recomputes the mass from the per-atom density,
  m = 4/3 π R³ ρ, so a thermally expanded sphere would gain mass ∝ (R/R_ref)³; the input
  resets every mass to the reference sphere's after each radius update, and
  ``parse_case`` checks the masses the engine reports (``check_masses``).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd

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
from analysis.dem.output import OutputFormatError, read_history, read_result
from analysis.materials import thermal_radius_expression
from analysis.validation import ParameterError

DIALECT = "liggghts"
TEMPLATE = "steady_state.in.j2"
INPUT_FILE = "in.liggghts"
DATA_FILE = "data.liggghts"
LOG_FILE = "log.liggghts"
SCREEN_FILE = "screen.txt"
HISTORY_FILE = "history.jsonl"
RESULT_FILE = "result.json"
ATOMS_FILE = "particles.jsonl"
FILES = CaseFiles(
    INPUT_FILE, DATA_FILE, LOG_FILE, HISTORY_FILE, RESULT_FILE, ATOMS_FILE, SCREEN_FILE
)

#: Environment variable naming a ``liggghts`` executable to use instead of the one on PATH.
LIGGGHTS_ENV = "ALPHATILDE_LIGGGHTS"

INSTALL_HINT = "install it with: apt-get update && apt-get install -y liggghts"

#: The only contact-conductance law LIGGGHTS's ``fix heat/gran/conduction`` has.
LAW = "liggghts"

#: Largest relative deviation of a reported mass from the reference sphere's mass.
MASS_RTOL = 1e-12


def check_case(case: DEMCase) -> DEMCase:
    """The case as LIGGGHTS runs it, or ``ParameterError`` if LIGGGHTS cannot run it.

    LIGGGHTS has one conductance law, ``liggghts`` (the ``DEMCase`` default for this engine);
    any other law is rejected. The
    walls are flat bodies of the particles' atom type (``same``): LIGGGHTS takes a wall's
    modulus and conductivity from a finite per-type property, and the packing has one
    type, so the ``rigid`` wall is not represented. Each particle stores one wall
    conductance, so a column needs N ≥ 2 (no particle touching both walls).
    """
    if case.engine != "liggghts":
        raise ParameterError(f"liggghts_engine cannot run a case for engine {case.engine!r}")
    if case.conductance != LAW:
        raise ParameterError(
            f"LIGGGHTS computes only the {LAW!r} conductance law (fix heat/gran/conduction), "
            f"not {case.conductance!r}"
        )
    if case.wall != "same":
        raise ParameterError(
            f"LIGGGHTS walls are bodies of the particles' own type: wall {case.wall!r} is not "
            "supported, use 'same'"
        )
    if case.n_particles < 2:
        raise ParameterError(
            "LIGGGHTS needs n_particles >= 2: a particle touching both walls would have "
            "its two wall conductances stored in one per-particle slot"
        )
    return case


def render_input(case: DEMCase, numerics: Numerics) -> str:
    """The LIGGGHTS input for ``case`` with every value baked in."""
    case = check_case(case)
    mat = case.material
    packing = case.packing()
    temperatures = [
        {"id": input_count(i + 1), "value": input_number(t)}
        for i, t in enumerate(numerics.initial_temperature_K)
    ]
    return render(
        DIALECT,
        TEMPLATE,
        **common_values(case, numerics, FILES),
        n_atoms=input_count(packing.n),
        mid=input_number(0.5 * case.gap),
        radius_law=thermal_radius_expression(
            input_number(case.radius),
            input_number(mat.expansion),
            "f_Temp",
            input_number(case.t_ref),
        ),
        mass=input_number(numerics.mass_kg),
        youngs_modulus=input_number(mat.youngs_modulus),
        poisson_ratio=input_number(mat.poisson_ratio),
        conductivity=input_number(mat.conductivity),
        heat_capacity=input_number(numerics.heat_capacity_J_kgK),
        temperatures=temperatures,
    )


def write_case(case: DEMCase, workdir: Path) -> Path:
    """Write data file, input and ``case.json`` into ``workdir``; returns the input path."""
    return write_case_dir(check_case(case), workdir, FILES, render_input)


def find_liggghts() -> Path:
    """The ``liggghts`` executable: $ALPHATILDE_LIGGGHTS, else the one on PATH."""
    return find_executable("liggghts", LIGGGHTS_ENV, f"LIGGGHTS 3.8 is needed, {INSTALL_HINT}")


def find_mpirun() -> Path:
    """Open MPI's launcher, which Debian's ``liggghts`` is linked against."""
    for name in ("mpirun.openmpi", "orterun"):
        found = shutil.which(name)
        if found is not None:
            return Path(found)
    raise EngineNotFoundError(
        "Open MPI's `mpirun.openmpi` not found for an MPI run of LIGGGHTS; "
        "install it with: apt-get update && apt-get install -y openmpi-bin"
    )


def _explain(errors: list[str]) -> str:
    text = " ".join(errors)
    if "Lost atoms" in text or "Out of range atoms" in text:
        return LOST_ATOMS
    if "nan" in text.lower() or "inf" in text.lower() or "Invalid" in text:
        return NON_NUMERIC
    return "LIGGGHTS stopped with an error"


def run_case(workdir: Path, *, np: int = 1) -> None:
    """Run ``liggghts -in in.liggghts`` in ``workdir`` (under Open MPI if np > 1).

    Raises ``EngineNotFoundError`` if LIGGGHTS is missing, ``EngineFailedError`` on an
    engine ERROR (lost atoms, non-numeric values) or missing output, ``UnconvergedError``
    at the step limit.
    """
    workdir = Path(workdir)
    check_ranks(np)
    cmd = [str(find_liggghts()), "-in", INPUT_FILE, "-log", LOG_FILE, "-echo", "none"]
    if np > 1:
        cmd = [*mpi_launcher("liggghts", np, lambda: [str(find_mpirun()), "-np", str(np)]), *cmd]
    # Open MPI refuses to start as root unless told; one thread per rank
    env = dict(
        os.environ,
        OMP_NUM_THREADS="1",
        OMPI_ALLOW_RUN_AS_ROOT="1",
        OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
    )
    # a serial run writes unbuffered, so an ERROR line survives the engine's MPI_Abort
    # (under mpirun an unbuffered stdout deadlocks Open MPI's output forwarding)
    unbuffered = np == 1 and shutil.which("stdbuf") is not None
    prefix = ["stdbuf", "-o0", "-e0"] if unbuffered else []
    status = launch(cmd, workdir, FILES, np, env, prefix)
    result = workdir / RESULT_FILE
    if status == 0 and result.exists():
        info = read_result(result)
        if info.get("converged") is True:
            return
        raise UnconvergedError(
            f"LIGGGHTS case in {workdir} did not converge within {info['steps']} steps "
            f"(max_steps {info['max_steps']}): worst relative residual {info['worst']:.3e} "
            f"> tolerance {info['tolerance']:g}; raise max_steps or check the case"
        )
    errors = error_lines(workdir, FILES)
    detail = "; ".join(errors) if errors else f"exit status {status}, no ERROR line"
    raise EngineFailedError(f"LIGGGHTS failed in {workdir}: {_explain(errors)} ({detail})")


def check_masses(atoms: pd.DataFrame, mass: float) -> float:
    """Largest relative deviation of the particle masses from ``mass``; raises above 1e-12.

    LIGGGHTS's ``set diameter`` keeps the density and scales the mass with R³; a run whose
    masses are not those of the reference sphere lost the input's mass reset.
    """
    m = atoms["mass"].to_numpy(dtype=float)
    deviation = float(np.max(np.abs(m / mass - 1.0)))
    if not deviation <= MASS_RTOL:
        worst = int(np.argmax(np.abs(m / mass - 1.0)))
        raise DEMError(
            f"LIGGGHTS changed particle masses: particle {int(atoms['id'].iloc[worst])} has "
            f"m = {m[worst]!r} kg, the reference sphere {mass!r} kg (relative deviation "
            f"{deviation:.3e} > {MASS_RTOL:g}); `set diameter` rescales the mass with R^3 "
            "at fixed density unless the mass is reset after it"
        )
    return deviation


def _read_jsonl(path: Path, what: str) -> pd.DataFrame:
    try:
        return read_history(path)
    except OutputFormatError as exc:
        raise EngineFailedError(
            f"LIGGGHTS {what} is not valid JSON (non-numeric values such as NaN?): {exc}"
        ) from None


def parse_case(workdir: Path) -> DEMResult:
    """Read a converged case's output into a ``DEMResult`` (raises unless converged)."""
    workdir = Path(workdir)
    meta, info = read_converged(workdir, FILES, "LIGGGHTS")
    history = _read_jsonl(workdir / HISTORY_FILE, "history")
    atoms = _read_jsonl(workdir / ATOMS_FILE, "particle output")
    pk = meta["packing"]
    num = meta["numerics"]
    n_cols, n_layers = int(pk["n_columns"]), int(pk["n_layers"])
    if len(atoms) != pk["n"] or len(history) < 2:
        raise DEMError(
            f"{workdir}: {len(atoms)} particles (expected {pk['n']}) and {len(history)} "
            "convergence windows (at least 2 expected)"
        )
    values = atoms.drop(columns="id").to_numpy(dtype=float)
    if not np.all(np.isfinite(values)):
        raise EngineFailedError(f"LIGGGHTS particle output in {workdir} has NaN/inf values")
    check_masses(atoms, float(num["mass_kg"]))
    ids = atoms["id"].to_numpy(dtype=int) - 1
    atoms = atoms.assign(
        column=np.asarray(pk["columns"])[ids], layer=np.asarray(pk["layers"])[ids]
    ).sort_values(["column", "layer"])

    def grid(name: str) -> np.ndarray:
        return atoms[name].to_numpy(dtype=float).reshape(n_cols, n_layers)

    by_column = atoms.groupby("column")
    col_force = 0.5 * (by_column["force_cold_N"].sum() - by_column["force_hot_N"].sum())
    col_heat = 0.5 * (by_column["heat_cold_W"].sum() + by_column["heat_hot_W"].sum())
    col_force, col_heat = col_force.to_numpy(), col_heat.to_numpy()
    layers = {"temperature": grid("temperature"), "x": grid("x"), "radius": grid("radius")}
    return assemble_result("liggghts", workdir, meta, info, history, layers, col_force, col_heat)
