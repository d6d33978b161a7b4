"""The DEM-only friction study: how Coulomb friction moves a random bed's thermal response.

The pipeline's ``random.friction`` section (docs/pipeline.md, docs/assumptions.md F1–F4)
takes the random section's packings (one per (n, seed) and state σ, isothermal at T_ref) and,
for μ = 0 and μ = ``coefficient``, runs three steady states at a fixed gap in an engine that
models friction (``analysis.dem.api.friction_engines``), walls and particles at one
temperature:

- ``ref``: T_ref at the packing's gap L;
- ``hot``: T_ref + ΔT at L, on the heating path ``path`` (``quasi-static``: hold, ramp,
  hold; ``sudden``: the particles at T_ref + ΔT from the first step);
- ``squeezed``: T_ref at L(1 − δ), x scaled affinely, then relaxed.

(∂σ/∂T)_L = (σ_hot − σ_ref)/ΔT and (∂σ/∂ε)_T = −Δσ/(ΔL/L̄) (the random table's
``thermal_stress_coefficient`` and ``oedometric_stiffness``), and the tangent β their ratio:
the thermal strain per kelvin of a bed whose wall gives way at the rate that holds σ, to
first order. A frictional state depends on its loading history, so no exact reference
exists for it at finite loads (F2). The μ = 0 states are frictionless: the network solver's
states of the same packing, gap and path are their exact reference, and a μ = 0 row whose
largest relative difference from them (``network_deviation``) exceeds ``rtol`` stops the
job (``FrictionlessMismatchError``).

Beside every row, the sticking limit (``analysis.models.sticking``, F5): the linear
response of the packing's network state with a Mindlin spring at every contact (μ > 0)
or without (μ = 0; empty where the frictionless state has a negative stiffness mode and so
no tangent), ``sticking_*`` columns. Its squeeze is the study's own (affine map,
springs unstretched there); ``sticking_oedometric_*`` is the squeeze by a pushed wall,
which the engines' cases do not run. ``sticking_deviation``: how far the row's ratios to
the μ = 0 row are from the sticking limit's ratios (the increments' curvature cancels in
part; a contact that slides shows here).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from analysis.dem.api import simulate
from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
from analysis.dem.engines import REGISTRY
from analysis.geometry.generate import PackingSpec
from analysis.geometry.packing import Packing
from analysis.models.effective_properties import (
    oedometric_stiffness,
    thermal_stress_coefficient,
    with_gap,
)
from analysis.models.network import solve_network
from analysis.models.sticking import TangentResponse, tangent_pair
from analysis.report.random_beds import eq22
from analysis.validation import positive

#: The three measured properties of a row, compared with the network's at μ = 0.
MEASURED = ("thermal_stress_coefficient_Pa_per_K", "stiffness_Pa", "tangent_beta_per_K")
#: The sticking limit's values beside them (same order), then its pushed-wall squeeze.
STICKING = tuple(f"sticking_{c}" for c in MEASURED)
OEDOMETRIC = ("sticking_oedometric_stiffness_Pa", "sticking_oedometric_tangent_beta_per_K")
#: The friction table's columns (``friction_table``): one row per (n, seed, σ, μ), the
#: ``*_ratio`` columns the row's property over the μ = 0 row's of the same bed and state.
COLUMNS = (
    "packing",
    "n",
    "seed",
    "stress_Pa",
    "material",
    "t_ref_K",
    "temperature_K",
    "strain",
    "friction",
    "method",
    "path",
    "conductance_law",
    "expansion_per_K",
    "alpha_tilde_eq22_per_K",
    *MEASURED,
    "thermal_stress_ratio",
    "stiffness_ratio",
    "tangent_beta_ratio",
    *STICKING,
    *OEDOMETRIC,
    "sticking_oedometric_beta_ratio",
    "sticking_deviation",
    "network_deviation",
    "steps",
)


class FrictionlessMismatchError(ValueError):
    """A μ = 0 row misses the network solver's states beyond tolerance."""


def _properties(
    stress: Mapping[str, float], gap: float, squeezed_gap: float, dt: float, t_ref: float
) -> dict[str, float]:
    """(∂σ/∂T)_L, (∂σ/∂ε)_T and their ratio from the three states' wall stresses."""
    dsig = thermal_stress_coefficient(stress["ref"], stress["hot"], t_ref, t_ref + dt)
    modulus = oedometric_stiffness(stress["ref"], stress["squeezed"], gap, squeezed_gap)
    return {
        "thermal_stress_coefficient_Pa_per_K": dsig,
        "stiffness_Pa": modulus,
        "tangent_beta_per_K": dsig / modulus,
    }


def _limit_columns(limit: TangentResponse | None) -> dict[str, float]:
    """The ``STICKING`` and ``OEDOMETRIC`` columns of a sticking limit (NaN without one)."""
    if limit is None:
        return dict.fromkeys((*STICKING, *OEDOMETRIC), float("nan"))
    return {
        "sticking_thermal_stress_coefficient_Pa_per_K": limit.thermal_stress_coefficient_Pa_per_K,
        "sticking_stiffness_Pa": limit.reset_stiffness_Pa,
        "sticking_tangent_beta_per_K": limit.reset_tangent_beta_per_K,
        "sticking_oedometric_stiffness_Pa": limit.stiffness_Pa,
        "sticking_oedometric_tangent_beta_per_K": limit.tangent_beta_per_K,
    }


def friction_states(
    beds: Mapping[float, tuple[Packing, PackingSpec]],
    *,
    engine: str,
    root: Path,
    friction: float,
    thermal_load: float,
    t_ref: float,
    strain: float,
    control: RunControl,
    rtol: float,
    path: str = "quasi-static",
) -> list[dict[str, Any]]:
    """Rows for μ = 0 and μ = ``friction`` of every (σ, packing) in ``beds`` (as
    ``random_beds.dem_states`` takes them), each state's case under
    ``root``/``sigma<σ>_mu<μ>``/``<state>`` (every directory keeps the input that ran), the
    engine's own conductance law (the states are isothermal at the end), the hot state on
    heating path ``path``. Raises ``FrictionlessMismatchError`` when a μ = 0 row's
    ``network_deviation`` exceeds ``rtol``; engine failures propagate."""
    positive("friction", friction, "")
    positive("thermal_load", thermal_load, "K")
    positive("strain", strain, "")
    rows = []
    for stress, (packing, spec) in beds.items():
        material = spec.material
        squeezed = with_gap(packing, packing.gap * (1.0 - strain))
        beds_of = {"ref": packing, "hot": packing, "squeezed": squeezed}
        temps = {"ref": t_ref, "hot": t_ref + thermal_load, "squeezed": t_ref}
        area = packing.cross_section
        base = {
            "packing": "random",
            "n": spec.n,
            "seed": spec.seed,
            "stress_Pa": stress,
            "material": material.name,
            "t_ref_K": t_ref,
            "temperature_K": t_ref + thermal_load,
            "strain": strain,
            "method": engine,
            "path": path,
            "conductance_law": REGISTRY[engine].law,
            "expansion_per_K": material.expansion,
            "alpha_tilde_eq22_per_K": eq22(stress, t_ref + thermal_load, t_ref, material),
        }
        states = {
            name: solve_network(beds_of[name], material, t, t, t_ref=t_ref, path=path)
            for name, t in temps.items()
        }
        network = {name: state.force_N / area for name, state in states.items()}
        reference = _properties(network, packing.gap, squeezed.gap, thermal_load, t_ref)
        smooth, rough = tangent_pair(packing, states["ref"], material)
        limits = {False: smooth, True: rough}
        for mu in (0.0, friction):
            laws = Laws(material, "same", REGISTRY[engine].law, mu)
            cases = Path(root) / f"sigma{stress:g}_mu{mu:g}"
            stresses, steps = {}, 0
            for name, t in temps.items():
                loads = Loads(t, t, t_ref=t_ref, path=path)
                case = DEMCase(PackingBed(beds_of[name]), loads, laws, control)
                result = simulate(case, engine, cases / name)
                stresses[name], steps = result.force_N / area, steps + result.steps
            row = {
                **base,
                "friction": mu,
                **_properties(stresses, packing.gap, squeezed.gap, thermal_load, t_ref),
                **_limit_columns(limits[mu > 0.0]),
                "steps": steps,
                "network_deviation": float("nan"),
            }
            if mu == 0.0:
                deviation = max(abs(row[c] / reference[c] - 1.0) for c in MEASURED)
                row["network_deviation"] = deviation
                if not deviation <= rtol:
                    raise FrictionlessMismatchError(
                        f"{engine} without friction on the random packing n = {spec.n}, seed "
                        f"{spec.seed} at sigma = {stress:g} Pa: largest relative difference "
                        f"{deviation:.3g} from the network solver's states > {rtol:g} "
                        f"(cases in {cases})"
                    )
            rows.append(row)
    return rows


def friction_table(records: Iterable[Sequence[Mapping[str, Any]]]) -> pd.DataFrame:
    """The tidy table of the friction rows (``COLUMNS``), by (n, seed, σ, μ), each row's
    properties also as ratios to the μ = 0 row of its bed and state, and the largest miss
    of those ratios from the sticking limit's (``sticking_deviation``, 0 at μ = 0)."""
    table = pd.DataFrame([dict(r) for rec in records for r in rec])
    table = table.sort_values(["n", "seed", "stress_Pa", "friction"], kind="stable")
    table = table.reset_index(drop=True)
    keys = ["n", "seed", "stress_Pa"]
    frictionless = table[table["friction"].eq(0.0)].set_index(keys)
    rows = pd.MultiIndex.from_frame(table[keys])
    misses = []
    for column, limit, ratio in zip(
        MEASURED,
        STICKING,
        ("thermal_stress_ratio", "stiffness_ratio", "tangent_beta_ratio"),
        strict=True,
    ):
        table[ratio] = table[column].to_numpy() / frictionless[column].reindex(rows).to_numpy()
        expected = table[limit].to_numpy() / frictionless[limit].reindex(rows).to_numpy()
        misses.append(np.abs(table[ratio].to_numpy() / expected - 1.0))
    table["sticking_deviation"] = np.max(misses, axis=0)
    beta = OEDOMETRIC[1]
    table["sticking_oedometric_beta_ratio"] = (
        table[beta].to_numpy() / frictionless[beta].reindex(rows).to_numpy()
    )
    return table.reindex(columns=list(COLUMNS))


def frictional_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The rows with friction (μ > 0) whose ratios are finite."""
    part = table[table["friction"] > 0.0]
    return part[np.isfinite(part["tangent_beta_ratio"].to_numpy(dtype=float))]
