"""LIGGGHTS engine: a ``DEMCase`` run with LIGGGHTS 3.8 (Debian's ``liggghts``).

The input is rendered from ``lammps_inputs/liggghts/steady_state.in.j2`` (Jinja2, strict
undefined) with every value baked in as a validated number, so ``liggghts -in
in.liggghts`` in the case directory reproduces the run. LIGGGHTS runs the steady-state
loop and the convergence test itself and prints JSON output.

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
  ``read_particles`` checks the masses the engine reports (``check_masses``).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.dem.case import DEMCase
from analysis.dem.cluster import mpi_launcher, serial_environment
from analysis.dem.engines.base import (
    CaseFiles,
    TemplateEngine,
    find_executable,
    input_count,
    input_number,
    ramps,
)
from analysis.dem.errors import DEMError, EngineNotFoundError
from analysis.dem.numerics import Numerics
from analysis.dem.output import read_history
from analysis.materials import thermal_radius_expression
from analysis.validation import ParameterError

#: Environment variable naming a ``liggghts`` executable to use instead of the one on PATH.
LIGGGHTS_ENV = "ALPHATILDE_LIGGGHTS"

#: Largest relative deviation of a reported mass from the reference sphere's mass.
MASS_RTOL = 1e-12


def check_masses(atoms: pd.DataFrame, masses: np.ndarray) -> float:
    """Largest relative deviation of the particle masses from ``masses`` (by id − 1).

    LIGGGHTS's ``set diameter`` keeps the density and scales the mass with R³; a run whose
    masses are not those of the reference spheres lost the input's mass reset.
    """
    m = atoms["mass"].to_numpy(dtype=float)
    ref = np.asarray(masses, dtype=float)[atoms["id"].to_numpy(dtype=int) - 1]
    deviation = np.abs(m / ref - 1.0)
    worst = int(np.argmax(deviation))
    if not deviation[worst] <= MASS_RTOL:
        raise DEMError(
            f"LIGGGHTS changed particle masses: particle {int(atoms['id'].iloc[worst])} has "
            f"m = {m[worst]!r} kg, the reference sphere {ref[worst]!r} kg (relative deviation "
            f"{deviation[worst]:.3e} > {MASS_RTOL:g}); `set diameter` rescales the mass with "
            "R^3 at fixed density unless the mass is reset after it"
        )
    return float(deviation[worst])


def _mpirun() -> str:
    """Open MPI's launcher, which Debian's LIGGGHTS is linked against."""
    for name in ("mpirun.openmpi", "orterun"):
        found = shutil.which(name)
        if found is not None:
            return found
    raise EngineNotFoundError(
        "Open MPI's `mpirun.openmpi` not found for an MPI run of LIGGGHTS; "
        "install it with: apt-get update && apt-get install -y openmpi-bin"
    )


class LiggghtsEngine(TemplateEngine):
    """LIGGGHTS 3.8 (``pair_style gran``, ``fix heat/gran/conduction``, ``fix wall/gran``)."""

    name = "liggghts"
    #: The only contact-conductance law ``fix heat/gran/conduction`` has.
    law = "liggghts"
    laws = ("liggghts",)
    label = "LIGGGHTS"
    #: srun's PMI plugin for the ranks of a SLURM job: Debian's build is linked against Open MPI (PMIx; slurm's mpi/pmix plugin needs Debian's libpmix-dev).
    srun_mpi = "pmix"
    dialect = "liggghts"
    files = CaseFiles("liggghts", atoms="particles.jsonl")
    install_hint = "install it with: apt-get update && apt-get install -y liggghts"
    options = ("-echo", "none")
    #: Quasi-static path: one wall-temperature increment per window (fix wall/gran takes a constant), after a hold at T_ref.
    ramp = "staircase"
    holds_at_t_ref = True
    #: ``Laws.friction`` > 0: the ``tangential history`` spring (k_t = 8 G* √(R* δ)) of every
    #: pair and wall contact with coefficientFriction μ. The staircase redefines the walls
    #: at every increment, which erases the wall contacts' tangential history: frictional
    #: cases that ramp are refused (``refuse``), the sudden path and isothermal states run.
    friction = True
    friction_paths = ("sudden",)

    def find_executable(self) -> Path:
        """``liggghts``: $ALPHATILDE_LIGGGHTS, else the one on PATH."""
        hint = f"LIGGGHTS 3.8 is needed, {self.install_hint}"
        return find_executable("liggghts", LIGGGHTS_ENV, hint)

    def launcher(self, np: int) -> tuple[list[str], dict[str, str]]:
        """Open MPI's ``mpirun`` for K > 1 (``srun`` as the tasks of a SLURM job); serial
        runs write unbuffered so an ERROR line survives the engine's MPI_Abort (under
        mpirun an unbuffered stdout deadlocks Open MPI's output forwarding)."""
        # Open MPI refuses to start as root unless told; one thread per rank
        env = dict(
            os.environ,
            OMP_NUM_THREADS="1",
            OMPI_ALLOW_RUN_AS_ROOT="1",
            OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
        )
        if np > 1:
            return mpi_launcher(self.srun_mpi, np, lambda: [str(_mpirun()), "-np", str(np)]), env
        env = serial_environment(env)
        unbuffered = shutil.which("stdbuf") is not None
        return (["stdbuf", "-o0", "-e0"] if unbuffered else []), env

    def refuse(self, case: DEMCase) -> None:
        """LIGGGHTS has one conductance law, ``liggghts``; walls are bodies of the particles'
        own type (``same``: a wall's modulus and conductivity come from a finite per-type
        property, so the ``rigid`` wall is not represented); each particle stores one wall
        conductance, so no particle may reach both walls (a lattice needs N ≥ 2); a frictional
        case may not ramp the walls (each increment redefines them and so erases the wall
        contacts' tangential history, docs/assumptions.md F5)."""
        if case.conductance != self.law:
            raise ParameterError(
                f"LIGGGHTS computes only the {self.law!r} conductance law (fix "
                f"heat/gran/conduction), not {case.conductance!r}"
            )
        if case.laws.wall != "same":
            raise ParameterError(
                f"LIGGGHTS walls are bodies of the particles' own type: wall {case.laws.wall!r} "
                "is not supported, use 'same'"
            )
        if case.laws.friction > 0.0 and ramps(case):
            raise ParameterError(
                f"friction {case.laws.friction!r} on the quasi-static path: LIGGGHTS redefines "
                "its walls at every wall-temperature increment, which erases the wall "
                "contacts' tangential history; use path 'sudden' or the lammps engine"
            )
        lattice = case.lattice_geometry
        if lattice is not None and lattice.n < 2:
            raise ParameterError(
                "LIGGGHTS needs n_particles >= 2: a particle touching both walls would have "
                "its two wall conductances stored in one per-particle slot"
            )
        largest = float(np.max(case.radius_at(case.t_max_radius)))
        if not 2.0 * largest < case.gap:
            raise ParameterError(
                "LIGGGHTS needs a wall gap wider than the largest sphere: a particle touching "
                "both walls would have its two wall conductances stored in one slot"
            )

    def template_values(self, case: DEMCase, numerics: Numerics) -> dict[str, object]:
        """Per-type material values, per-atom R_ref, masses and temperatures, the R(T) law."""
        mat = case.laws.material
        packing = case.packing
        n_types = packing.n_types
        atoms = [
            {
                "id": input_count(i + 1),
                "temperature": input_number(t),
                "rref": input_number(r),
                "mass": input_number(m),
            }
            for i, (t, r, m) in enumerate(
                zip(
                    numerics.initial_temperature_K,
                    packing.radii_ref,
                    numerics.masses_kg,
                    strict=True,
                )
            )
        ]
        return {
            "types": list(range(n_types)),
            "type_pairs": list(range(n_types * n_types)),
            "mid": input_number(0.5 * (packing.box_lo[0] + packing.box_hi[0])),
            "radius_law": thermal_radius_expression(
                "f_rref",
                input_number(mat.expansion),
                "f_Temp",
                input_number(case.t_ref),
                strain_table=case.laws.material.thermal_strain_table,
            ),
            "youngs_modulus": input_number(mat.youngs_modulus),
            "poisson_ratio": input_number(mat.poisson_ratio),
            "conductivity": input_number(mat.conductivity),
            "friction": input_number(case.laws.friction),
            "heat_capacity": input_number(numerics.heat_capacity_J_kgK),
            "atoms": atoms,
        }

    def explain(self, errors: list[str]) -> str:
        """LIGGGHTS reports a runaway as inf/Invalid values as well."""
        text = " ".join(errors)
        if "inf" in text.lower() or "Invalid" in text:
            text += " nan"
        return super().explain([text])

    def read_particles(self, workdir: Path, numerics: Mapping[str, Any]) -> pd.DataFrame:
        """The per-particle JSON lines, masses checked against the reference spheres'."""
        atoms = read_history(Path(workdir) / self.files.atoms)
        check_masses(atoms, np.asarray(numerics["masses_kg"]))
        return atoms.assign(force_hot_N=-atoms["force_hot_N"])


ENGINE = LiggghtsEngine()
