"""Cross-engine comparison: LAMMPS vs LIGGGHTS vs the PMA under each engine's own law.

The two engines share the Hertz mechanics (Eq 3 with the same reduced modulus and radius,
flat walls of the particle material) but not the contact conductance:

* LAMMPS ``heat radius``: H = 2 a k^{mn}, a = √(γ R^{mn}) the Hertz contact radius (Eq 9)
  — the ``batchelor-obrien`` law;
* LIGGGHTS ``fix heat/gran/conduction``: H = 2 k^{mn} √A, A the area of the circle in
  which the undeformed spheres intersect — the ``liggghts`` law, A ≈ 2π γ R^{mn}, so
  H ≈ √(2π) × LAMMPS's H (docs/engine-liggghts.md).

Each engine is compared with the PMA solved under its own law; the engine-to-engine
ratios are then compared with the PMA-to-PMA ratios. If the ``*_unexplained`` columns are
at the level of the DEM convergence tolerance, the whole difference between the engines
is the conductance law.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from analysis.dem.case import ENGINE_LAWS, DEMCase, simulate
from analysis.materials import STAINLESS_304, Material, get_material
from analysis.models.pma import Chain, solve_pma

#: The paper's validation cases (strain ε, T2 − T1 [K]).
VALIDATION_CASES: tuple[tuple[float, float], ...] = (
    (0.005, 40.0),
    (0.005, 1000.0),
    (0.05, 40.0),
    (0.05, 1000.0),
)

EXPLANATION = (
    "same Hertz mechanics in both engines; LIGGGHTS conducts through the square root of "
    "the sphere-intersection area (A ~ 2 pi gamma R*) where LAMMPS uses the Hertz radius "
    "a = sqrt(gamma R*), so Q_liggghts/Q_lammps ~ sqrt(2 pi); the PMA under each engine's "
    "law predicts each engine and the ratio between them (the *_unexplained columns)"
)


#: Columns that identify one physical case across engines.
CASE_KEYS: tuple[str, ...] = (
    "strain", "delta_T_K", "material", "n_particles", "columns", "radius_m", "t_cold_K",
    "t_ref_K", "wall",
)  # fmt: skip


def compare_engines(dem_cases: pd.DataFrame) -> pd.DataFrame:
    """One row per case run by both engines: each against the PMA under its own law.

    ``dem_cases`` has one row per converged DEM case with at least ``engine``,
    ``conductance``, ``force_N``, ``heat_W``, ``steps`` and the ``CASE_KEYS`` columns (the
    pipeline's ``dem_cases.csv``). Output columns: the loads; per engine its force and heat
    per column and the relative deviation from the PMA under the engine's law
    (``<engine>_force_vs_pma`` = F/F_PMA − 1, likewise heat); the PMA values under both
    laws; the engine-to-engine ratios (``force_ratio`` = F_liggghts/F_lammps, ``heat_ratio``
    likewise), the same ratios of the two PMA solutions, the part of each engine ratio the
    PMA does not explain (engine ratio / PMA ratio − 1) and a short explanation; heat columns
    are NaN without a thermal load. Cases run by one engine only are left out.
    """
    rows = []
    keys = [k for k in CASE_KEYS if k in dem_cases.columns]
    for values, group in dem_cases.groupby(keys, sort=True):
        by_engine = {row.engine: row for row in group.itertuples()}
        if set(by_engine) != set(ENGINE_LAWS):
            continue
        case = dict(zip(keys, values, strict=True))
        chain = Chain.uniform(
            int(case["n_particles"]), float(case["radius_m"]), get_material(case["material"])
        )
        t_cold = float(case["t_cold_K"])
        t_hot = t_cold + float(case["delta_T_K"])
        heated = t_hot != t_cold
        row: dict[str, float | str] = {"strain": case["strain"], "delta_T_K": case["delta_T_K"]}
        laws = {}
        for engine, res in by_engine.items():
            law = str(res.conductance)
            laws[engine] = law
            ref = solve_pma(
                chain,
                float(case["strain"]),
                t_cold,
                t_hot,
                t_ref=float(case["t_ref_K"]),
                wall=str(case["wall"]),
                conductance_law=law,
            )
            row[f"{engine}_force_N"] = res.force_N
            row[f"{engine}_heat_W"] = res.heat_W
            row[f"pma_{law}_force_N"] = ref.force_N
            row[f"pma_{law}_heat_W"] = ref.heat_W
            row[f"{engine}_force_vs_pma"] = res.force_N / ref.force_N - 1.0
            row[f"{engine}_heat_vs_pma"] = res.heat_W / ref.heat_W - 1.0 if heated else math.nan
            row[f"{engine}_steps"] = res.steps
        # without a thermal load there is no heat flow to compare
        for quantity, unit in (("force", "N"), ("heat", "W"))[: 2 if heated else 1]:
            lig, lmp = (float(row[f"{e}_{quantity}_{unit}"]) for e in ("liggghts", "lammps"))
            p_lig = float(row[f"pma_{laws['liggghts']}_{quantity}_{unit}"])
            p_lmp = float(row[f"pma_{laws['lammps']}_{quantity}_{unit}"])
            engines, pmas = lig / lmp, p_lig / p_lmp
            row[f"{quantity}_ratio"] = engines
            row[f"pma_{quantity}_ratio"] = pmas
            row[f"{quantity}_ratio_unexplained"] = engines / pmas - 1.0
        row["explanation"] = EXPLANATION
        rows.append(row)
    return pd.DataFrame(rows)


def cross_engine_table(
    workdir: Path,
    *,
    csv: Path | None = None,
    cases: tuple[tuple[float, float], ...] = VALIDATION_CASES,
    t_cold: float = 300.0,
    n_particles: int = 10,
    radius: float = 1e-3,
    material: Material = STAINLESS_304,
    np: int = 1,
) -> pd.DataFrame:
    """Run every case in both engines (each with its own law) and ``compare_engines`` them.

    Case directories go to ``workdir/<engine>_eps<ε>_dT<ΔT>``. With ``csv`` the table is
    also written there.
    """
    runs = []
    for strain, delta_t in cases:
        for engine in ENGINE_LAWS:
            case = DEMCase(
                engine=engine,
                n_particles=n_particles,
                radius=radius,
                material=material,
                strain=strain,
                t_cold=t_cold,
                t_hot=t_cold + delta_t,
            )
            res = simulate(case, Path(workdir) / f"{engine}_eps{strain!r}_dT{delta_t!r}", np=np)
            runs.append(
                {
                    "engine": engine,
                    "conductance": case.conductance,
                    "force_N": res.force_N,
                    "heat_W": res.heat_W,
                    "steps": res.steps,
                    "strain": strain,
                    "delta_T_K": delta_t,
                    "material": material.name,
                    "n_particles": n_particles,
                    "columns": "1x1",
                    "radius_m": radius,
                    "t_cold_K": t_cold,
                    "t_ref_K": case.t_ref,
                    "wall": case.wall,
                }
            )
    table = compare_engines(pd.DataFrame(runs))
    if csv is not None:
        Path(csv).parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(csv, index=False, float_format="%.10g")
    return table
