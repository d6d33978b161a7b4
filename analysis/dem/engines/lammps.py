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
"""

from __future__ import annotations

import importlib.metadata
import math
import os
import shutil
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.contact import CONDUCTANCE_LAWS, conductance, contact_radius
from analysis.dem.case import DEMCase
from analysis.dem.cluster import mpi_launcher, serial_environment
from analysis.dem.engines.base import (
    CaseFiles,
    TemplateEngine,
    find_executable,
    input_count,
    input_number,
)
from analysis.dem.errors import EngineNotFoundError
from analysis.dem.numerics import Numerics
from analysis.dem.output import read_atoms_yaml
from analysis.materials import thermal_radius_expression
from analysis.validation import ParameterError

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

        return {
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
