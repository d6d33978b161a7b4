"""YADE engine: a ``DEMCase`` run with YADE 2023.02a (Debian's ``yade``), scripted in Python.

The script is rendered from ``lammps_inputs/yade/steady_state.py.j2`` (Jinja2, strict
undefined) with every case value baked in as a validated number, so ``yade -n -x in.yade.py``
in the case directory reproduces the run. The script runs the steady-state loop and the
convergence test (``analysis.dem.result.convergence_metrics``'s four quantities) itself and
writes JSON output. Mechanics is always YADE's own: ``Ip2_FrictMat_FrictMat_MindlinPhys``
(frictionless), ``Law2_ScGeom_MindlinPhys_Mindlin`` (F = kno δ^{3/2}), ``NewtonIntegrator``,
with the case's viscous drag added per step. Two thermal modes, chosen by the case's
conductance law (see docs/engine-yade.md):

* ``paper`` (any law H = 2 a k(k_m, k_n), the default ``batchelor-obrien``): flat ``Wall``
  bodies; a per-step ``PyRunner`` hook conducts heat with the law, updates temperatures
  (T += Δt Q/(m c), explicit), resets radii with the one R(T) law every
  ``expansion_every`` steps and refreshes every contact's Hertz stiffness
  kno = 4/3 E* √R* (YADE fixes kno when a contact forms, and its wall contact takes the
  wall as a sphere of the particle's radius, R* = R/2). Reaches the PMA.
* ``native`` (laws ``yade`` and ``yade-kern``): YADE's ``ThermalEngine`` conducts between
  spheres and expands them, R += α R ΔT every step; the walls are fixed-temperature
  spheres (ThermalEngine ignores Wall and Box contacts) of the law model's radius
  (``DEMCase.wall_radius``: 10⁶ R_ref for ``yade``, R_ref for ``yade-kern``), one per
  column of a simple-cubic bed on the column's axis (one on the box's axis for a
  packing), which do not touch each other; kno stays what it was when the contact
  formed. The run starts from the heating path's initial temperatures T_0 (the linear
  profile of a sudden heating) with R_0 = R_ref exp(α(T_0 − T_ref)), so every step's ΔT
  is small and the product Π(1 + α ΔT_i) is exp(α(T − T_0)) to O(α² Σ ΔT_i²); a uniform
  start at T_ref makes the first steps' ΔT hundreds of kelvin next to the hot wall and
  leaves that particle's R 3.5e-5 short of the exponential law. Its exact model is the
  case's reference (``analysis.dem.reference``): the PMA under the law and its model
  (``analysis.contact.LAW_MODELS``: exponential R(T), kno frozen at R_0, wall spheres).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.contact import CONDUCTANCE_LAWS, conductance, contact_radius, reduced_modulus
from analysis.dem.case import DEMCase
from analysis.dem.engines.base import (
    CaseFiles,
    TemplateEngine,
    find_executable,
    input_number,
)
from analysis.dem.errors import DEMError
from analysis.dem.numerics import Numerics
from analysis.dem.output import read_history, read_result
from analysis.validation import ParameterError

#: Environment variable naming a ``yade`` executable to use instead of the one on PATH.
YADE_ENV = "ALPHATILDE_YADE"
#: YADE's own conductance laws (``ThermalEngine``: default and ``useKernMethod``).
NATIVE_LAWS: tuple[str, ...] = ("yade", "yade-kern")
#: A packing's native walls are one sphere per side on the box's axis: it must be at
#: least this many times the box's largest lateral size to stand for a plane.
PACKING_WALL_SPHERE = 1e3
#: Largest relative difference between ThermalEngine's wall totals and the script's sum.
ENGINE_HEAT_RTOL = 1e-9


def paper_conductivity(law: str, k_m: float, k_n: float) -> float:
    """k such that H = 2 a k reproduces ``law`` (the paper mode's hook computes 2 a k)."""
    r, overlaps = 1.0, np.array([1e-4, 1e-2])
    k = conductance(law, k_m, k_n, r, r, overlaps) / (2.0 * contact_radius(overlaps, 0.5 * r))
    if not np.isclose(k[0], k[1], rtol=1e-12, atol=0.0):
        raise ParameterError(
            f"conductance law {law!r} is not H = 2 a k: YADE's paper mode cannot represent it"
        )
    return float(k[0])


def _paper_law(law: str) -> bool:
    try:
        paper_conductivity(law, 1.0, 1.0)
    except ParameterError:
        return False
    return True


def wall_axes(case: DEMCase) -> list[tuple[float, float]]:
    """(y, z) of the native mode's wall spheres: every column's axis of a simple-cubic bed
    whose wall spheres cannot reach a neighbouring column, else one on the box's axis.

    A wall sphere of radius R_w on one column's axis touches a sphere of the next column
    (a pitch p away, radius R ≤ R_max, overlap γ < R) only if p² < 2 γ (R_w + R), so
    p² ≥ 2 R_max (R_w + R_max) keeps every column on its own wall sphere.
    """
    lattice = case.lattice_geometry
    if lattice is not None:
        r_max = float(np.max(case.radius_at(case.t_max_radius, case.law_model.radius_law)))
        if lattice.pitch**2 >= 2.0 * r_max * (case.wall_radius + r_max):
            first = case.packing.positions[lattice.layers == 0]
            return [(float(y), float(z)) for y, z in first[:, 1:]]
    lo, hi = case.packing.box_lo, case.packing.box_hi
    return [(0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]))]


class YadeFiles(CaseFiles):
    """Case files whose script ends in ``.py``: ``yade`` loads a ``.yade`` file as a saved
    simulation, not as a script."""

    @property
    def input(self) -> str:
        """The script, ``in.yade.py``."""
        return f"in.{self.extension}.py"


class YadeEngine(TemplateEngine):
    """YADE 2023.02a (``Law2_ScGeom_MindlinPhys_Mindlin``; ``ThermalEngine`` or a hook)."""

    name = "yade"
    #: The paper mode's default: YADE's own thermal model is more than a conductance law
    #: (R(T), stiffness, walls), so its laws ``yade``/``yade-kern`` select the native mode.
    law = "batchelor-obrien"
    laws = (*(law for law in CONDUCTANCE_LAWS if _paper_law(law)), *NATIVE_LAWS)
    label = "YADE"
    #: Debian's YADE is built without MPI: one process (``mpi`` False), no srun plugin.
    srun_mpi = "none"
    mpi = False
    #: An optional third code: its native thermal model departs from the paper's
    #: (docs/engine-yade.md), so the default pipeline leaves it out.
    in_default_pipeline = False
    dialect = "yade"
    files = YadeFiles("yade", atoms="particles.jsonl")
    install_hint = "install it with: apt-get update && apt-get install -y yade"
    template = "steady_state.py.j2"

    def find_executable(self) -> Path:
        """``yade``: $ALPHATILDE_YADE, else the one on PATH."""
        return find_executable("yade", YADE_ENV, f"YADE is needed, {self.install_hint}")

    def command(self) -> list[str]:
        """``yade -n -x in.yade.py``: no GUI, exit when the script ends."""
        return [str(self.find_executable()), "-n", "-x", self.files.input]

    def launcher(self, np: int) -> tuple[list[str], dict[str, str]]:
        """No launcher; one OpenMP thread and unbuffered output (the ERROR line survives)."""
        env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONUNBUFFERED="1")
        return (["stdbuf", "-o0", "-e0"] if shutil.which("stdbuf") else []), env

    def refuse(self, case: DEMCase) -> None:
        """The law must be a paper-mode law (H = 2 a k) or one of YADE's; the native mode
        has walls of the particles' material (``same``), constant thermal expansion, the
        walls at T1, T2 from the first step (the ``sudden`` path), one wall sphere per
        column of a lattice with more than one (``wall_axes``) and, for a packing, a wall
        sphere large enough to stand for a plane; packings run without periodic images, so
        only locked lateral motion is exact."""
        if case.conductance not in self.laws:
            raise ParameterError(
                f"YADE represents the conductance laws {', '.join(self.laws)}, not "
                f"{case.conductance!r}"
            )
        if case.conductance in NATIVE_LAWS:
            if case.laws.wall != "same":
                raise ParameterError(
                    "YADE's native walls are fixed spheres of the particles' material: wall "
                    f"{case.laws.wall!r} is not supported there, use 'same'"
                )
            if case.laws.material.thermal_strain_table is not None:
                raise ParameterError(
                    "YADE's ThermalEngine expands with one constant alpha: a tabulated thermal "
                    "strain runs in the paper mode only"
                )
            if case.path != "sudden":
                raise ParameterError(
                    "YADE's native mode holds the walls at T1, T2 from the first step: path "
                    f"{case.path!r} is not supported there, use 'sudden'"
                )
            lattice = case.lattice_geometry
            if lattice is not None and lattice.n_columns > 1 and len(wall_axes(case)) == 1:
                raise ParameterError(
                    f"conductance {case.conductance!r}: YADE's wall spheres of "
                    f"{case.wall_radius:g} m reach every column, so the columns off their "
                    "axis see a curved wall the reference chain does not have; run one column"
                )
            lo, hi = case.packing.box_lo, case.packing.box_hi
            lateral = max(hi[1] - lo[1], hi[2] - lo[2])
            if case.bed.kind == "packing" and case.wall_radius < PACKING_WALL_SPHERE * lateral:
                raise ParameterError(
                    f"conductance {case.conductance!r}: YADE's walls are spheres of "
                    f"{case.wall_radius:g} m, one per column of a simple-cubic bed; a packing "
                    f"has one on the box's axis, which must be >= {PACKING_WALL_SPHERE:g} times "
                    f"the box's lateral size ({lateral:g} m); use a simple-cubic bed"
                )
        if case.bed.kind == "packing" and case.lateral != "locked":
            raise ParameterError(
                "YADE runs packings without periodic images (its Wall bodies are not "
                "periodic), which is exact only with lateral motion locked; use lateral "
                "'locked'"
            )

    def template_values(self, case: DEMCase, numerics: Numerics) -> dict[str, object]:
        """Material, contact laws of the paper mode, R(T), wall spheres, every atom."""
        mat = case.laws.material
        wall = case.walls[0]
        native = case.conductance in NATIVE_LAWS
        packing = case.packing
        e, nu = mat.youngs_modulus, mat.poisson_ratio
        temperatures = numerics.initial_temperature_K
        radii = case.radius_at(temperatures, case.law_model.radius_law)
        if native:
            k_pair = k_wall = mat.conductivity
        else:
            k_pair = paper_conductivity(case.conductance, mat.conductivity, mat.conductivity)
            k_wall = paper_conductivity(case.conductance, mat.conductivity, wall.conductivity)
        masses = numerics.masses_kg
        table = mat.thermal_strain_table
        atoms = [
            {
                "x": input_number(p[0]),
                "y": input_number(p[1]),
                "z": input_number(p[2]),
                "radius": input_number(r),
                "rref": input_number(rr),
                "temperature": input_number(t),
                "mass": input_number(m),
            }
            for p, r, rr, t, m in zip(
                packing.positions, radii, packing.radii_ref, temperatures, masses, strict=True
            )
        ]
        # the FrictMat density gives the mass of a sphere of the mean reference radius;
        # every particle's mass is set explicitly to the numerics' (reference) mass
        density = float(np.mean(masses) / (4.0 / 3.0 * np.pi * np.mean(radii) ** 3))
        return {
            "mode": "native" if native else "paper",
            "native": "True" if native else "False",
            "kern": "True" if case.conductance == "yade-kern" else "False",
            "blocked_dofs": "yzXYZ" if case.lateral == "locked" else "XYZ",
            "youngs_modulus": input_number(e),
            "poisson_ratio": input_number(nu),
            "density": input_number(density),
            "conductivity": input_number(mat.conductivity),
            "heat_capacity": input_number(numerics.heat_capacity_J_kgK),
            "e_pair": input_number(float(reduced_modulus(e, nu, e, nu))),
            "e_wall": input_number(
                float(reduced_modulus(e, nu, wall.youngs_modulus, wall.poisson_ratio))
            ),
            "k_pair": input_number(k_pair),
            "k_wall": input_number(k_wall),
            "alpha": input_number(mat.expansion),
            "strain_t": [] if table is None else [input_number(t) for t in table.temperatures_K],
            "strain_v": [] if table is None else [input_number(v) for v in table.values],
            "wall_radius": input_number(case.wall_radius if native else 0.0),
            "wall_axes": [{"y": input_number(y), "z": input_number(z)} for y, z in wall_axes(case)],
            "atoms": atoms,
        }

    def explain(self, errors: list[str]) -> str:
        """The script reports lost particles and NaNs as ERROR lines; Python errors too."""
        text = " ".join(errors)
        if "Lost atoms" in text or "Non-numeric" in text:
            return super().explain(errors)
        return "the YADE script stopped with an error (see screen.txt)"

    def read_particles(self, workdir: Path, numerics: Mapping[str, Any]) -> pd.DataFrame:
        """The per-particle JSON lines; in the native mode ThermalEngine's wall totals
        (``thermalBndFlux``) must equal the script's per-contact sums."""
        workdir = Path(workdir)
        info = read_result(workdir / self.files.result)
        for side in ("cold", "hot"):
            engine = info.get(f"engine_heat_{side}_W")
            if engine is not None:
                mine = float(info[f"heat_{side}_W"])
                if not abs(float(engine) - mine) <= ENGINE_HEAT_RTOL * abs(mine):
                    raise DEMError(
                        f"{workdir}: ThermalEngine's {side} wall heat {engine!r} W differs from "
                        f"the per-contact sum {mine!r} W"
                    )
        return read_history(workdir / self.files.atoms)


ENGINE = YadeEngine()
