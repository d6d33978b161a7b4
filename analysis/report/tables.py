"""Tidy result tables of the models: model curves, CMA/PMA maps, profiles, α̃, readings.

Every table is a ``pandas.DataFrame`` in long ("tidy") form with SI units in the column
names. The thermal load is ΔT = T2 − T1 with the cold wall T1 fixed (``Setup.t_cold``)
and the hot wall at T2 = T1 + ΔT.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from analysis.models.alpha_tilde import ALPHA_TILDE
from analysis.models.cma import cma_column
from analysis.models.effective_medium import packing_fraction
from analysis.models.icma import icma_column
from analysis.models.solve import MODELS, ModelResult, Setup
from analysis.readings import ALTERNATIVES, Readings
from analysis.validation import integer_at_least

FloatArray = NDArray[np.float64]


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
    ``fixed_strains`` (Figs 5, 6). Values are exactly ``solve_model``'s.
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
        for model in MODELS:
            rows.append(
                {
                    "sweep": sweep,
                    **_load_row(setup, eps, dt),
                    **_result_row(setup.solve(model, eps, dt)),
                }
            )
    return pd.DataFrame(rows)


def ratio_map(setup: Setup, strains: ArrayLike, thermal_loads: ArrayLike) -> pd.DataFrame:
    """CMA/PMA and Improved-CMA/PMA ratios of force and heat over ε × ΔT (Figs 2, 3).

    The continuum models are evaluated on the whole grid at once (``Column`` broadcasts);
    the PMA is solved point by point. Heat ratios are NaN at ΔT = 0 (no heat flows).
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
    for idx in np.ndindex(e_grid.shape):
        r = setup.solve("pma", float(e_grid[idx]), float(dt_grid[idx]))
        pma_f[idx], pma_q[idx] = r.force_N, r.heat_W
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
    return pd.DataFrame(table)


def displacement_profiles(setup: Setup, loads: Iterable[tuple[float, float]]) -> pd.DataFrame:
    """Displacement and temperature at every particle site for each model (Fig 8).

    One row per (model, load, particle); u is measured from X_m = (2m − 1) R_ref with the
    cold wall fixed at x = 0 (compression negative).
    """
    rows: list[dict[str, object]] = []
    for eps, dt in loads:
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
                    }
                )
    return pd.DataFrame(rows)


def alpha_tilde_table(
    setup: Setup, strains: ArrayLike, thermal_loads: Iterable[float]
) -> pd.DataFrame:
    """α̃(σ, T)/α by Eq 22 and Eq 23 along the Improved-CMA states (ε, ΔT).

    σ is the Improved-CMA stress at (ε, ΔT) under the setup's readings, T the mean wall
    temperature and φ_s that of ε; one row per (form, ε, ΔT).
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
                )
            )
    return pd.concat(rows, ignore_index=True)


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
    likewise ``heat_change`` (NaN at ΔT = 0).
    """
    rows = []
    base = {(m, eps, dt): setup.solve(m, eps, dt) for m in MODELS for eps, dt in loads}
    for label, readings in alternatives(setup.readings):
        alt = setup.with_readings(readings)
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
                }
            )
    return pd.DataFrame(rows)
