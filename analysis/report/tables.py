"""Tidy result tables of the models: model curves, CMA/PMA maps, profiles, α̃, readings.

Every table is a ``pandas.DataFrame`` in long ("tidy") form with SI units in the column
names. The thermal load is ΔT = T2 − T1 with the cold wall T1 fixed (``Setup.t_cold``)
and the hot wall at T2 = T1 + ΔT.

Every table with a load (ε, ΔT) carries the validity of the PMA steady state at that load
(``VALIDITY_COLUMNS``, from ``analysis.models.validity.pma_validity``): the largest Hertz
peak pressure p0 = 3F/(2πa²) against the onset of yield p_y = 1.6 σ_y(T), the largest
a/R and the Eq 10 Biot number, so no result appears without the range it is valid in.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from analysis.contact import NORMAL_LAWS, YIELD_ONSET_FACTOR
from analysis.geometry.lattice import simple_cubic
from analysis.materials import Material
from analysis.models.alpha_tilde import ALPHA_TILDE
from analysis.models.cma import cma_column
from analysis.models.effective_medium import packing_fraction
from analysis.models.effective_properties import (
    alpha_tilde_matched,
    contact_strain,
    state_at_stress,
)
from analysis.models.icma import icma_column
from analysis.models.pma import PMAResult, solve_pma
from analysis.models.solve import MODELS, ModelResult, Setup
from analysis.models.validity import pma_validity
from analysis.readings import ALTERNATIVES, Readings
from analysis.validation import ParameterError, choice, integer_at_least, positive

FloatArray = NDArray[np.float64]


#: Validity columns of every table with a load (keys of ``pma_validity``).
VALIDITY_COLUMNS: tuple[str, ...] = (
    "max_contact_pressure_Pa",
    "yield_onset_pressure_Pa",
    "max_pressure_to_yield_ratio",
    "elastic",
    "max_contact_radius_ratio",
    "small_contact",
    "biot_number",
    "low_biot",
)


def grid(spec: Mapping[str, float]) -> FloatArray:
    """``numpy.linspace(min, max, n)`` from a ``{min, max, n}`` mapping."""
    n = integer_at_least("n", spec["n"], 1)  # type: ignore[arg-type]
    return np.linspace(float(spec["min"]), float(spec["max"]), n)


def _load_row(setup: Setup, strain: float, delta_t: float) -> dict[str, float]:
    return {
        "strain": float(strain),
        "delta_T_K": float(delta_t),
        "t_cold_K": setup.t_cold,
        "t_hot_K": setup.t_cold + float(delta_t),
    }


def pma_state(
    setup: Setup,
    strain: float,
    delta_t: float,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
) -> PMAResult:
    """The PMA steady state of ``setup`` at (ε, ΔT): ``solve_pma`` with the setup's readings.

    Its F and Q are exactly ``setup.solve("pma", ε, ΔT)``'s (the same call) under the
    default ``hertz`` law; ``normal_law``/``yield_pressure_factor`` as in ``solve_pma``.
    """
    return solve_pma(
        setup.chain,
        float(strain),
        setup.t_cold,
        setup.t_cold + float(delta_t),
        t_ref=setup.t_ref,
        wall=setup.readings.wall,
        conductance_law=setup.readings.conductance,
        normal_law=normal_law,
        yield_pressure_factor=yield_pressure_factor,
    )


def validity_row(
    setup: Setup, strain: float, delta_t: float, state: PMAResult | None = None
) -> dict[str, object]:
    """``VALIDITY_COLUMNS`` of ``pma_validity`` at (ε, ΔT) (``state``: its PMA, if solved).

    p0 = 3F/(2πa²), a = √(R*γ); p_y = 1.6 σ_y(T^{mn}); Bi = 2a/(πR) (Eq 10, printed).
    ``elastic``: every p0 < p_y; ``small_contact``: a/R ≤ 0.1; ``low_biot``: Bi ≤ 0.1.
    """
    r = pma_state(setup, strain, delta_t) if state is None else state
    block = pma_validity(
        r, setup.chain, setup.t_cold, setup.t_cold + float(delta_t), wall=setup.readings.wall
    )
    return {k: block[k] for k in VALIDITY_COLUMNS}


def _result_row(r: ModelResult) -> dict[str, object]:
    return {
        "model": r.model,
        "force_N": r.force_N,
        "heat_W": r.heat_W,
        "stress_Pa": r.stress_Pa,
        "heat_flux_W_m2": r.heat_flux_W_m2,
    }


def model_curves(
    setup: Setup,
    strains: ArrayLike,
    thermal_loads: ArrayLike,
    fixed_thermal_loads: Iterable[float],
    fixed_strains: Iterable[float],
) -> pd.DataFrame:
    """Force and heat of every model along the figure sweeps (Figs 4–7).

    Rows with ``sweep == "strain"`` run over ``strains`` at each of ``fixed_thermal_loads``
    (Figs 4, 7); rows with ``sweep == "thermal_load"`` run over ``thermal_loads`` at each of
    ``fixed_strains`` (Figs 5, 6). Values are exactly ``solve_model``'s; every row carries
    the ``VALIDITY_COLUMNS`` of the PMA state at its load (the same for the three models).
    """
    rows: list[dict[str, object]] = []
    sweeps = [
        ("strain", float(eps), float(dt))
        for dt in fixed_thermal_loads
        for eps in np.asarray(strains, dtype=float)
    ] + [
        ("thermal_load", float(eps), float(dt))
        for eps in fixed_strains
        for dt in np.asarray(thermal_loads, dtype=float)
    ]
    for sweep, eps, dt in sweeps:
        results = [setup.solve(m, eps, dt, validity=m == "pma") for m in MODELS]
        valid = validity_columns(next(r for r in results if r.model == "pma"))
        for r in results:
            rows.append({"sweep": sweep, **_load_row(setup, eps, dt), **_result_row(r), **valid})
    return pd.DataFrame(rows)


def validity_columns(pma: ModelResult) -> dict[str, object]:
    """The ``VALIDITY_COLUMNS`` of a PMA result solved with its validity block."""
    if pma.validity is None:
        raise ValueError("the PMA result was solved without its validity block")
    return {k: pma.validity[k] for k in VALIDITY_COLUMNS}


def ratio_map(setup: Setup, strains: ArrayLike, thermal_loads: ArrayLike) -> pd.DataFrame:
    """CMA/PMA and Improved-CMA/PMA ratios of force and heat over ε × ΔT (Figs 2, 3).

    The continuum models are evaluated on the whole grid at once (``Column`` broadcasts);
    the PMA is solved point by point, and its state gives the ``VALIDITY_COLUMNS`` of each
    point. Heat ratios are NaN at ΔT = 0 (no heat flows).
    """
    eps = np.asarray(strains, dtype=float)
    dts = np.asarray(thermal_loads, dtype=float)
    e_grid, dt_grid = np.meshgrid(eps, dts, indexing="ij")
    t2 = setup.t_cold + dt_grid
    area = setup.cross_section
    cont = {}
    for name, build in (("cma", cma_column), ("icma", icma_column)):
        col = build(
            e_grid,
            setup.t_cold,
            t2,
            setup.t_ref,
            setup.material,
            setup.initial_length,
            setup.readings,
        )
        cont[name] = (col.stress() * area, col.heat_flux() * area)
    pma_f = np.empty_like(e_grid)
    pma_q = np.empty_like(e_grid)
    valid = []
    for idx in np.ndindex(e_grid.shape):
        eps, dt = float(e_grid[idx]), float(dt_grid[idx])
        r = pma_state(setup, eps, dt)
        pma_f[idx], pma_q[idx] = r.force_N, r.heat_W
        valid.append(validity_row(setup, eps, dt, r))
    with np.errstate(divide="ignore", invalid="ignore"):
        heat_ok = dt_grid != 0.0
        table = {
            "strain": e_grid.ravel(),
            "delta_T_K": dt_grid.ravel(),
            "force_pma_N": pma_f.ravel(),
            "heat_pma_W": pma_q.ravel(),
        }
        for name, (f, q) in cont.items():
            table[f"force_{name}_N"] = f.ravel()
            table[f"heat_{name}_W"] = q.ravel()
            table[f"force_ratio_{name}"] = (f / pma_f).ravel()
            table[f"heat_ratio_{name}"] = np.where(heat_ok, q / pma_q, np.nan).ravel()
    return pd.concat([pd.DataFrame(table), pd.DataFrame(valid)], axis=1)


def displacement_profiles(setup: Setup, loads: Iterable[tuple[float, float]]) -> pd.DataFrame:
    """Displacement and temperature at every particle site for each model (Fig 8).

    One row per (model, load, particle); u is measured from X_m = (2m − 1) R_ref with the
    cold wall fixed at x = 0 (compression negative); with the ``VALIDITY_COLUMNS`` of the
    PMA state at the load.
    """
    rows: list[dict[str, object]] = []
    for eps, dt in loads:
        valid = validity_row(setup, eps, dt)
        for model in MODELS:
            r = setup.solve(model, eps, dt)
            for m, (x, u, t) in enumerate(
                zip(r.initial_positions_m, r.displacements_m, r.temperatures_K, strict=True),
                start=1,
            ):
                rows.append(
                    {
                        "model": model,
                        **_load_row(setup, eps, dt),
                        "particle": m,
                        "initial_position_m": float(x),
                        "displacement_m": float(u),
                        "temperature_K": float(t),
                        **valid,
                    }
                )
    return pd.DataFrame(rows)


def alpha_tilde_table(
    setup: Setup, strains: ArrayLike, thermal_loads: Iterable[float]
) -> pd.DataFrame:
    """α̃(σ, T)/α by Eq 22 and Eq 23 along the Improved-CMA states (ε, ΔT).

    σ is the Improved-CMA stress at (ε, ΔT) under the setup's readings, T the mean wall
    temperature and φ_s that of ε; one row per (form, ε, ΔT), with the ``VALIDITY_COLUMNS``
    of the PMA state at (ε, ΔT).
    """
    eps = np.asarray(strains, dtype=float)
    mat, rd = setup.material, setup.readings
    rows = []
    for dt in thermal_loads:
        t2 = setup.t_cold + float(dt)
        sigma = icma_column(
            eps, setup.t_cold, t2, setup.t_ref, mat, setup.initial_length, rd
        ).stress()
        t_mean = 0.5 * (setup.t_cold + t2)
        phi_s = packing_fraction(eps, rd.packing_fraction)
        valid = pd.DataFrame([validity_row(setup, float(e), float(dt)) for e in eps])
        for form, fn in ALPHA_TILDE.items():
            at = fn(
                sigma,
                t_mean,
                setup.t_ref,
                mat.expansion,
                mat.normal_stiffness,
                phi_s,
                rd.coordination,
                rd.strain_ratio,
            )
            rows.append(
                pd.DataFrame(
                    {
                        "form": form,
                        "strain": eps,
                        "delta_T_K": float(dt),
                        "temperature_K": t_mean,
                        "stress_Pa": sigma,
                        "alpha_tilde_per_K": at,
                        "alpha_ratio": at / mat.expansion,
                    }
                ).join(valid)
            )
    return pd.concat(rows, ignore_index=True)


def expansion_at(material: Material, temperature: float, t_ref: float) -> float:
    """The secant α between T_ref and T of the one R(T) law: [ε_th(T) − ε_th(T_ref)]/(T − T_ref).

    For a constant-property material this is its α; at T = T_ref, ``material.expansion``.
    """
    if temperature == t_ref:
        return material.expansion
    strain = material.thermal_strain(temperature - t_ref, t_ref, t_ref)
    return float(strain) / (temperature - t_ref)


def alpha_tilde_at(
    material: Material, setup: Setup, strain: float, temperature: float, stress: float
) -> float:
    """Eq 22 α̃ at (σ, T) with the material's properties at T.

    α = ``expansion_at(material, T, T_ref)`` (secant), C_n = 2E(T)/(1 − ν(T)²) (Eq 12),
    φ_s of ε under the setup's readings; constant materials give ``alpha_tilde_eq22`` with
    their scalars.
    """
    rd = setup.readings
    e = float(material.youngs_modulus_at(temperature))
    nu = float(material.poisson_ratio_at(temperature))
    return float(
        ALPHA_TILDE["eq22"](
            stress,
            temperature,
            setup.t_ref,
            expansion_at(material, temperature, setup.t_ref),
            2.0 * e / (1.0 - nu**2),
            packing_fraction(strain, rd.packing_fraction),
            rd.coordination,
            rd.strain_ratio,
        )
    )


def material_effect(
    setup: Setup, material: Material, loads: Iterable[tuple[float, float]]
) -> pd.DataFrame:
    """Change of the PMA's F, Q and of α̃ when ``setup.material`` is replaced by ``material``.

    One row per load (ε, ΔT). F and Q are the PMA's (the only model that evaluates
    properties at the particle temperatures; the CMA and Improved-CMA use the scalar
    constants, so their change is 0 by construction). α̃ is ``alpha_tilde_at`` at the PMA
    stress σ = F/(4R²) and the mean wall temperature T = T1 + ΔT/2, so it moves with both
    the stress and the properties. ``*_change`` = alt/base − 1 (heat: NaN at ΔT = 0); the
    validity columns (max p0/p_y, a/R, Bi) are given for both materials.
    """
    alt = replace(setup, material=material)
    rows = []
    for eps, dt in loads:
        eps, dt = float(eps), float(dt)
        t_mean = setup.t_cold + 0.5 * dt
        row: dict[str, object] = {
            **_load_row(setup, eps, dt),
            "n_particles": setup.n_particles,
            "material_base": setup.material.name,
            "material": material.name,
        }
        values = {}
        for tag, s in (("base", setup), ("alt", alt)):
            r = pma_state(s, eps, dt)
            v = validity_row(s, eps, dt, r)
            values[tag] = (
                r.force_N,
                r.heat_W,
                alpha_tilde_at(s.material, s, eps, t_mean, r.stress_Pa),
            )
            suffix = "_base" if tag == "base" else ""
            for key in ("max_pressure_to_yield_ratio", "max_contact_radius_ratio", "biot_number"):
                row[f"{key}{suffix}"] = v[key]
        rows.append({**row, **_change_columns(values["base"], values["alt"])})
    return pd.DataFrame(rows)


def _change_columns(
    base: tuple[float, float, float], new: tuple[float, float, float]
) -> dict[str, float]:
    """``<q>_base``, ``<q>`` and ``<q>_change`` = new/base − 1 (NaN where base is 0) for
    (F, Q, α̃) of a base and an alternative PMA state."""
    out: dict[str, float] = {}
    for name, b, n in zip(("force_N", "heat_W", "alpha_tilde_per_K"), base, new, strict=True):
        quantity = name.rsplit("_", 1)[0] if name != "alpha_tilde_per_K" else "alpha_tilde"
        out[f"{name}_base"] = b
        out[name] = n
        out[f"{quantity}_change"] = n / b - 1.0 if b != 0.0 else np.nan
    return out


def reading_label(field: str, value: object) -> str:
    """``field=value`` label of one alternative reading."""
    return f"{field}={value}"


def alternatives(readings: Readings) -> list[tuple[str, Readings]]:
    """(label, readings) for every alternative of ``ALTERNATIVES`` that differs from ``readings``."""
    out = []
    for field, value in ALTERNATIVES:
        if getattr(readings, field) != value:
            out.append((reading_label(field, value), readings.with_(**{field: value})))
    return out


def readings_sensitivity(setup: Setup, loads: Sequence[tuple[float, float]]) -> pd.DataFrame:
    """Relative change of F and Q of each model when one reading is changed.

    One row per (alternative reading, model, load): ``force_change`` = F_alt/F_base − 1 and
    likewise ``heat_change`` (NaN at ΔT = 0); the ``VALIDITY_COLUMNS`` are the PMA state's
    under the alternative reading.
    """
    rows = []
    base = {(m, eps, dt): setup.solve(m, eps, dt) for m in MODELS for eps, dt in loads}
    for label, readings in alternatives(setup.readings):
        alt = setup.with_readings(readings)
        valid = {(eps, dt): validity_row(alt, eps, dt) for eps, dt in loads}
        for (m, eps, dt), b in base.items():
            r = alt.solve(m, eps, dt)
            rows.append(
                {
                    "reading": label,
                    "model": m,
                    **_load_row(setup, eps, dt),
                    "force_N": r.force_N,
                    "heat_W": r.heat_W,
                    "force_change": r.force_N / b.force_N - 1.0,
                    "heat_change": r.heat_W / b.heat_W - 1.0 if b.heat_W != 0.0 else np.nan,
                    **valid[(eps, dt)],
                }
            )
    return pd.DataFrame(rows)


def chain_alpha_tilde(
    setup: Setup,
    strain: float,
    stress: float,
    temperature: float,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
) -> float:
    """α̃(σ, T) of the setup's chain by the paper's Eqs 17–22 construction with its own law.

    ``analysis.models.effective_properties``: the contact-network solver finds the chain
    (x motion only, σ = F/(4R_ref²), Eq 17) carrying σ at uniform T_ref and at uniform T,
    ε_c(T)/ε_c(T_ref) is the ratio of its mean Eq 21 contact strains, and
    α̃ = (3/5)α + σ[1 − ε_c(T)/ε_c(T_ref)]/[(3λ̃ + 2μ̃)(T − T_ref)] with the Eq 14 moduli
    (φ_s of ε under the setup's readings, Z of the readings). Under ``hertz`` this is Eq 22;
    under ``thornton`` each state is the monotonic loading at its temperature. The network
    solver holds constant properties, so a temperature-dependent material is refused.
    """
    mat, rd = setup.material, setup.readings
    if mat.temperature_dependent:
        raise ParameterError(
            f"material {mat.name}: the α̃ construction runs the network solver, which holds "
            "constant properties; use a constant-property material"
        )
    packing = simple_cubic(setup.n_particles, radius=setup.radius, strain=float(strain))
    kw = {
        "area": setup.cross_section,
        "lateral": "locked",
        "normal_law": normal_law,
        "yield_pressure_factor": yield_pressure_factor,
        "path": "direct",  # the chain does not rearrange: each state searched at its T
    }
    _, cold = state_at_stress(packing, mat, stress, setup.t_ref, setup.t_ref, **kw)
    _, hot = state_at_stress(packing, mat, stress, temperature, setup.t_ref, **kw)
    ratio = contact_strain(hot, packing.radii_ref) / contact_strain(cold, packing.radii_ref)
    return alpha_tilde_matched(
        stress,
        temperature,
        setup.t_ref,
        mat.expansion,
        ratio,
        mat.normal_stiffness,
        float(packing_fraction(float(strain), rd.packing_fraction)),
        rd.coordination,
    )


def loading_is_monotonic(
    setup: Setup,
    strain: float,
    delta_t: float,
    normal_law: str = "hertz",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
    steps: int = 40,
) -> bool:
    """Whether every contact's overlap grows along the heating path to (ε, ΔT).

    The path is the PMA at T2 = T1 + s ΔT/``steps``, s = 0 … ``steps``, after the
    isothermal compression to ε (whose overlaps grow with ε). ``thornton`` is a loading
    curve: it describes the state only where this holds.
    """
    steps = integer_at_least("steps", steps, 1)
    previous = None
    for s in range(steps + 1):
        r = pma_state(setup, strain, float(delta_t) * s / steps, normal_law, yield_pressure_factor)
        if previous is not None and np.any(r.overlaps_m < previous):
            return False
        previous = r.overlaps_m
    return True


def normal_law_effect(
    setup: Setup,
    loads: Iterable[tuple[float, float]],
    normal_law: str = "thornton",
    yield_pressure_factor: float = YIELD_ONSET_FACTOR,
) -> pd.DataFrame:
    """Change of the PMA's F, Q and of α̃ when the contacts follow ``normal_law``, not Hertz.

    One row per load (ε, ΔT): F and Q of the PMA (``pma_state``) under ``hertz`` (``_base``)
    and under ``normal_law`` with p_y = ``yield_pressure_factor`` × σ_y(T^{mn});
    ``plastic_contacts`` of the N + 1; ``monotonic`` (``loading_is_monotonic``: the law
    applies); α̃ by the construction with each law's contact strains at its own PMA stress
    σ = F/(4R²) and the mean wall temperature (``chain_alpha_tilde``; NaN for a
    temperature-dependent material) and, for comparison, Eq 22 at the new law's stress
    (``alpha_tilde_eq22_per_K``). ``*_change`` = new/base − 1 (heat: NaN at ΔT = 0).
    """
    choice("normal_law", normal_law, NORMAL_LAWS)
    yield_pressure_factor = positive("yield_pressure_factor", yield_pressure_factor)
    rows = []
    for eps, dt in loads:
        eps, dt = float(eps), float(dt)
        t_mean = setup.t_cold + 0.5 * dt
        row: dict[str, object] = {
            **_load_row(setup, eps, dt),
            "n_particles": setup.n_particles,
            "material": setup.material.name,
            "wall": setup.readings.wall,
            "normal_law": normal_law,
            "yield_pressure_factor": yield_pressure_factor,
        }
        values = {}
        for tag, law in (("base", "hertz"), ("new", normal_law)):
            r = pma_state(setup, eps, dt, law, yield_pressure_factor)
            alpha = np.nan
            if not setup.material.temperature_dependent and dt != 0.0:
                alpha = chain_alpha_tilde(
                    setup, eps, r.stress_Pa, t_mean, law, yield_pressure_factor
                )
            values[tag] = (r.force_N, r.heat_W, alpha)
            if tag == "new":
                row["plastic_contacts"] = r.plastic_contacts
                row["n_contacts"] = int(r.overlaps_m.size)
                row["alpha_tilde_eq22_per_K"] = alpha_tilde_at(
                    setup.material, setup, eps, t_mean, r.stress_Pa
                )
            else:
                row["max_pressure_to_yield_ratio_base"] = validity_row(setup, eps, dt, r)[
                    "max_pressure_to_yield_ratio"
                ]
        row["monotonic"] = loading_is_monotonic(setup, eps, dt, normal_law, yield_pressure_factor)
        rows.append({**row, **_change_columns(values["base"], values["new"])})
    return pd.DataFrame(rows)
