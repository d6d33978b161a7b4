"""Random consolidated packings beside the simple-cubic chain: states, records and the tidy table.

The pipeline's ``random`` section (docs/pipeline.md) generates, for each (n, seed), the
packing consolidated to each state's wall stress σ (``analysis.geometry.generate``, one
protocol and seed, so the same random start at every σ) and measures its effective
properties (``analysis.models.effective_properties.measure``) at every T of the section
from it. Its ``packing_statistics`` give the Z, φ and rattler fraction of the state and the
φ_s, Z of its α̃ construction. The simple-cubic chain of the column's N
spheres goes through the same ``measure`` (φ_s = π/6(1 − ε), Z = 6, A = 4R², lateral motion
locked) as the calibration: its α̃ equals Eq 22 to ≤ 1e-6.

A state the network solver cannot reach (the bed unjams or its gap search fails) is kept as
a row with every measured property NaN (the packing's own Z, φ and rattler fraction kept),
``contact_changes`` −1 and the error in ``error``; no number is made up for it. A state
whose heated constant-σ state is another contact network (``rearranged``: more than
``REARRANGED_FRACTION`` of its pair contacts opened or closed, ``constant_stress_changes``)
keeps its numbers but is left out of the seed means, the claims and the figure (its secant
β spans a rearrangement, not the bed's expansion).

Every row also says where its numbers hold: the validity block
(``analysis.models.validity.network_validity``) of the packing's isothermal state at σ,
solved once at T_ref — ``max_pressure_to_yield_ratio`` (largest Hertz p0/p_y),
``elastic``, ``max_contact_radius_ratio``, ``biot_number`` — and, for the random rows,
the affine effective-medium predictions (``analysis.models.affine_emt.affine_medium`` with
the bed's φ, Z at the mean stress p = tr σ/3 of that state) of the oedometric modulus and
k_eff beside the measured ones (``stiffness_emt_Pa``, ``conductivity_emt_W_per_mK``).

``dem_states`` measures a subset of the random states again, every steady state run in a
DEM engine (``analysis.dem.effective.EngineSolver``) along the DEM states' heating path
(``heating_step``), and puts the network solver's measurement of the same packing, state,
path and conductance law beside it:
each DEM row's ``network_deviation`` is its largest relative difference from that network
row over ``DEM_COMPARED``, and a DEM row beyond the tolerance stops the job
(``DEMMismatchError``, its message and the state directory's ``fork.json`` saying which
engine state is not the network solver's from the same start, and whether it is another
steady state of the network model: ``analysis.dem.effective.path_fork``).
The seed means, claims and figure means are the network rows'
(``method`` network); the DEM rows are shown beside them.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.dem.case import Laws, RunControl
from analysis.dem.effective import EngineSolver, PathFork, Recorded, path_fork, state_deviation
from analysis.geometry.generate import (
    JAMMING_METHODS,
    GeneratedPacking,
    PackingSpec,
    PackingStats,
    packing_statistics,
)
from analysis.geometry.io import read_data
from analysis.geometry.lattice import lone_column
from analysis.geometry.packing import Packing
from analysis.materials import Material
from analysis.models.affine_emt import affine_medium
from analysis.models.alpha_tilde import alpha_tilde_eq22
from analysis.models.effective_properties import (
    HEATING_STEP,
    STRESS_HOLDS,
    TANGENT_STATES,
    measure,
    network_solver,
)
from analysis.models.network import NetworkResult, solve_network
from analysis.models.sticking import tangent_pair
from analysis.models.validity import network_validity
from analysis.validation import ParameterError, choice

#: The sticking limit of the packing at T_ref (``analysis.models.sticking``, F5): with a
#: Mindlin spring at every contact over without, the tangent β under a pushed wall,
#: (∂σ/∂T)_L and the pushed-wall stiffness (random rows; the same at every T of a σ).
STICKING_COLUMNS = (
    "sticking_beta_ratio",
    "sticking_thermal_stress_ratio",
    "sticking_stiffness_ratio",
)
#: The table's columns, in order.
COLUMNS = (
    "packing",
    "seed",
    "n",
    "material",
    "polydispersity",
    "size_ratio",
    "stress_Pa",
    "temperature_K",
    "t_ref_K",
    "heating_step_K",
    "stress_hold",
    "box_expansion_per_K",
    "expansion_per_K",
    "beta_per_K",
    "alpha_tilde_per_K",
    "alpha_tilde_eq22_per_K",
    "contact_strain_ratio",
    "thermal_stress_coefficient_Pa_per_K",
    "stiffness_Pa",
    "conductivity_W_per_mK",
    "tangent_temperature_K",
    "coordination",
    "packing_fraction",
    "rattler_fraction",
    "contact_changes",
    "constant_stress_changes",
    "rearranged",
    "pair_contacts",
    "path_snaps",
    "path_collapses",
    "path_splits",
    "lateral_stress_ratio_ref",
    "lateral_stress_ratio",
    "max_pressure_to_yield_ratio",
    "elastic",
    "max_contact_radius_ratio",
    "biot_number",
    "stiffness_emt_Pa",
    "conductivity_emt_W_per_mK",
    *STICKING_COLUMNS,
    "method",
    "conductance_law",
    "network_deviation",
    "state_deviation",
    "path_fork",
    "error",
)
#: A state is ``rearranged`` when its two constant-σ states (T_ref and T) differ in more than
#: this fraction of the reference state's closed pair contacts (docs/assumptions.md RB7).
REARRANGED_FRACTION = 0.1
#: Columns averaged over the seeds beside the properties (``random_summary``).
SUMMARY_EXTRA = (
    "stiffness_emt_Pa",
    "conductivity_emt_W_per_mK",
    "max_pressure_to_yield_ratio",
    *STICKING_COLUMNS,
)
#: The validity block's entries copied into every row (``network_validity``).
VALIDITY_COLUMNS = (
    "max_pressure_to_yield_ratio",
    "elastic",
    "max_contact_radius_ratio",
    "biot_number",
)
#: The measured columns a DEM row is compared on with the network row of its state.
DEM_COMPARED = (
    "beta_per_K",
    "alpha_tilde_per_K",
    "contact_strain_ratio",
    "thermal_stress_coefficient_Pa_per_K",
    "stiffness_Pa",
    "conductivity_W_per_mK",
)
#: Columns that hold a measured number (NaN in a row with an ``error``).
PROPERTY_COLUMNS = (*DEM_COMPARED, "coordination", "packing_fraction", "rattler_fraction")
#: Where the network solver's rows come from (a DEM row's ``method`` is its engine).
METHOD = "network"
#: The network solver's conductance law in the network rows (``solve_network``'s default).
NETWORK_CONDUCTANCE = "batchelor-obrien"
#: Job sizing of the random-packing rules on a cluster (``job_resources``), from the times
#: measured on the 2-core development machine (σ = 1 MPa, ΔT = 40 K, docs/random-packings.md):
#: generation per σ 1.1 s at n = 30, 2.6 s at 100, 44 s at 10³ (∝ n^1.2 above 100); network
#: measurement per state 0.8 s at 30, ≈ 10 s at 100, 470 s at 10³ (∝ n^1.7); DEM measurement
#: per state 8.9–10.2 s and 12.3–14.0 s in the two engines at n = 30 (the slower one taken for
#: every engine, ``DEM_STATE_SECONDS``; the drag of docs/assumptions.md D8), ∝ n^1.3
#: (``DEM_POWER``: three of a state's engine runs took 2.7–4.8 s and 5.1–5.3 s at n = 30,
#: 114 s and 141 s at n = 500, ×24–43 for 16.7× the spheres; ``bench_dem_states.py``). A state
#: heated by ΔT costs 1 + ΔT/heating_step times a 40 K one (its heating steps; measured 4–20×
#: at n = 30, ΔT = 500–1000 K). The limit is ``RESOURCE_MARGIN`` × the estimate + 10 min.
JOB_SECONDS = {"packing": (2.6, 1.2), "properties": (10.0, 1.7)}
DEM_STATE_SECONDS = 14.0
DEM_POWER = 1.3
RESOURCE_MARGIN = 3.0
#: What ``tangents="state"`` adds to a heated state in ``job_resources``'s step units (a
#: 40 K state is 1 + 40/heating_step, 1.8 at 50 K): its three tangent solves at T, measured
#: +2–69 % of a 40 K state's time in the network solver (n = 30, 100, ``bench_tangents.py``,
#: beside 2–3 other processes) and 3 engine runs beside a 40 K state's 7 in a DEM (+43 %).
TANGENT_STATE_COST = 0.8


def job_resources(
    kind: str,
    n: int,
    stresses: int,
    heatings: Sequence[float],
    heating_step: float,
    tangents: str = TANGENT_STATES[0],
) -> dict[str, int]:
    """``mem_mb`` and ``runtime`` [min] of one random-packing job: ``kind`` ``packing``
    (generating ``stresses`` packings), ``properties`` (the network measurement of
    ``stresses`` × ``heatings`` states) or an engine name (its DEM measurement of them), for
    a packing of ``n`` spheres; ``heatings`` are the ΔT [K] of the states, ``tangents``
    ``measure``'s (``TANGENT_STATE_COST`` more per heated state under ``state``)."""
    steps = sum(1.0 + dt / heating_step for dt in heatings)
    if tangents == "state":
        steps += TANGENT_STATE_COST * sum(1 for dt in heatings if dt != 0.0)
    if kind in JOB_SECONDS:
        base, power = JOB_SECONDS[kind]
        per = base * max(n / 100.0, 0.3) ** power
        seconds = per * stresses * (1.0 if kind == "packing" else steps)
        mem = 1000 + n // 100
    else:
        per = DEM_STATE_SECONDS * (n / 30.0) ** DEM_POWER
        seconds = per * stresses * steps
        mem = 1500 + n // 20
    return {"mem_mb": int(mem), "runtime": math.ceil(RESOURCE_MARGIN * seconds / 60.0) + 10}


#: Default largest relative difference of a DEM row from its network row (``dem_states``).
DEM_RTOL = 1e-4


class DEMMismatchError(ValueError):
    """A DEM row misses the network row of its packing, state and laws beyond tolerance."""


#: The state directory's record of where a mismatched DEM measurement left the network
#: solver's (``analysis.dem.effective.PathFork``), written before ``DEMMismatchError``, and
#: the relative difference in wall force (and heat) that counts as another state (one
#: steady state in both agrees to ≤ 1.9·10⁻⁶ in wall force at n = 500,
#: docs/random-packings.md): the fork's test and the gate of ``compare`` ``states``.
FORK_FILE, STATE_RTOL = "fork.json", 1e-5
#: What a DEM row must meet (``random.dem.compare``, docs/assumptions.md RB14):
#: ``measurement``, its properties those of the network solver's measurement within
#: ``rtol``; ``states``, every engine steady state a steady state of the network model
#: within ``STATE_RTOL`` (re-solved from the engine's positions), the properties' difference
#: reported (``network_deviation``, with the fork in ``path_fork``).
DEM_COMPARISONS = ("measurement", "states")


def _write_fork(path: Path, fork: PathFork) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(dataclasses.asdict(fork), indent=1) + "\n")


#: Failures of a state that are recorded as such (the solver's own refusals and non-convergence).
STATE_ERRORS = (RuntimeError, ParameterError, np.linalg.LinAlgError)


def contact_modulus(material: Material) -> float:
    """C_n = 2E/(1 − ν²) [Pa] (Eq 12)."""
    return 2.0 * material.youngs_modulus / (1.0 - material.poisson_ratio**2)


def chain_strain(stress: float, material: Material) -> float:
    """ε of the simple-cubic chain carrying σ: σ = C_n ε^{3/2}/6 (Eqs 3, 17), ε = (6σ/C_n)^{2/3}."""
    return float((6.0 * stress / contact_modulus(material)) ** (2.0 / 3.0))


def chain_packing_fraction(stress: float, material: Material) -> float:
    """φ_s = π/6 (1 − ε) of the chain at σ (the printed reading of Eq 14)."""
    return float(np.pi / 6.0 * (1.0 - chain_strain(stress, material)))


def eq22(stress: float, temperature: float, t_ref: float, material: Material) -> float:
    """The paper's α̃ (Eq 22) of the simple-cubic bed at (σ, T): φ_s = π/6(1 − ε), Z = 6."""
    return float(
        alpha_tilde_eq22(
            stress,
            temperature,
            t_ref,
            material.expansion,
            contact_modulus(material),
            chain_packing_fraction(stress, material),
            6.0,
        )
    )


def packing_spec(
    n: int, seed: int, stress: float, section: Mapping[str, Any], radius: float, material: Material
) -> PackingSpec:
    """The ``PackingSpec`` of the packing (n, seed) of the config's ``random`` section
    consolidated to the wall stress σ = ``stress`` (``jamming`` the generator's default
    where the section has none)."""
    ratio = section.get("size_ratio")
    return PackingSpec(
        n=int(n),
        seed=int(seed),
        radius=float(radius),
        polydispersity=float(section["polydispersity"]),
        size_ratio=None if ratio is None else float(ratio),
        stress=float(stress),
        material=material,
        jamming=str(section.get("jamming", JAMMING_METHODS[0])),
    )


def read_beds(
    paths: Sequence[str | Path],
    stresses: Sequence[float],
    n: int,
    seed: int,
    section: Mapping[str, Any],
    radius: float,
    material: Material,
) -> dict[float, tuple[Packing, PackingSpec]]:
    """The packings (n, seed) read back from their data files, one per σ of ``stresses``
    (in order), each with its ``packing_spec``: the ``beds`` of ``random_states``,
    ``dem_states`` and ``friction.friction_states``."""
    return {
        float(stress): (
            read_data(path).packing,
            packing_spec(n, seed, stress, section, radius, material),
        )
        for stress, path in zip(stresses, paths, strict=True)
    }


def packing_record(generated: GeneratedPacking) -> dict[str, Any]:
    """The JSON record of a generated packing (``GeneratedPacking.to_dict``)."""
    return generated.to_dict()


#: The columns of the packings table (``packing_table``) before its P(f/⟨f⟩) bins: the
#: generated packing's request and ``PackingStats``, renamed with their units.
PACKING_COLUMNS = {
    "n": "n",
    "seed": "seed",
    "target_stress_Pa": "stress_Pa",
    "strain": "strain",
    "jamming": "jamming",
    "polydispersity": "polydispersity",
    "size_ratio": "size_ratio",
    "material": "material",
    "packing_fraction": "packing_fraction",
    "coordination": "coordination",
    "coordination_all": "coordination_all",
    "rattler_fraction": "rattler_fraction",
    "n_contacts": "n_contacts",
    "force_mean": "force_mean_N",
    "force_std": "force_std_N",
    "overlap_mean": "overlap_mean",
    "wall_stress": "wall_stress_Pa",
    "lateral_stress": "lateral_stress_Pa",
    "gap": "gap_m",
    "jamming_gap_m": "jamming_gap_m",
    "width": "width_m",
    "force_residual": "force_residual",
}


def force_bin_columns(edges: Sequence[float]) -> list[str]:
    """``pdf_f<lo>_<hi>``: the column of P(f/⟨f⟩) on each bin [lo, hi) of ``edges`` (the
    last bin holds everything ≥ its lower edge)."""
    return [f"pdf_f{lo:g}_{hi:g}" for lo, hi in pairwise(edges)]


def packing_table(records: Iterable[Mapping[str, Mapping[str, Any]]]) -> pd.DataFrame:
    """One row per generated packing (a record is one (n, seed)'s ``packings.json``, its
    ``packing_record`` per state σ): ``packing`` random, ``PACKING_COLUMNS`` and the
    contact-force distribution P(f/⟨f⟩) over the load-bearing pair contacts, one column per
    bin (``force_bin_columns``); sorted by n, seed, σ. Raises ``ValueError`` when the
    records' bins differ (their columns would not line up)."""
    rows, edges = [], None
    for record in records:
        for stats in record.values():
            bins = tuple(float(e) for e in stats["force_bins"])
            if edges is None:
                edges = bins
            elif bins != edges:
                raise ValueError(f"force bins differ between packings: {edges} and {bins}")
            row = {"packing": "random", **{new: stats[old] for old, new in PACKING_COLUMNS.items()}}
            row.update(zip(force_bin_columns(bins), stats["force_pdf"], strict=True))
            rows.append(row)
    columns = ["packing", *PACKING_COLUMNS.values(), *force_bin_columns(edges or ())]
    table = pd.DataFrame(rows, columns=columns)
    return table.sort_values(["n", "seed", "stress_Pa"], kind="stable").reset_index(drop=True)


def _row(
    kind: str,
    seed: int | None,
    n: int,
    stress: float,
    temperature: float,
    t_ref: float,
    material: Material,
    spec: PackingSpec | None,
    heating_step: float,
    hold: str = STRESS_HOLDS[0],
) -> dict[str, Any]:
    """The unmeasured row of a state (σ, T) on the heating path of steps ≤ ``heating_step``
    K, σ held by ``hold``: its identity, Eq 22's α̃ and every measured column NaN (or -1,
    None)."""
    return {
        "packing": kind,
        "seed": seed,
        "n": n,
        "material": material.name,
        "polydispersity": None if spec is None else spec.polydispersity,
        "size_ratio": None if spec is None else spec.size_ratio,
        "stress_Pa": stress,
        "temperature_K": temperature,
        "t_ref_K": t_ref,
        "heating_step_K": heating_step,
        "stress_hold": hold,
        "box_expansion_per_K": float("nan"),
        "expansion_per_K": material.expansion,
        "alpha_tilde_eq22_per_K": eq22(stress, temperature, t_ref, material),
        "method": METHOD,
        "conductance_law": NETWORK_CONDUCTANCE,
        "network_deviation": float("nan"),
        "state_deviation": float("nan"),
        "path_fork": "",
        "error": "",
        **dict.fromkeys(PROPERTY_COLUMNS, float("nan")),
        "tangent_temperature_K": float("nan"),
        "contact_changes": -1,
        "constant_stress_changes": -1,
        "rearranged": None,
        "pair_contacts": -1,
        "path_snaps": -1,
        "path_collapses": -1,
        "path_splits": -1,
        "lateral_stress_ratio_ref": float("nan"),
        "lateral_stress_ratio": float("nan"),
        **dict.fromkeys(VALIDITY_COLUMNS, float("nan")),
        "elastic": None,
        "stiffness_emt_Pa": float("nan"),
        "conductivity_emt_W_per_mK": float("nan"),
    }


def state_checks(
    packing: Packing,
    material: Material,
    t_ref: float,
    *,
    lateral: str = "free",
    stats: PackingStats | None = None,
) -> dict[str, Any]:
    """The validity columns of ``packing``'s isothermal state at T_ref (one network solve)
    and, given its ``stats`` (``packing_statistics``), the affine EMT oedometric modulus and
    k_eff at its mean stress p = tr σ/3 and its own φ, Z, and the sticking limit's ratios
    (``sticking_ratios``). Empty when the solve fails (the row's measured columns then say
    why)."""
    try:
        state = solve_network(packing, material, t_ref, t_ref, lateral=lateral)
    except STATE_ERRORS:
        return {}
    block = network_validity(state, packing, material)
    out: dict[str, Any] = {c: block[c] for c in VALIDITY_COLUMNS}
    if stats is not None:
        p = float(np.trace(state.stress_Pa)) / 3.0
        medium = affine_medium(
            p, material, stats.packing_fraction, stats.coordination, float(packing.radii_ref.mean())
        )
        out["stiffness_emt_Pa"] = medium.oedometric_modulus
        out["conductivity_emt_W_per_mK"] = medium.conductivity
        out |= sticking_ratios(packing, state, material)
    return out


def sticking_ratios(packing: Packing, state: NetworkResult, material: Material) -> dict[str, float]:
    """``STICKING_COLUMNS`` of a network state: the sticking limit over the frictionless
    tangent (NaN where the frictionless state has no tangent: a negative stiffness mode)."""
    smooth, rough = tangent_pair(packing, state, material)
    if smooth is None:
        return dict.fromkeys(STICKING_COLUMNS, float("nan"))
    return {
        "sticking_beta_ratio": rough.tangent_beta_per_K / smooth.tangent_beta_per_K,
        "sticking_thermal_stress_ratio": (
            rough.thermal_stress_coefficient_Pa_per_K / smooth.thermal_stress_coefficient_Pa_per_K
        ),
        "sticking_stiffness_ratio": rough.stiffness_Pa / smooth.stiffness_Pa,
    }


def _measured(row: dict[str, Any], props: Any) -> dict[str, Any]:
    return {
        **row,
        "beta_per_K": props.beta,
        "alpha_tilde_per_K": props.alpha_tilde,
        "contact_strain_ratio": props.contact_strain_ratio,
        "thermal_stress_coefficient_Pa_per_K": props.thermal_stress_coefficient,
        "stiffness_Pa": props.stiffness,
        "conductivity_W_per_mK": props.conductivity,
        "tangent_temperature_K": props.tangent_temperature,
        "contact_changes": props.contact_changes,
        "constant_stress_changes": props.constant_stress_changes,
        "rearranged": props.constant_stress_changes > REARRANGED_FRACTION * props.pair_contacts,
        "pair_contacts": props.pair_contacts,
        "path_snaps": props.snaps,
        "path_collapses": props.collapses,
        "path_splits": props.splits,
        "lateral_stress_ratio_ref": props.lateral_stress_ratio_ref,
        "lateral_stress_ratio": props.lateral_stress_ratio,
    }


def _failed(row: dict[str, Any], exc: Exception) -> dict[str, Any]:
    return {**row, "error": f"{type(exc).__name__}: {exc}".replace("\n", " ")}


def _measured_row(
    row: dict[str, Any], packing: Packing, material: Material, **options: Any
) -> dict[str, Any]:
    """``row`` with ``measure(packing, material, σ, T, T_ref, **options)``'s numbers, or
    with the error of a state the solver cannot reach."""
    try:
        props = measure(
            packing, material, row["stress_Pa"], row["temperature_K"], row["t_ref_K"], **options
        )
    except STATE_ERRORS as exc:
        return _failed(row, exc)
    return _measured(row, props)


def random_states(
    beds: Mapping[float, tuple[Packing, PackingSpec]],
    temperatures: Sequence[float],
    t_ref: float,
    heating_step: float = HEATING_STEP,
    contact_mean: str = "force",
    tangents: str = TANGENT_STATES[0],
    box_expansion: float = 0.0,
    hold: str = STRESS_HOLDS[0],
) -> list[dict[str, Any]]:
    """One row per state (σ, T) of a random packing: ``beds`` maps each σ to the packing
    generated at σ (isothermal at T_ref) and its spec; every T is measured from it, on the
    constant-σ heating path of steps ≤ ``heating_step`` K with σ held by ``hold`` and the
    lateral box expanding by ``box_expansion`` [1/K], ε_c of α̃ by ``contact_mean``, the
    tangents at the state ``tangents`` names (``measure``)."""
    rows = []
    for stress, (packing, spec) in beds.items():
        stats = packing_statistics(packing, spec.material)
        checks = state_checks(packing, spec.material, t_ref, stats=stats)
        for t in temperatures:
            row = _random_row(
                stress, t, t_ref, heating_step, box_expansion, spec, stats, checks, hold
            )
            rows.append(
                _measured_row(
                    row,
                    packing,
                    spec.material,
                    heating_step=heating_step,
                    contact_mean=contact_mean,
                    tangents=tangents,
                    box_expansion=box_expansion,
                    hold=hold,
                    **_fabric(stats),
                )
            )
    return rows


def _random_row(
    stress: float,
    temperature: float,
    t_ref: float,
    heating_step: float,
    box_expansion: float,
    spec: PackingSpec,
    stats: PackingStats,
    checks: Mapping[str, Any],
    hold: str = STRESS_HOLDS[0],
) -> dict[str, Any]:
    """The unmeasured row of a random packing's state, on the heating path of steps
    ≤ ``heating_step`` K, σ held by ``hold``, in a lateral box growing by ``box_expansion``
    [1/K], with its statistics and checks."""
    row = _row(
        "random",
        spec.seed,
        spec.n,
        stress,
        temperature,
        t_ref,
        spec.material,
        spec,
        heating_step,
        hold,
    )
    return {
        **row,
        "box_expansion_per_K": box_expansion,
        "coordination": stats.coordination,
        "packing_fraction": stats.packing_fraction,
        "rattler_fraction": stats.rattler_fraction,
        **checks,
    }


def _fabric(stats: PackingStats) -> dict[str, float]:
    """The φ_s, Z of a random packing's α̃ construction (``measure``'s keywords)."""
    return {"packing_fraction": stats.packing_fraction, "coordination": stats.coordination}


def largest_deviation(dem: Mapping[str, Any], network: Mapping[str, Any]) -> tuple[str, float]:
    """The column of ``DEM_COMPARED`` with the largest |x_DEM/x_network − 1|, and that
    difference (inf for the first column that is not finite)."""
    values = {c: abs(float(dem[c]) / float(network[c]) - 1.0) for c in DEM_COMPARED}
    for column, value in values.items():
        if not np.isfinite(value):
            return column, float("inf")
    column = max(values, key=values.__getitem__)
    return column, values[column]


def _mismatch(
    where: str,
    measured: Mapping[str, Any],
    reference: Mapping[str, Any],
    worst: str,
    rtol: float,
    fork: PathFork | None,
) -> str:
    """The ``DEMMismatchError`` message of a DEM row beyond ``rtol`` (without its closing
    cases clause): the column, the halved heating steps where the paths differ, the fork."""
    engine = measured["method"]
    paths = ""
    if measured["path_splits"] != reference["path_splits"]:
        paths = (
            f"; the paths differ: the network solver halved {reference['path_splits']} "
            f"heating steps, {engine} {measured['path_splits']}"
        )
    if fork is None:
        paths += (
            f"; every {engine} state is the network solver's from its start within {STATE_RTOL:g}"
        )
    else:
        paths += f"; {fork.describe()} ({FORK_FILE})"
    return (
        f"{where}: largest relative difference {measured['network_deviation']:.3g} from the "
        f"network solver > {rtol:g}, in {worst} ({float(measured[worst]):.7g} against "
        f"{float(reference[worst]):.7g}{paths}"
    )


def dem_states(
    beds: Mapping[float, tuple[Packing, PackingSpec]],
    temperatures: Sequence[float],
    t_ref: float,
    *,
    engine: str,
    root: Path,
    conductance: str,
    control: RunControl,
    rtol: float,
    stress_rtol: float,
    heating_step: float = HEATING_STEP,
    contact_mean: str = "force",
    tangents: str = TANGENT_STATES[0],
    box_expansion: float = 0.0,
    compare: str = DEM_COMPARISONS[0],
) -> tuple[list[dict[str, Any]], dict[str, list[dict[str, Any]]]]:
    """The rows of ``random_states`` measured in ``engine`` (``method`` the engine's name),
    each beside the network solver's measurement with the same ``conductance`` law.

    Every state's DEM cases go under ``root``/``sigma<σ>_T<T>`` (``EngineSolver``, ``laws``
    the material's with walls ``same``, ``control`` the run control; the wall stress matched
    to ``stress_rtol``). A state the network solver cannot reach gets a row with that error
    and no DEM run. ``compare`` (``DEM_COMPARISONS``): ``measurement`` raises
    ``DEMMismatchError`` when a DEM row's ``network_deviation`` exceeds ``rtol``;
    ``states`` when one of its steady states is further than ``STATE_RTOL`` from the network
    model's from the same positions (``state_deviation``), and keeps a row beyond ``rtol``
    with its fork (``path_fork``). A fork is written to the state directory's ``fork.json``
    either way; engine failures propagate. Returns the rows and, per state directory, the
    records of its DEM cases (``EngineSolver.records``).
    """
    choice("compare", compare, DEM_COMPARISONS)
    rows, cases = [], {}
    for stress, (packing, spec) in beds.items():
        stats = packing_statistics(packing, spec.material)
        checks = state_checks(packing, spec.material, t_ref, stats=stats)
        laws = Laws(spec.material, "same", conductance)
        net = network_solver(spec.material, conductance_law=conductance)
        path = {
            "heating_step": heating_step,
            "contact_mean": contact_mean,
            "tangents": tangents,
            "box_expansion": box_expansion,
            **_fabric(stats),
        }
        for t in temperatures:
            row = {
                **_random_row(stress, t, t_ref, heating_step, box_expansion, spec, stats, checks),
                "method": engine,
                "conductance_law": conductance,
            }
            reference = _measured_row(row, packing, spec.material, solver=net, **path)
            if reference["error"]:
                rows.append({**row, "error": f"network reference: {reference['error']}"})
                continue
            name = f"sigma{stress:g}_T{t:g}"
            (Path(root) / name / FORK_FILE).unlink(missing_ok=True)  # an earlier run's
            solver = EngineSolver(engine, Path(root) / name, laws, control)
            engine_calls = Recorded(solver)
            props = measure(
                packing,
                spec.material,
                stress,
                t,
                t_ref,
                solver=engine_calls,
                stress_rtol=stress_rtol,
                **path,
            )
            measured = _measured(row, props)
            worst, measured["network_deviation"] = largest_deviation(measured, reference)
            cases[name] = solver.records
            where = (
                f"{engine} on the random packing n = {spec.n}, seed {spec.seed} at "
                f"sigma = {stress:g} Pa, T = {t:g} K"
            )
            if compare == "states":
                off, at = state_deviation(engine_calls, net)
                measured["state_deviation"] = off
                if not off <= STATE_RTOL:
                    raise DEMMismatchError(
                        f"{where}: its steady state state{at:03d} is {off:.3g} (relative wall "
                        f"force or heat) from the network model's steady state from the same "
                        f"positions > {STATE_RTOL:g} (cases in {Path(root) / name})"
                    )
            if not measured["network_deviation"] <= rtol:
                fork = path_fork(engine_calls, net, STATE_RTOL)
                if fork is not None:
                    _write_fork(Path(root) / name / FORK_FILE, fork)
                if compare == "states":  # every state exact: the paths part, reported
                    measured["path_fork"] = (
                        f"none beyond {STATE_RTOL:g}" if fork is None else fork.summary()
                    )
                else:
                    raise DEMMismatchError(
                        _mismatch(where, measured, reference, worst, rtol, fork)
                        + f"; cases in {Path(root) / name})"
                    )
            rows.append(measured)
    return rows, cases


def chain_states(
    n: int,
    radius: float,
    material: Material,
    stresses: Sequence[float],
    temperatures: Sequence[float],
    t_ref: float,
    heating_step: float = HEATING_STEP,
    contact_mean: str = "force",
    tangents: str = TANGENT_STATES[0],
    hold: str = STRESS_HOLDS[0],
) -> list[dict[str, Any]]:
    """One row per state of the simple-cubic chain of n spheres, through ``measure`` (the
    constant-σ heating path of steps ≤ ``heating_step`` K, σ held by ``hold``, ε_c by
    ``contact_mean``: on the chain both means are equal; the tangents at the state
    ``tangents`` names)."""
    rows = []
    for stress in stresses:
        eps = chain_strain(stress, material)
        phi = chain_packing_fraction(stress, material)
        bed = lone_column(n, radius, eps)
        checks = state_checks(bed, material, t_ref, lateral="locked")
        for t in temperatures:
            row = {
                **_row("sc", None, n, stress, t, t_ref, material, None, heating_step, hold),
                "coordination": 6.0,
                "packing_fraction": phi,
                "rattler_fraction": 0.0,
                **checks,
            }
            rows.append(
                _measured_row(
                    row,
                    bed,
                    material,
                    packing_fraction=phi,
                    coordination=6.0,
                    area=4.0 * radius**2,
                    lateral="locked",
                    heating_step=heating_step,
                    contact_mean=contact_mean,
                    tangents=tangents,
                    hold=hold,
                )
            )
    return rows


def effective_properties_table(
    records: Iterable[Sequence[Mapping[str, Any]] | Mapping[str, Any]],
) -> pd.DataFrame:
    """The tidy table of every state's rows (``COLUMNS``; a record is a list of rows or a
    DEM record ``{"rows": …, "cases": …}``), simple-cubic rows first, then
    random by (n, seed), each by (σ, T), the network row before the engines' (by name)."""
    rows = [dict(r) for rec in records for r in (rec["rows"] if isinstance(rec, Mapping) else rec)]
    table = pd.DataFrame(rows, columns=list(COLUMNS))
    table["seed"] = table["seed"].astype("Int64")
    table["error"] = table["error"].fillna("")
    order = table["packing"].map({"sc": 0, "random": 1})
    by_method = table["method"].ne(METHOD)
    table = table.assign(_order=order, _dem=by_method).sort_values(
        ["_order", "n", "seed", "stress_Pa", "temperature_K", "_dem", "method"],
        kind="stable",
        na_position="first",
    )
    return table.drop(columns=["_order", "_dem"]).reset_index(drop=True)


def seed_count(counts: pd.Series) -> str:
    """``5 seeds`` or ``3–5 seeds`` (the range of seeds per state)."""
    low, high = int(counts.min()), int(counts.max())
    return f"{high} seeds" if low == high else f"{low}–{high} seeds"


def converged(table: pd.DataFrame) -> pd.DataFrame:
    """The rows of ``table`` the means, claims and figure use: without an ``error`` (an
    empty cell read back as NaN too) and not ``rearranged``."""
    return table[(table["error"].fillna("") == "") & ~table["rearranged"].eq(True)]


def network_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The network solver's rows of ``table`` (``method`` network)."""
    return table[table["method"] == METHOD]


def dem_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The DEM engines' rows of ``table`` (``method`` an engine's name)."""
    return table[table["method"] != METHOD]


#: The groups of ``rearrangement_table``: one row per heating path of one bed size and σ.
REARRANGEMENT_KEYS = (
    "method",
    "n",
    "stress_Pa",
    "temperature_K",
    "heating_step_K",
    "stress_hold",
    "box_expansion_per_K",
)
#: The counts and statistics of each ``rearrangement_table`` group.
REARRANGEMENT_COLUMNS = (
    "states",
    "reached",
    "rearranged",
    "shortened",
    "snapped",
    "collapsed",
    "split",
    "failed",
    "failure_reasons",
    "changed_fraction_median",
    "changed_fraction_max",
    "lateral_stress_ratio_ref_mean",
    "lateral_stress_ratio_mean",
)
#: How ``rearrangement_table`` names why a state was not reached: the first of these
#: phrases its ``error`` holds (else ``other``).
FAILURE_REASONS = {
    "unjams": ("UnjammedError",),
    "snaps": ("branch ends in one heating step",),
    "not converged": ("did not converge",),
    "no gap": ("no gap carrying",),
}


def failure_reason(error: str) -> str:
    """The ``FAILURE_REASONS`` name of a row's ``error`` (``other`` if none matches)."""
    for name, phrases in FAILURE_REASONS.items():
        if any(phrase in error for phrase in phrases):
            return name
    return "other"


def rearrangement_table(table: pd.DataFrame) -> pd.DataFrame:
    """How the random beds' heating paths went, per ``REARRANGEMENT_KEYS`` group of the
    effective-properties ``table``'s random rows: ``states`` (seeds), ``reached``,
    ``rearranged`` (more than ``REARRANGED_FRACTION`` of the pair contacts changed between
    the two constant-σ states), ``shortened`` (reached with β < 0: shorter than at T_ref),
    ``snapped`` and ``collapsed`` (reached past at least one snap, or collapse, on the
    path: ``path_snaps``, ``path_collapses``), ``split`` (reached with at least one heating
    step halved: ``path_splits``), ``failed`` with ``failure_reasons``
    (``failure_reason`` counts by name, e.g. ``snaps 1; unjams 2``), the median and largest
    fraction of pair contacts changed over the reached states and their mean lateral
    stress ratio K at T_ref and at T."""
    rows = table[table["packing"] == "random"].copy()
    rows["_error"] = rows["error"].fillna("").astype(str)
    out = []
    for key, part in rows.groupby(list(REARRANGEMENT_KEYS), dropna=False, sort=True):
        reached = part[part["_error"] == ""]
        failed = part.loc[part["_error"] != "", "_error"].map(failure_reason)
        changed = reached["constant_stress_changes"] / reached["pair_contacts"]
        counts = failed.value_counts()
        out.append(
            {
                **dict(zip(REARRANGEMENT_KEYS, key, strict=True)),
                "states": len(part),
                "reached": len(reached),
                "rearranged": int(reached["rearranged"].eq(True).sum()),
                "shortened": int((reached["beta_per_K"] < 0.0).sum()),
                "snapped": int((reached["path_snaps"] > 0).sum()),
                "collapsed": int((reached["path_collapses"] > 0).sum()),
                "split": int((reached["path_splits"] > 0).sum()),
                "failed": len(failed),
                "failure_reasons": "; ".join(f"{k} {v}" for k, v in sorted(counts.items())),
                "changed_fraction_median": float(changed.median()) if len(changed) else np.nan,
                "changed_fraction_max": float(changed.max()) if len(changed) else np.nan,
                "lateral_stress_ratio_ref_mean": float(reached["lateral_stress_ratio_ref"].mean()),
                "lateral_stress_ratio_mean": float(reached["lateral_stress_ratio"].mean()),
            }
        )
    result = pd.DataFrame(out, columns=[*REARRANGEMENT_KEYS, *REARRANGEMENT_COLUMNS])
    engine_rows = result["method"] != METHOD  # the network solver's rows first
    order = result.assign(_dem=engine_rows).sort_values(
        ["_dem", *REARRANGEMENT_KEYS], kind="stable"
    )
    return order.drop(columns="_dem").reset_index(drop=True)


def random_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Mean, standard deviation (ddof 1) and count over the seeds of the converged network
    random rows per (n, σ, T) of every property (and ``SUMMARY_EXTRA``), as ``<column>_mean``, ``<column>_std`` and
    ``seeds``; with the simple-cubic chain's values at the state as ``<column>_sc`` and the
    Eq 22 α̃."""
    table = network_rows(table)
    ok = converged(table[table["packing"] == "random"])
    keys = ["n", "stress_Pa", "temperature_K"]
    stats = ok.groupby(keys)[[*PROPERTY_COLUMNS, *SUMMARY_EXTRA]].agg(["mean", "std"])
    stats.columns = [f"{c}_{s}" for c, s in stats.columns]
    stats["seeds"] = ok.groupby(keys).size()
    stats = stats.reset_index()
    sc = converged(table[table["packing"] == "sc"])
    sc = sc[
        [
            "stress_Pa",
            "temperature_K",
            "alpha_tilde_eq22_per_K",
            "expansion_per_K",
            *PROPERTY_COLUMNS,
        ]
    ]
    sc = sc.rename(columns={c: f"{c}_sc" for c in PROPERTY_COLUMNS})
    return stats.merge(sc, on=["stress_Pa", "temperature_K"], how="left")
