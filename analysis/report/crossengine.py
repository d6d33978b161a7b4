"""Cross-engine comparison: every engine against the reference engine and the PMA under its law.

The engines share the Hertz mechanics (Eq 3 with the same reduced modulus and radius)
but not the contact conductance; each row's explanation names, engine by engine, the law
its case ran with (``analysis.contact.CONDUCTANCE_SUMMARIES``):

* LAMMPS ``heat radius``: H = 2 a k^{mn}, a = √(γ R^{mn}) the Hertz contact radius (Eq 9)
  — the ``batchelor-obrien`` law;
* LIGGGHTS ``fix heat/gran/conduction``: H = 2 k^{mn} √A, A the area of the circle in
  which the undeformed spheres intersect — the ``liggghts`` law, A ≈ 2π γ R^{mn}, so
  H ≈ √(2π) × LAMMPS's H (docs/engine-liggghts.md);
* YADE: the paper's laws through a per-step hook (ratio 1 to LAMMPS), or its native
  ``ThermalEngine`` (laws ``yade``/``yade-kern``, docs/engine-yade.md), whose laws come
  with their own R(T), stiffness and walls (``analysis.contact.LAW_MODELS``), which the
  case's reference solves.

Each engine is compared with the PMA solved under its own law; the engine-to-engine
ratios are then compared with the PMA-to-PMA ratios. If the ``*_unexplained`` columns are
at the level of the DEM convergence tolerance, the whole difference between the engines
is the conductance law (and, for YADE's native mode, its other laws).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from analysis.contact import CONDUCTANCE_SUMMARIES
from analysis.dem.api import check_case, simulate
from analysis.dem.case import DEMCase
from analysis.dem.engines import ENGINES, REGISTRY
from analysis.dem.reference import reference
from analysis.materials import STAINLESS_304, Material

#: The paper's validation cases (strain ε, T2 − T1 [K]).
VALIDATION_CASES: tuple[tuple[float, float], ...] = (
    (0.005, 40.0),
    (0.005, 1000.0),
    (0.05, 40.0),
    (0.05, 1000.0),
)


def explanation(laws: dict[str, str]) -> str:
    """The explanation of one row: engine name → the conductance law its case ran with."""
    parts = [f"{REGISTRY[e].label}: {CONDUCTANCE_SUMMARIES[law]}" for e, law in laws.items()]
    return (
        "same Hertz mechanics in every engine; " + "; ".join(parts) + "; the PMA under each "
        "engine's laws predicts each engine and the ratios between them (*_unexplained)"
    )


#: Columns that identify one physical case across engines.
CASE_KEYS: tuple[str, ...] = (
    "strain", "delta_T_K", "material", "n_particles", "columns", "radius_m", "t_cold_K",
    "t_ref_K", "wall",
)  # fmt: skip


def compare_engines(dem_cases: pd.DataFrame) -> pd.DataFrame:
    """One row per case run by the reference engine and at least one other.

    ``dem_cases`` is the pipeline's ``dem_cases.csv``: one row per converged DEM case with
    at least ``engine``, ``conductance``, ``force_N``, ``heat_W``, ``force_pma_N``,
    ``heat_pma_W`` (the PMA under the case's own law, solved when the case was parsed),
    ``steps`` and the ``CASE_KEYS`` columns. The reference engine is the first of
    ``REGISTRY``. Output columns: the loads; per engine E its force and heat per column and
    the relative deviation from the PMA under its law (``E_force_vs_pma`` = F/F_PMA − 1,
    likewise heat), the PMA values under each law (``pma_<law>_force_N``, …); per other
    engine E the ratio to the reference engine (``E_force_ratio``), the same ratio of the
    two PMA solutions (``E_pma_force_ratio``) and the part of the engine ratio the PMA
    does not explain (``E_force_ratio_unexplained`` = engine ratio / PMA ratio − 1),
    likewise heat (NaN without a thermal load); a short explanation.
    """
    reference = ENGINES[0]
    rows = []
    keys = [k for k in CASE_KEYS if k in dem_cases.columns]
    for values, group in dem_cases.groupby(keys, sort=True):
        by_engine = {row.engine: row for row in group.itertuples()}
        others = [e for e in ENGINES[1:] if e in by_engine]
        if reference not in by_engine or not others:
            continue
        case = dict(zip(keys, values, strict=True))
        heated = float(case["delta_T_K"]) != 0.0
        row: dict[str, float | str] = {"strain": case["strain"], "delta_T_K": case["delta_T_K"]}
        for engine in (reference, *others):
            res = by_engine[engine]
            law = str(res.conductance)
            row[f"{engine}_force_N"] = res.force_N
            row[f"{engine}_heat_W"] = res.heat_W
            row[f"pma_{law}_force_N"] = res.force_pma_N
            row[f"pma_{law}_heat_W"] = res.heat_pma_W
            row[f"{engine}_force_vs_pma"] = res.force_N / res.force_pma_N - 1.0
            row[f"{engine}_heat_vs_pma"] = res.heat_W / res.heat_pma_W - 1.0 if heated else math.nan
            row[f"{engine}_steps"] = res.steps
        ref = by_engine[reference]
        for engine in others:
            res = by_engine[engine]
            for quantity, pma in (("force", "force_pma"), ("heat", "heat_pma")):
                if quantity == "heat" and not heated:
                    continue  # without a thermal load there is no heat flow to compare
                unit = "N" if quantity == "force" else "W"
                engines = getattr(res, f"{quantity}_{unit}") / getattr(ref, f"{quantity}_{unit}")
                pmas = getattr(res, f"{pma}_{unit}") / getattr(ref, f"{pma}_{unit}")
                row[f"{engine}_{quantity}_ratio"] = engines
                row[f"{engine}_pma_{quantity}_ratio"] = pmas
                row[f"{engine}_{quantity}_ratio_unexplained"] = engines / pmas - 1.0
        row["explanation"] = explanation(
            {e: str(by_engine[e].conductance) for e in (reference, *others)}
        )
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
    conductance: Mapping[str, str] | None = None,
) -> pd.DataFrame:
    """Run every case in every engine and ``compare_engines`` them.

    Each engine runs its own default law, or the one ``conductance`` names for it (e.g.
    ``{"yade": "yade"}``: YADE's native thermal model). Case directories go to
    ``workdir/<engine>_eps<ε>_dT<ΔT>``. With ``csv`` the table is also written there.
    """
    laws = dict(conductance or {})
    runs = []
    for strain, delta_t in cases:
        for engine in ENGINES:
            case = check_case(
                DEMCase.lattice(
                    strain=strain,
                    t_cold=t_cold,
                    t_hot=t_cold + delta_t,
                    n_particles=n_particles,
                    radius=radius,
                    material=material,
                    conductance=laws.get(engine),
                ),
                engine,
            )
            res = simulate(
                case, engine, Path(workdir) / f"{engine}_eps{strain!r}_dT{delta_t!r}", np
            )
            ref = reference(case)
            runs.append(
                {
                    "engine": engine,
                    "conductance": case.conductance,
                    "force_N": res.force_N,
                    "heat_W": res.heat_W,
                    "force_pma_N": ref.force_N,
                    "heat_pma_W": ref.heat_W,
                    "steps": res.steps,
                    "strain": strain,
                    "delta_T_K": delta_t,
                    "material": material.name,
                    "n_particles": n_particles,
                    "columns": "1x1",
                    "radius_m": radius,
                    "t_cold_K": t_cold,
                    "t_ref_K": case.t_ref,
                    "wall": case.laws.wall,
                }
            )
    table = compare_engines(pd.DataFrame(runs))
    if csv is not None:
        Path(csv).parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(csv, index=False, float_format="%.10g")
    return table
