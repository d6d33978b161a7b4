"""LAMMPS engine: a ``DEMCase`` run with the PyPI ``lammps`` wheel.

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
  diameters from the temperatures every ``expansion_every`` steps with the one R(T) law
  (``analysis.materials.thermal_radius_expression``; ``atom_style sphere 1`` communicates
  the changed radii to ghost atoms; ``set`` leaves masses unchanged).

Beside the engine, ``MDRChain`` runs the paper's chain with LAMMPS's elasto-plastic ``mdr``
normal model (Zunker and Kamrin 2024) from ``lammps_inputs/lammps/mdr_chain.in.j2``: an
independent engine result beside the PMA's ``thornton`` law (docs/assumptions.md P2). What
mdr needs and the input does: ``newton off``; rigid flat walls as ``fix wall/gran/region``
with the pair's mdr coefficients (``fix wall/gran`` is refused), so the wall model is
``rigid``; a monotonic loading path (the hot wall approaches touching spheres, mdr builds
its plastic state incrementally); the wall heat in column 10 of the wall fix (column 9
holds mdr's contact area). mdr keeps its own apparent radius (plastic growth) and
reference radius Ro, so thermal expansion is combined with it by a named rule
(``MDR_EXPANSIONS``).
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import os
import shutil
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.contact import CONDUCTANCE_LAWS, conductance, contact_radius
from analysis.dem.case import HEATING_PATHS, DEMCase
from analysis.dem.cluster import mpi_launcher, serial_environment
from analysis.dem.engines.base import (
    CASE_FILE,
    RUN_FILE,
    CaseFiles,
    TemplateEngine,
    error_lines,
    find_executable,
    initial_numerics,
    input_count,
    input_number,
    launch,
    ramp_windows,
    render,
)
from analysis.dem.errors import EngineFailedError, EngineNotFoundError, UnconvergedError
from analysis.dem.numerics import Numerics
from analysis.dem.output import read_atoms_yaml, read_result
from analysis.geometry.io import write_data
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304, Material, thermal_radius_expression
from analysis.models.solve import check_loads
from analysis.validation import ParameterError, choice, positive

#: Environment variable naming an ``lmp`` executable to use instead of the wheel's.
LMP_ENV = "ALPHATILDE_LMP"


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


def lammps_modulus(e_red: float, nu: float) -> float:
    """Emod such that LAMMPS's E_eff = Emod/(2(1 − ν²)) equals the reduced modulus E^{mn}."""
    return 2.0 * (1.0 - nu**2) * e_red


def _representable(law: str) -> bool:
    try:
        effective_conductivity(law, 1.0, 1.0)
    except ParameterError:
        return False
    return True


class LammpsEngine(TemplateEngine):
    """LAMMPS (``pair_style granular``, ``fix heat/flow``, ``fix wall/gran``)."""

    name = "lammps"
    law = "batchelor-obrien"
    laws = tuple(law for law in CONDUCTANCE_LAWS if _representable(law))
    label = "LAMMPS"
    #: srun's PMI plugin for the ranks of a SLURM job: the wheel is linked against MPICH (PMI-2).
    srun_mpi = "pmi2"
    dialect = "lammps"
    files = CaseFiles("lammps", atoms="particles.yaml")
    install_hint = "install the LAMMPS wheel with MPI support: pip install 'lammps[mpi]'"
    options = ("-nocite",)
    unconverged_status = 3  # the input's `quit 3` at the step limit
    #: Quasi-static path: a continuous ramp of the wall temperature (an equal-style variable of the step), after a hold at T_ref.
    ramp = "linear"
    holds_at_t_ref = True
    #: ``Laws.friction`` > 0: ``tangential mindlin`` (history, k_t from E, ν) on every pair
    #: and wall contact, rotations integrated (``nve/sphere``) and damped (``viscous/sphere``);
    #: the continuous ramp keeps the wall fixes, so both heating paths keep their history.
    friction = True
    friction_paths = HEATING_PATHS

    def find_executable(self) -> Path:
        """``lmp``: $ALPHATILDE_LMP, else next to this Python, else on PATH."""
        beside = [Path(sys.executable).parent / "lmp"]
        return find_executable("lmp", LMP_ENV, self.install_hint, beside)

    def find_mpiexec(self) -> Path:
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
            raise EngineNotFoundError(f"`mpiexec` not found for an MPI run; {self.install_hint}")
        return Path(found)

    def launcher(self, np: int) -> tuple[list[str], dict[str, str]]:
        """``mpiexec -np K`` for K > 1 (``srun`` as the tasks of a SLURM job,
        ``analysis.dem.cluster.mpi_launcher``); one OpenMP thread per rank."""
        env = dict(os.environ, OMP_NUM_THREADS="1")
        if np == 1:
            return [], serial_environment(env)
        own = lambda: [str(self.find_mpiexec()), "-np", str(np)]  # noqa: E731
        return mpi_launcher(self.srun_mpi, np, own), env

    def refuse(self, case: DEMCase) -> None:
        """``heat radius`` represents only conductance laws of the form H = 2 a k(k_m, k_n)."""
        k = case.laws.material.conductivity
        effective_conductivity(case.conductance, k, k)
        effective_conductivity(case.conductance, k, case.walls[0].conductivity)

    def template_values(self, case: DEMCase, numerics: Numerics) -> dict[str, object]:
        """Pair and wall coefficients of every type, heat capacities, the R(T) law."""
        mat = case.laws.material
        wall = case.walls[0]
        nu = mat.poisson_ratio
        e_pair = 1.0 / (2.0 * (1.0 - nu**2) / mat.youngs_modulus)
        e_wall = 1.0 / (
            (1.0 - nu**2) / mat.youngs_modulus + (1.0 - wall.poisson_ratio**2) / wall.youngs_modulus
        )
        k_pair = effective_conductivity(case.conductance, mat.conductivity, mat.conductivity)
        k_wall = effective_conductivity(case.conductance, mat.conductivity, wall.conductivity)
        types = range(1, case.packing.n_types + 1)
        walls = [
            {
                "type": input_count(t),
                "emod": input_number(lammps_modulus(e_wall, nu)),
                "nu": input_number(nu),
                "k": input_number(k_wall),
            }
            for t in types
        ]
        pairs = [
            {
                "i": input_count(i),
                "j": input_count(j),
                "emod": input_number(lammps_modulus(e_pair, nu)),
                "nu": input_number(nu),
                "k": input_number(k_pair),
            }
            for i in types
            for j in types
            if i <= j
        ]

        def total(column: int, sign: str) -> str:
            terms = [f"c_walls[{4 * i + column}]" for i in range(len(walls))]
            return f"{sign}({'+'.join(terms)})"

        mu = case.laws.friction
        # rotational drag at the translational drag's rate γ/m: γ_rot = γ I/m = γ (2/5) R̄²
        r_mean = float(np.mean(case.packing.radii_ref))
        return {
            "friction": input_number(mu) if mu > 0.0 else None,
            "rotational_damping": input_number(0.4 * numerics.damping_kg_s * r_mean**2),
            "pairs": pairs,
            "walls": walls,
            "heat_capacities": [input_number(numerics.heat_capacity_J_kgK) for _ in types],
            "radius_law": thermal_radius_expression(
                "d_rref",
                "d_alpha",
                "c_temp",
                input_number(case.t_ref),
                strain_table=case.laws.material.thermal_strain_table,
            ),
            "force_cold_expr": total(1, ""),
            "heat_cold_expr": total(2, "-"),
            "force_hot_expr": total(3, "-"),
            "heat_hot_expr": total(4, ""),
        }

    def data_sections(self, case: DEMCase, numerics: Numerics) -> dict[str, np.ndarray]:
        """``Reference`` (R_ref, α) and ``Thermal`` (T, heat flow) per atom."""
        n = case.packing.n
        return {
            "Reference": np.column_stack((case.packing.radii_ref, case.expansion)),
            "Thermal": np.column_stack((numerics.initial_temperature_K, np.zeros(n))),
        }

    def explain(self, errors: list[str]) -> str:
        """Adds the invalid-diameter failure of a runaway temperature."""
        if any("Invalid diameter" in e for e in errors):
            return (
                "a radius computed from a temperature became invalid (T diverged): the run "
                "became numerically unstable"
            )
        return super().explain(errors)

    def read_particles(self, workdir: Path, numerics: Mapping[str, Any]) -> pd.DataFrame:
        """The final ``write_dump yaml``: wall forces and heats summed over the wall fixes."""
        atoms = read_atoms_yaml(Path(workdir) / self.files.atoms)

        def wall(side: str, column: int) -> pd.Series:
            names = [c for c in atoms.columns if c.startswith(f"f_wall_{side}_")]
            return atoms[[c for c in names if c.endswith(f"[{column}]")]].sum(axis=1)

        return pd.DataFrame(
            {
                "id": atoms["id"],
                "x": atoms["x"],
                "y": atoms["y"],
                "z": atoms["z"],
                "radius": atoms["radius"],
                "temperature": atoms["c_temp"],
                "force_cold_N": wall("cold", 2),
                "force_hot_N": -wall("hot", 2),
                "heat_cold_W": -wall("cold", 9),
                "heat_hot_W": wall("hot", 9),
            }
        )


ENGINE = LammpsEngine()


#: How thermal expansion is combined with mdr's own per-atom radius state (mdr has no
#: thermal expansion; it grows the apparent radius R by plastic volume conservation and
#: keeps a reference radius Ro): ``additive`` (default): every ``expansion_every`` steps R
#: grows by the change of R_th(T) = R_ref[1 + α(T − T_ref)] since the last update and Ro is
#: set to R_th(T), so mdr's plastic growth R − Ro is kept and its volume bookkeeping starts
#: from the thermally expanded sphere; ``reset``: R = R_th(T) (mdr's plastic growth is
#: discarded every update, Ro stays R_ref); ``none``: no thermal expansion (conduction only).
MDR_EXPANSIONS: tuple[str, ...] = ("additive", "reset", "none")
#: Drag during the mdr chain's loading, as a fraction of the drag critical for the lowest
#: mode: the drag's force on the moving particles over-loads the contacts near the moving
#: wall, which mdr remembers as plastic history (measured at ε = 0.005, N = 10: over 1000
#: mechanical relaxation times the wall force after a constant-speed load with the full
#: drag is 2.0 % below the converged 18.217 N, after the smooth load with 0.1 × the drag
#: 7e-5 below; over 3000, 2e-6 below).
MDR_LOAD_DRAG = 0.1
#: Steps of the mdr chain per step of the Hertz chain's time step (its windows, load and
#: ramp keep their physical durations): with the Hertz step the loaded chain at ε = 0.05
#: grows a mode exponentially ~400 steps after its relaxation and settles off balance
#: (wall forces 157.71 and 157.74 N); with half of it the chain stays at 161.708 N.
MDR_SUBSTEPS = 2
#: Case files of an mdr chain run (``in.mdr``, ``data.mdr``, ``log.mdr``, …).
MDR_FILES = CaseFiles("mdr", atoms="particles.yaml")


@dataclass(frozen=True)
class MDRChain:
    """The paper's chain with LAMMPS's ``mdr`` elasto-plastic normal model (SI units).

    N touching spheres at T_ref between rigid walls at x = 0 and x = 2 N R_ref; the hot wall
    moves to L = 2 N R_ref (1 − ε) along a smooth step over ``load_times`` slowest
    mechanical relaxation times with ``MDR_LOAD_DRAG`` × the drag;
    once the chain is in balance both walls ramp from T_ref to T1, T2 over the
    quasi-static ramp of the equivalent Hertz case (``hertz_case``) and the run holds to
    the steady-state criterion (``tolerance``) of the other DEM runs. The mdr yield stress
    is the material's σ_y; E and ν its moduli; the walls are rigid flats (mdr's walls).

    Attributes:
        strain: ε ∈ (0, 1); t_cold, t_hot: T1, T2 [K]; t_ref: T_ref [K] (default T1).
        n_particles: N; radius: R_ref [m]; material: constant E, ν, k, α and finite σ_y.
        expansion: a name of ``MDR_EXPANSIONS``.
        tolerance: steady-state tolerance; load_times: length of the loading in slowest
            mechanical relaxation times 1/ω_min (of the Hertz chain).
    """

    strain: float
    t_cold: float
    t_hot: float
    t_ref: float | None = None
    n_particles: int = 10
    radius: float = 1e-3
    material: Material = STAINLESS_304
    expansion: str = "additive"
    tolerance: float = 1e-6
    load_times: float = 3000.0

    def __post_init__(self) -> None:
        strain, t_cold, t_hot, t_ref = check_loads(
            self.strain,
            self.t_cold,
            self.t_hot,
            self.t_ref,
            n_particles=self.n_particles,
            radius=self.radius,
            material=self.material,
            wall="rigid",
        )
        for name, value in (("strain", strain), ("t_cold", t_cold), ("t_hot", t_hot)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "t_ref", t_ref)
        mat = self.material
        if mat.temperature_dependent:
            raise ParameterError(
                f"material {mat.name}: the mdr chain holds E, nu, k, alpha and sigma_y per "
                "atom type; use a constant-property material"
            )
        if not math.isfinite(mat.yield_strength):
            raise ParameterError(
                f"material {mat.name}: mdr needs a finite yield_strength (sigma_y), got inf"
            )
        if mat.poisson_ratio < 0.0:
            raise ParameterError(
                f"material {mat.name}: mdr needs a Poisson ratio in [0, 0.5], got "
                f"{mat.poisson_ratio!r}"
            )
        choice("expansion", self.expansion, MDR_EXPANSIONS)
        positive("load_times", self.load_times)

    def hertz_case(self) -> DEMCase:
        """The Hertz chain with rigid walls and the quasi-static path: its numerics (time
        step, heat capacity, drag, windows, floors, the heating ramp) are the mdr run's.
        mdr's elastic branch is Hertz and its plastic branch softer, so the Hertz time step
        bounds it."""
        return DEMCase.lattice(
            strain=self.strain,
            t_cold=self.t_cold,
            t_hot=self.t_hot,
            t_ref=self.t_ref,
            n_particles=self.n_particles,
            radius=self.radius,
            material=self.material,
            wall="rigid",
            conductance=ENGINE.law,
            path="quasi-static",
            tolerance=self.tolerance,
        )

    def packing(self) -> Packing:
        """Touching spheres at T_ref: x_m = (2m − 1) R_ref, walls at 0 and 2 N R_ref."""
        n, r = self.n_particles, self.radius
        x = (2.0 * np.arange(n) + 1.0) * r
        return Packing(
            np.column_stack((x, np.full(n, r), np.full(n, r))),
            np.full(n, r),
            np.ones(n, dtype=np.int64),
            (0.0, 0.0, 0.0),
            (2.0 * n * r, 2.0 * r, 2.0 * r),
            (False, False, False),
        )


@dataclass(frozen=True)
class MDRResult:
    """Steady state of an ``MDRChain`` run (SI units, particles in chain order).

    ``loaded_force_N``: the wall force of the loaded chain at T_ref before the heating;
    ``reference_radii_m``: mdr's Ro at the end (R_th(T) under ``additive``).
    """

    force_cold_N: float
    force_hot_N: float
    heat_cold_W: float
    heat_hot_W: float
    loaded_force_N: float
    temperatures_K: np.ndarray
    radii_m: np.ndarray
    reference_radii_m: np.ndarray
    positions_m: np.ndarray
    steps: int
    wall_time_s: float

    @property
    def force_N(self) -> float:
        """Mean of the two wall forces [N]."""
        return 0.5 * (self.force_cold_N + self.force_hot_N)

    @property
    def heat_W(self) -> float:
        """Mean of the two wall heats [W] (positive from the hot to the cold wall)."""
        return 0.5 * (self.heat_cold_W + self.heat_hot_W)


def write_mdr_chain(chain: MDRChain, workdir: Path) -> Path:
    """Write ``data.mdr``, ``in.mdr`` (from ``mdr_chain.in.j2``) and ``case.json`` (the
    chain, its numerics, the load and ramp steps) into ``workdir``."""
    if not isinstance(chain, MDRChain):
        raise ParameterError(f"chain must be an MDRChain, got {chain!r}")
    case = chain.hertz_case()
    numerics = initial_numerics(case)
    mat = chain.material
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    packing = chain.packing()
    n = packing.n
    write_data(
        packing,
        workdir / MDR_FILES.data,
        densities={1: mat.density},
        sections={
            "Reference": np.column_stack((packing.radii_ref, np.full(n, mat.expansion))),
            "Thermal": np.column_stack((np.full(n, chain.t_ref), np.zeros(n))),
        },
        title="alphatilde lammps mdr chain",
    )
    timestep = numerics.timestep_s / MDR_SUBSTEPS
    window = numerics.window_steps * MDR_SUBSTEPS
    load = max(1, math.ceil(chain.load_times * numerics.tau_mechanical_s / timestep))
    load = window * math.ceil(load / window)
    ramp = ramp_windows(case, numerics) * window
    k = mat.conductivity
    values = {
        "n_atoms": input_count(n),
        "x_lo": input_number(0.0),
        "x_hi": input_number(packing.box_hi[0]),
        "gap": input_number(packing.box_hi[0] * (1.0 - chain.strain)),
        "travel": input_number(packing.box_hi[0] * chain.strain),
        "t_cold": input_number(chain.t_cold),
        "t_hot": input_number(chain.t_hot),
        "t_ref": input_number(chain.t_ref),
        "input_name": MDR_FILES.input,
        "data_file": MDR_FILES.data,
        "history_file": MDR_FILES.history,
        "result_file": MDR_FILES.result,
        "atoms_file": MDR_FILES.atoms,
        "skin": input_number(0.1 * chain.radius),
        "emod": input_number(mat.youngs_modulus),
        "nu": input_number(mat.poisson_ratio),
        "yield_stress": input_number(mat.yield_strength),
        "k_pair": input_number(effective_conductivity(ENGINE.law, k, k)),
        "k_wall": input_number(effective_conductivity(ENGINE.law, k, math.inf)),
        "expansion": chain.expansion,
        "expansion_every": input_count(case.control.expansion_every),
        "radius_law": thermal_radius_expression(
            "d_rref", "d_alpha", "c_temp", input_number(chain.t_ref)
        ),
        "load_steps": input_count(load),
        "ramp_steps": int(input_count(ramp)),
        "ramp_steps_or_one": input_count(max(ramp, 1)),
        "heat_capacity": input_number(numerics.heat_capacity_J_kgK),
        "damping": input_number(numerics.damping_kg_s),
        "load_damping": input_number(MDR_LOAD_DRAG * numerics.damping_kg_s),
        "timestep": input_number(timestep),
        "window_steps": input_count(window),
        "max_windows": input_count(numerics.max_steps // numerics.window_steps),
        "force_floor": input_number(numerics.force_floor_N),
        "heat_floor": input_number(numerics.heat_floor_W),
        "tolerance": input_number(chain.tolerance),
    }
    path = workdir / MDR_FILES.input
    path.write_text(render(ENGINE.dialect, "mdr_chain.in.j2", **values))
    meta = {
        "engine": ENGINE.name,
        "mdr_chain": {
            "strain": chain.strain,
            "t_cold": chain.t_cold,
            "t_hot": chain.t_hot,
            "t_ref": chain.t_ref,
            "n_particles": chain.n_particles,
            "radius": chain.radius,
            "material": mat.name,
            "expansion": chain.expansion,
            "tolerance": chain.tolerance,
            "load_times": chain.load_times,
        },
        "numerics": numerics.to_dict(),
        "load_steps": load,
        "ramp_steps": ramp,
    }
    (workdir / CASE_FILE).write_text(json.dumps(meta, indent=1))
    return path


def run_mdr_chain(workdir: Path) -> MDRResult:
    """Run ``in.mdr`` in ``workdir`` on one process and read its steady state.

    ``EngineNotFoundError`` without ``lmp``; ``UnconvergedError`` when a stage reaches its
    window limit; ``EngineFailedError`` on an engine error or a non-finite output.
    """
    workdir = Path(workdir)
    exe = str(ENGINE.find_executable())
    cmd = [exe, "-in", MDR_FILES.input, "-log", MDR_FILES.log, *ENGINE.options]
    _, env = ENGINE.launcher(1)
    status = launch(cmd, workdir, MDR_FILES, 1, env)
    result = workdir / MDR_FILES.result
    info = read_result(result) if result.exists() else None
    if info is None or status not in (0, ENGINE.unconverged_status):
        errors = error_lines(workdir, MDR_FILES)
        detail = "; ".join(errors) if errors else f"exit status {status}, no ERROR line"
        raise EngineFailedError(f"lammps mdr chain failed in {workdir}: {detail}")
    if info.get("converged") is not True:
        raise UnconvergedError(
            f"lammps mdr chain in {workdir} did not reach the steady state ({info['status']} "
            f"after {info['steps']} steps, worst {info['worst']:.3e} > tolerance "
            f"{info['tolerance']:g})"
        )
    atoms = read_atoms_yaml(workdir / MDR_FILES.atoms).sort_values("id")
    scalars = {key: float(info[key]) for key in (
        "force_cold_N", "force_hot_N", "heat_cold_W", "heat_hot_W", "loaded_force_N")}  # fmt: skip
    arrays = {
        "temperatures_K": atoms["c_temp"].to_numpy(dtype=float),
        "radii_m": atoms["radius"].to_numpy(dtype=float),
        "reference_radii_m": atoms["d_Ro"].to_numpy(dtype=float),
        "positions_m": atoms["x"].to_numpy(dtype=float),
    }
    values = [*scalars.values(), *(v for a in arrays.values() for v in a)]
    if not all(math.isfinite(v) for v in values):
        raise EngineFailedError(f"lammps mdr chain in {workdir}: non-finite values in the output")
    wall = json.loads((workdir / RUN_FILE).read_text())["wall_time_s"]
    return MDRResult(**scalars, **arrays, steps=int(info["steps"]), wall_time_s=float(wall))


def simulate_mdr_chain(chain: MDRChain, workdir: Path) -> MDRResult:
    """``write_mdr_chain`` then ``run_mdr_chain``."""
    write_mdr_chain(chain, workdir)
    return run_mdr_chain(workdir)
