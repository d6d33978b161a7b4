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

from pathlib import Path

import pandas as pd

from analysis.dem import ENGINE_LAWS, DEMCase, simulate
from analysis.materials import STAINLESS_304, Material
from analysis.pma import Chain, solve_pma

#: The paper's validation cases (strain ε, T2 − T1 [K]).
VALIDATION_CASES: tuple[tuple[float, float], ...] = (
    (0.005, 40.0),
    (0.005, 1000.0),
    (0.05, 40.0),
    (0.05, 1000.0),
)

#: The conductance law each engine computes.

EXPLANATION = (
    "same Hertz mechanics in both engines; LIGGGHTS conducts through the square root of "
    "the sphere-intersection area (A ~ 2 pi gamma R*) where LAMMPS uses the Hertz radius "
    "a = sqrt(gamma R*), so Q_liggghts/Q_lammps ~ sqrt(2 pi); the PMA under each engine's "
    "law predicts each engine and the ratio between them (the *_unexplained columns)"
)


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
    """Run every case in both engines and solve the PMA under both laws; one row per case.

    Case directories go to ``workdir/<engine>_eps<ε>_dT<ΔT>``. Columns: the loads; per
    engine its force and heat per column and their relative deviation from the PMA under
    the engine's law (``<engine>_force_vs_pma`` = F/F_PMA − 1, likewise heat); the PMA
    values under both laws; the engine-to-engine ratios (``force_ratio`` =
    F_liggghts/F_lammps, ``heat_ratio`` likewise), the same ratios of the two PMA
    solutions, the part of each engine ratio the PMA does not explain
    (engine ratio / PMA ratio − 1) and a short explanation. With ``csv`` the table is
    also written there.
    """
    chain = Chain.uniform(n_particles, radius, material)
    rows = []
    for strain, delta_t in cases:
        t_hot = t_cold + delta_t
        row: dict[str, float | str] = {"strain": strain, "delta_T_K": delta_t}
        for engine, law in ENGINE_LAWS.items():
            case = DEMCase(
                engine=engine,
                n_particles=n_particles,
                radius=radius,
                material=material,
                strain=strain,
                t_cold=t_cold,
                t_hot=t_hot,
                conductance=law,
            )
            res = simulate(case, Path(workdir) / f"{engine}_eps{strain!r}_dT{delta_t!r}", np=np)
            ref = solve_pma(chain, strain, t_cold, t_hot, conductance_law=law)
            row[f"{engine}_force_N"] = res.force_N
            row[f"{engine}_heat_W"] = res.heat_W
            row[f"pma_{law}_force_N"] = ref.force_N
            row[f"pma_{law}_heat_W"] = ref.heat_W
            row[f"{engine}_force_vs_pma"] = res.force_N / ref.force_N - 1.0
            row[f"{engine}_heat_vs_pma"] = res.heat_W / ref.heat_W - 1.0
            row[f"{engine}_steps"] = res.steps
        lig, lmp = ENGINE_LAWS["liggghts"], ENGINE_LAWS["lammps"]
        for quantity, unit in (("force", "N"), ("heat", "W")):
            engines = float(row[f"liggghts_{quantity}_{unit}"]) / float(
                row[f"lammps_{quantity}_{unit}"]
            )
            pmas = float(row[f"pma_{lig}_{quantity}_{unit}"]) / float(
                row[f"pma_{lmp}_{quantity}_{unit}"]
            )
            row[f"{quantity}_ratio"] = engines
            row[f"pma_{quantity}_ratio"] = pmas
            row[f"{quantity}_ratio_unexplained"] = engines / pmas - 1.0
        row["explanation"] = EXPLANATION
        rows.append(row)
    table = pd.DataFrame(rows)
    if csv is not None:
        Path(csv).parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(csv, index=False, float_format="%.10g")
    return table
