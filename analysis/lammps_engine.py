"""LAMMPS backend: write, run and parse a ``DEMCase`` with the PyPI ``lammps`` wheel.

The input is rendered from ``lammps_inputs/lammps/steady_state.in.j2`` (Jinja2, strict
undefined) with every value baked in as a validated number, so ``lmp -in in.lammps`` in
the case directory reproduces the run. LAMMPS itself runs the steady-state loop and the
convergence test and writes JSON/YAML output (``analysis.parsing`` reads it).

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
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import jinja2
import numpy as np
import pandas as pd

from analysis.contact import conductance, contact_radius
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
from analysis.parsing import read_atoms_yaml, read_history, read_result
from analysis.validation import ParameterError

TEMPLATE_DIR = Path(__file__).resolve().parent.parent / "lammps_inputs" / "lammps"
TEMPLATE = "steady_state.in.j2"
INPUT_FILE = "in.lammps"
DATA_FILE = "data.lammps"
LOG_FILE = "log.lammps"
SCREEN_FILE = "screen.txt"
HISTORY_FILE = "history.jsonl"
RESULT_FILE = "result.json"
ATOMS_FILE = "particles.yaml"
RUN_FILE = "run.json"

#: Environment variable naming an ``lmp`` executable to use instead of the wheel's.
LMP_ENV = "ALPHATILDE_LMP"

INSTALL_HINT = "install the LAMMPS wheel with MPI support: pip install 'lammps[mpi]'"

#: Exit status of the input when the step limit is reached (``quit 3``).
UNCONVERGED_STATUS = 3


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
            "type": _int(1),
            "emod": _num(_lammps_modulus(e_wall, nu)),
            "nu": _num(nu),
            "k": _num(k_wall),
        }
    ]
    pairs = [
        {
            "i": _int(1),
            "j": _int(1),
            "emod": _num(_lammps_modulus(e_pair, nu)),
            "nu": _num(nu),
            "k": _num(k_pair),
        }
    ]

    def total(column: int, sign: str) -> str:
        terms = [f"c_walls[{4 * i + column}]" for i in range(len(walls))]
        return f"{sign}({'+'.join(terms)})"

    packing = case.packing()
    window = numerics.window_steps
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATE_DIR),
        undefined=jinja2.StrictUndefined,
        autoescape=False,
        keep_trailing_newline=True,
    )
    return env.get_template(TEMPLATE).render(
        n_columns=_int(case.n_columns),
        n_layers=_int(case.n_particles),
        gap=_num(case.gap),
        t_cold=_num(case.t_cold),
        t_hot=_num(case.t_hot),
        t_ref=_num(case.t_ref),
        boundary=" ".join("p" if p else "f" for p in packing.periodic),
        x_lo=_num(packing.box_lo[0]),
        x_hi=_num(packing.box_hi[0]),
        input_name=INPUT_FILE,
        data_file=DATA_FILE,
        history_file=HISTORY_FILE,
        result_file=RESULT_FILE,
        atoms_file=ATOMS_FILE,
        skin=_num(0.1 * case.radius),
        pairs=pairs,
        walls=walls,
        expansion_every=case.expansion_every,
        heat_capacities=[_num(numerics.heat_capacity_J_kgK)],
        damping=_num(numerics.damping_kg_s),
        timestep=_num(numerics.timestep_s),
        force_cold_expr=total(1, ""),
        heat_cold_expr=total(2, "-"),
        force_hot_expr=total(3, "-"),
        heat_hot_expr=total(4, ""),
        force_floor=_num(numerics.force_floor_N),
        heat_floor=_num(numerics.heat_floor_W),
        tolerance=_num(case.tolerance),
        window_steps=_int(window),
        max_windows=_int(numerics.max_steps // window),
        max_steps=_int(numerics.max_steps),
        heat_capacity_scale=_num(numerics.heat_capacity_scale),
    )


def write_case(case: DEMCase, workdir: Path) -> Path:
    """Write data file, input and ``case.json`` into ``workdir``; returns the input path."""
    if case.engine != "lammps":
        raise ParameterError(f"lammps_engine cannot write a case for engine {case.engine!r}")
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    for name in (HISTORY_FILE, RESULT_FILE, ATOMS_FILE, RUN_FILE, LOG_FILE, SCREEN_FILE):
        (workdir / name).unlink(missing_ok=True)
    numerics = choose_numerics(case)
    packing = case.packing()
    n = packing.n
    write_lammps_data(
        packing,
        workdir / DATA_FILE,
        densities={1: case.material.density},
        radii=case.radius_at(numerics.initial_temperature_K),
        sections={
            "Reference": np.column_stack((packing.radii_ref, np.full(n, case.material.expansion))),
            "Thermal": np.column_stack((numerics.initial_temperature_K, np.zeros(n))),
        },
        title=f"alphatilde {case.n_columns} x {case.n_particles} simple cubic, strain {case.strain!r}",
    )
    path = workdir / INPUT_FILE
    path.write_text(render_input(case, numerics))
    meta = {
        "case": case.to_dict(),
        "numerics": numerics.to_dict(),
        "packing": {
            "n": n,
            "n_columns": packing.n_columns,
            "n_layers": packing.n_layers,
            "columns": packing.columns.tolist(),
            "layers": packing.layers.tolist(),
        },
        "files": {"input": INPUT_FILE, "data": DATA_FILE},
    }
    (workdir / CASE_FILE).write_text(json.dumps(meta, indent=1))
    return path


def find_lmp() -> Path:
    """The ``lmp`` executable: $ALPHATILDE_LMP, else next to this Python, else on PATH."""
    override = os.environ.get(LMP_ENV)
    if override is not None:
        path = Path(override)
        if path.is_file() and os.access(path, os.X_OK):
            return path
        raise EngineNotFoundError(f"{LMP_ENV}={override} is not an executable; {INSTALL_HINT}")
    beside = Path(sys.executable).parent / "lmp"
    if beside.is_file() and os.access(beside, os.X_OK):
        return beside
    found = shutil.which("lmp")
    if found is None:
        raise EngineNotFoundError(f"LAMMPS executable `lmp` not found; {INSTALL_HINT}")
    return Path(found)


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
    if "Non-numeric" in text or "nan" in text.lower():
        return "non-numeric values (NaN/inf): the run became numerically unstable"
    return "LAMMPS stopped with an error"


def run_case(workdir: Path, *, np: int = 1) -> None:
    """Run ``lmp -in in.lammps`` in ``workdir`` (under ``mpiexec -np np`` if np > 1).

    Raises ``EngineNotFoundError`` if LAMMPS is missing, ``EngineFailedError`` on an engine
    ERROR (lost atoms, non-numeric values), ``UnconvergedError`` at the step limit.
    """
    workdir = Path(workdir)
    if not (workdir / INPUT_FILE).exists():
        raise DEMError(f"{workdir / INPUT_FILE} does not exist; call write_case first")
    if isinstance(np, bool) or not isinstance(np, int) or np < 1:
        raise ParameterError(f"np (MPI ranks) must be an integer >= 1, got {np!r}")
    for name in (HISTORY_FILE, RESULT_FILE, ATOMS_FILE, RUN_FILE):
        (workdir / name).unlink(missing_ok=True)
    cmd = [str(find_lmp()), "-in", INPUT_FILE, "-log", LOG_FILE, "-nocite"]
    if np > 1:
        cmd = [str(find_mpiexec()), "-np", str(np), *cmd]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    start = time.perf_counter()
    with (workdir / SCREEN_FILE).open("w") as screen:
        proc = subprocess.run(
            cmd, cwd=workdir, stdout=screen, stderr=subprocess.STDOUT, env=env, check=False
        )
    wall = time.perf_counter() - start
    (workdir / RUN_FILE).write_text(
        json.dumps({"command": cmd, "returncode": proc.returncode, "wall_time_s": wall, "np": np})
    )
    if proc.returncode == 0:
        return
    result = workdir / RESULT_FILE
    if proc.returncode == UNCONVERGED_STATUS and result.exists():
        info = read_result(result)
        raise UnconvergedError(
            f"LAMMPS case in {workdir} did not converge within {info['steps']} steps "
            f"(max_steps {info['max_steps']}): worst relative residual {info['worst']:.3e} "
            f"> tolerance {info['tolerance']:g}; raise max_steps or check the case"
        )
    errors = _error_lines(workdir)
    detail = "; ".join(errors) if errors else f"exit status {proc.returncode}, no ERROR line"
    raise EngineFailedError(f"LAMMPS failed in {workdir}: {_explain(errors)} ({detail})")


def parse_case(workdir: Path) -> DEMResult:
    """Read a converged case's output into a ``DEMResult`` (raises unless converged)."""
    workdir = Path(workdir)
    meta = json.loads((workdir / CASE_FILE).read_text())
    result_path = workdir / RESULT_FILE
    if not result_path.exists():
        raise DEMError(f"{result_path} missing: the case has not run (or failed)")
    info = read_result(result_path)
    if not info.get("converged", False):
        raise UnconvergedError(f"LAMMPS case in {workdir} is not converged: {info}")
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
    temps, xs, radii = grid("c_temp"), grid("x"), grid("radius")
    last = history.iloc[-1]
    prev = history.iloc[-2]
    num = meta["numerics"]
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
        engine="lammps",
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
