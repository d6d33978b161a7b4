"""LIGGGHTS backend: write, run and parse a ``DEMCase`` with LIGGGHTS 3.8 (``liggghts``).

The input is rendered from ``lammps_inputs/liggghts/steady_state.in.j2`` (Jinja2, strict
undefined) with every value baked in as a validated number, so ``liggghts -in
in.liggghts`` in the case directory reproduces the run. LIGGGHTS runs the steady-state
loop and the convergence test itself and prints JSON output (read with
``analysis.parsing``). The numerics (time step, heat-capacity scaling, damping, window,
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

import json
import math
import os
import shutil
import subprocess
import time
from pathlib import Path

import jinja2
import numpy as np
import pandas as pd

from analysis.dem import (
    CASE_FILE,
    DEMCase,
    DEMError,
    DEMResult,
    EngineFailedError,
    EngineNotFoundError,
    Numerics,
    UnconvergedError,
    choose_numerics,
    convergence_metrics,
)
from analysis.packing import write_lammps_data
from analysis.parsing import OutputFormatError, read_history, read_result
from analysis.validation import ParameterError

TEMPLATE_DIR = Path(__file__).resolve().parent.parent / "lammps_inputs" / "liggghts"
TEMPLATE = "steady_state.in.j2"
INPUT_FILE = "in.liggghts"
DATA_FILE = "data.liggghts"
LOG_FILE = "log.liggghts"
SCREEN_FILE = "screen.txt"
HISTORY_FILE = "history.jsonl"
RESULT_FILE = "result.json"
ATOMS_FILE = "particles.jsonl"
RUN_FILE = "run.json"

#: Environment variable naming a ``liggghts`` executable to use instead of the one on PATH.
LIGGGHTS_ENV = "ALPHATILDE_LIGGGHTS"

INSTALL_HINT = "install it with: apt-get update && apt-get install -y liggghts"

#: The only contact-conductance law LIGGGHTS's ``fix heat/gran/conduction`` has.
LAW = "liggghts"

#: Largest relative deviation of a reported mass from the reference sphere's mass.
MASS_RTOL = 1e-12


def _num(x: float) -> str:
    """A finite float as the shortest text that reads back exactly (nothing else passes)."""
    if isinstance(x, bool) or not isinstance(x, int | float | np.floating | np.integer):
        raise ParameterError(f"engine input values must be numbers, got {x!r}")
    v = float(x)
    if not math.isfinite(v):
        raise ParameterError(f"engine input values must be finite, got {x!r}")
    return repr(v)


def _int(x: int) -> str:
    if isinstance(x, bool) or not isinstance(x, int | np.integer):
        raise ParameterError(f"engine input counts must be integers, got {x!r}")
    return str(int(x))


def engine_case(case: DEMCase) -> DEMCase:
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
    case = engine_case(case)
    mat = case.material
    packing = case.packing()
    temperatures = [
        {"id": _int(i + 1), "value": _num(t)} for i, t in enumerate(numerics.initial_temperature_K)
    ]
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATE_DIR),
        undefined=jinja2.StrictUndefined,
        autoescape=False,
        keep_trailing_newline=True,
    )
    return env.get_template(TEMPLATE).render(
        n_columns=_int(case.n_columns),
        n_layers=_int(case.n_particles),
        n_atoms=_int(packing.n),
        gap=_num(case.gap),
        mid=_num(0.5 * case.gap),
        t_cold=_num(case.t_cold),
        t_hot=_num(case.t_hot),
        t_ref=_num(case.t_ref),
        r_ref=_num(case.radius),
        alpha=_num(mat.expansion),
        mass=_num(numerics.mass_kg),
        youngs_modulus=_num(mat.youngs_modulus),
        poisson_ratio=_num(mat.poisson_ratio),
        conductivity=_num(mat.conductivity),
        heat_capacity=_num(numerics.heat_capacity_J_kgK),
        heat_capacity_scale=_num(numerics.heat_capacity_scale),
        boundary=" ".join("p" if p else "f" for p in packing.periodic),
        x_lo=_num(packing.box_lo[0]),
        x_hi=_num(packing.box_hi[0]),
        input_name=INPUT_FILE,
        data_file=DATA_FILE,
        history_file=HISTORY_FILE,
        result_file=RESULT_FILE,
        atoms_file=ATOMS_FILE,
        skin=_num(0.1 * case.radius),
        expansion_every=case.expansion_every,
        temperatures=temperatures,
        damping=_num(numerics.damping_kg_s),
        timestep=_num(numerics.timestep_s),
        force_floor=_num(numerics.force_floor_N),
        heat_floor=_num(numerics.heat_floor_W),
        tolerance=_num(case.tolerance),
        window_steps=_int(numerics.window_steps),
        max_windows=_int(numerics.max_steps // numerics.window_steps),
        max_steps=_int(numerics.max_steps),
    )


def write_case(case: DEMCase, workdir: Path) -> Path:
    """Write data file, input and ``case.json`` into ``workdir``; returns the input path."""
    case = engine_case(case)
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    for name in (HISTORY_FILE, RESULT_FILE, ATOMS_FILE, RUN_FILE, LOG_FILE, SCREEN_FILE):
        (workdir / name).unlink(missing_ok=True)
    numerics = choose_numerics(case)
    packing = case.packing()
    write_lammps_data(
        packing,
        workdir / DATA_FILE,
        densities={1: case.material.density},
        radii=case.radius_at(numerics.initial_temperature_K),
        title=f"alphatilde {case.n_columns} x {case.n_particles} simple cubic, strain {case.strain!r}",
    )
    path = workdir / INPUT_FILE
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
        "files": {"input": INPUT_FILE, "data": DATA_FILE},
    }
    (workdir / CASE_FILE).write_text(json.dumps(meta, indent=1))
    return path


def find_liggghts() -> Path:
    """The ``liggghts`` executable: $ALPHATILDE_LIGGGHTS, else the one on PATH."""
    override = os.environ.get(LIGGGHTS_ENV)
    if override is not None:
        path = Path(override)
        if path.is_file() and os.access(path, os.X_OK):
            return path
        raise EngineNotFoundError(
            f"{LIGGGHTS_ENV}={override} is not an executable; LIGGGHTS 3.8 is needed, "
            f"{INSTALL_HINT}"
        )
    found = shutil.which("liggghts")
    if found is None:
        raise EngineNotFoundError(f"LIGGGHTS executable `liggghts` not found; {INSTALL_HINT}")
    return Path(found)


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


def _error_lines(workdir: Path) -> list[str]:
    lines: list[str] = []
    for name in (SCREEN_FILE, LOG_FILE):
        path = workdir / name
        if path.exists():
            lines += [ln.strip() for ln in path.read_text(errors="replace").splitlines()]
    return list(dict.fromkeys(ln for ln in lines if ln.startswith("ERROR")))


def _explain(errors: list[str]) -> str:
    text = " ".join(errors)
    if "Lost atoms" in text or "Out of range atoms" in text:
        return (
            "particles left the box between the walls: the case is mechanically unstable "
            "(overlaps too large for the strain, or the time step too large)"
        )
    if "nan" in text.lower() or "inf" in text.lower() or "Invalid" in text:
        return "non-numeric values (NaN/inf): the run became numerically unstable"
    return "LIGGGHTS stopped with an error"


def run_case(workdir: Path, *, np: int = 1) -> None:
    """Run ``liggghts -in in.liggghts`` in ``workdir`` (under Open MPI if np > 1).

    Raises ``EngineNotFoundError`` if LIGGGHTS is missing, ``EngineFailedError`` on an
    engine ERROR (lost atoms, non-numeric values) or missing output, ``UnconvergedError``
    at the step limit.
    """
    workdir = Path(workdir)
    if not (workdir / INPUT_FILE).exists():
        raise DEMError(f"{workdir / INPUT_FILE} does not exist; call write_case first")
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise ParameterError(f"np (MPI ranks) must be an integer >= 1, got {np!r}")
    for name in (HISTORY_FILE, RESULT_FILE, ATOMS_FILE, RUN_FILE):
        (workdir / name).unlink(missing_ok=True)
    cmd = [str(find_liggghts()), "-in", INPUT_FILE, "-log", LOG_FILE, "-echo", "none"]
    if np > 1:
        cmd = [str(find_mpirun()), "-np", str(np), *cmd]
    # Open MPI refuses to start as root unless told; one thread per rank
    env = dict(
        os.environ,
        OMP_NUM_THREADS="1",
        OMPI_ALLOW_RUN_AS_ROOT="1",
        OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
    )
    # a serial run writes unbuffered, so an ERROR line survives the engine's MPI_Abort
    # (under mpirun an unbuffered stdout deadlocks Open MPI's output forwarding)
    launch = cmd
    if np == 1 and shutil.which("stdbuf") is not None:
        launch = ["stdbuf", "-o0", "-e0", *cmd]
    start = time.perf_counter()
    with (workdir / SCREEN_FILE).open("w") as screen:
        proc = subprocess.run(
            launch,
            cwd=workdir,
            stdout=screen,
            stderr=subprocess.STDOUT,
            env=env,
            check=False,
        )
    wall = time.perf_counter() - start
    (workdir / RUN_FILE).write_text(
        json.dumps({"command": cmd, "returncode": proc.returncode, "wall_time_s": wall, "np": np})
    )
    result = workdir / RESULT_FILE
    if proc.returncode == 0 and result.exists():
        info = read_result(result)
        if info.get("converged") is True:
            return
        raise UnconvergedError(
            f"LIGGGHTS case in {workdir} did not converge within {info['steps']} steps "
            f"(max_steps {info['max_steps']}): worst relative residual {info['worst']:.3e} "
            f"> tolerance {info['tolerance']:g}; raise max_steps or check the case"
        )
    errors = _error_lines(workdir)
    detail = "; ".join(errors) if errors else f"exit status {proc.returncode}, no ERROR line"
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
    meta = json.loads((workdir / CASE_FILE).read_text())
    result_path = workdir / RESULT_FILE
    if not result_path.exists():
        raise DEMError(f"{result_path} missing: the case has not run (or failed)")
    info = read_result(result_path)
    if info.get("converged") is not True:
        raise UnconvergedError(f"LIGGGHTS case in {workdir} is not converged: {info}")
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
    temps, xs, radii = grid("temperature"), grid("x"), grid("radius")
    last, prev = history.iloc[-1], history.iloc[-2]
    check = convergence_metrics(
        float(last["force_cold_N"]),
        float(last["force_hot_N"]),
        float(last["heat_cold_W"]),
        float(last["heat_hot_W"]),
        0.5 * float(prev["force_cold_N"] + prev["force_hot_N"]),
        0.5 * float(prev["heat_cold_W"] + prev["heat_hot_W"]),
        float(num["force_floor_N"]),
        float(num["heat_floor_W"]),
    )
    tol = float(meta["case"]["tolerance"])
    if max(check.values()) >= tol:
        raise DEMError(f"history of {workdir} does not meet the tolerance {tol:g}: {check}")
    run = json.loads((workdir / RUN_FILE).read_text()) if (workdir / RUN_FILE).exists() else {}

    def spread(a: np.ndarray) -> float:
        scale = max(float(np.max(np.abs(a))), np.finfo(float).tiny)
        return float((np.max(a) - np.min(a)) / scale)

    return DEMResult(
        engine="liggghts",
        force_N=0.5 * (info["force_cold_N"] + info["force_hot_N"]) / n_cols,
        heat_W=0.5 * (info["heat_cold_W"] + info["heat_hot_W"]) / n_cols,
        force_cold_N=info["force_cold_N"] / n_cols,
        force_hot_N=info["force_hot_N"] / n_cols,
        heat_cold_W=info["heat_cold_W"] / n_cols,
        heat_hot_W=info["heat_hot_W"] / n_cols,
        temperatures_K=temps.mean(axis=0),
        positions_m=xs.mean(axis=0),
        radii_m=radii.mean(axis=0),
        column_force_N=col_force,
        column_heat_W=col_heat,
        column_spread={
            "force": spread(col_force),
            "heat": spread(col_heat),
            "temperature_K": float(np.max(np.ptp(temps, axis=0))),
            "position_m": float(np.max(np.ptp(xs, axis=0))),
        },
        steps=int(info["steps"]),
        wall_time_s=float(run.get("wall_time_s", math.nan)),
        converged=True,
        heat_capacity_scale=float(info["heat_capacity_scale"]),
        timestep_s=float(info["timestep_s"]),
        n_ranks=int(run.get("np", 1)),
        convergence={k: float(info[k]) for k in check},
        history=history,
    )
