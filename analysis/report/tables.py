"""Tidy result tables of the workflow: model curves, CMA/PMA maps, profiles, α̃, DEM checks.

Every table is a ``pandas.DataFrame`` in long ("tidy") form with SI units in the column
names. The thermal load is ΔT = T2 − T1 with the cold wall T1 fixed (``Setup.t_cold``)
and the hot wall at T2 = T1 + ΔT.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from analysis.dem.case import DEMCase, check_case
from analysis.materials import Material, get_material
from analysis.models.alpha_tilde import ALPHA_TILDE
from analysis.models.cma import cma_column
from analysis.models.effective_medium import packing_fraction
from analysis.models.icma import icma_column
from analysis.models.pma import Chain
from analysis.models.solve import MODELS, ModelResult, solve_model
from analysis.readings import ALTERNATIVES, DEFAULT_READINGS, Readings
from analysis.validation import ParameterError, integer_at_least, positive, temperature

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Setup:
    """The column shared by every model and DEM case (SI units).

    Attributes:
        material: particle material.
        n_particles: particles per column N (≥ 1).
        radius: reference radius R_ref [m] (> 0).
        t_cold: T1 [K], the fixed cold wall at x = 0 (> 0).
        t_ref: T_ref [K] at which radii equal R_ref (> 0).
        readings: the paper readings used by the models.
    """

    material: Material
    n_particles: int
    radius: float
    t_cold: float
    t_ref: float
    readings: Readings = DEFAULT_READINGS

    def __post_init__(self) -> None:
        if not isinstance(self.material, Material):
            raise ParameterError("material must be a Material")
        object.__setattr__(
            self, "n_particles", integer_at_least("n_particles", self.n_particles, 1)
        )
        object.__setattr__(self, "radius", positive("radius", self.radius, "m"))
        object.__setattr__(self, "t_cold", temperature("t_cold", self.t_cold))
        object.__setattr__(self, "t_ref", temperature("t_ref", self.t_ref))

    @classmethod
    def from_config(cls, config: Mapping[str, object]) -> Setup:
        """Build from the workflow config (keys of ``workflow/schemas/config.schema.yaml``)."""
        readings = config.get("readings", {})
        if not isinstance(readings, Mapping):
            raise ParameterError("readings must be a mapping of reading names to choices")
        return cls(
            material=get_material(str(config["material"])),
            n_particles=config["n_particles"],  # type: ignore[arg-type]
            radius=config["radius"],  # type: ignore[arg-type]
            t_cold=config["t_cold"],  # type: ignore[arg-type]
            t_ref=config["t_ref"],  # type: ignore[arg-type]
            readings=Readings(**readings),
        )

    @property
    def chain(self) -> Chain:
        """The PMA chain of N identical spheres."""
        return Chain.uniform(self.n_particles, self.radius, self.material)

    @property
    def initial_length(self) -> float:
        """L_i = 2 N R_ref [m] (the chain's)."""
        return self.chain.initial_length

    @property
    def cross_section(self) -> float:
        """Column cross-section 4 R_ref² [m²] (F = σ 4 R_ref², Sec 2.2; the chain's)."""
        return self.chain.cross_section

    def with_readings(self, readings: Readings) -> Setup:
        """The same column under other readings."""
        return Setup(
            self.material, self.n_particles, self.radius, self.t_cold, self.t_ref, readings
        )

    def solve(self, model: str, strain: float, delta_t: float) -> ModelResult:
        """``solve_model`` at strain ε and thermal load ΔT (T2 = T1 + ΔT)."""
        return solve_model(
            model,
            strain,
            self.t_cold,
            self.t_cold + delta_t,
            n_particles=self.n_particles,
            radius=self.radius,
            material=self.material,
            t_ref=self.t_ref,
            readings=self.readings,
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


def _check_record(rec: Mapping[str, Any]) -> None:
    """A record enters the tables only if converged with finite values (else raises)."""
    res = rec["result"]
    values = [res["force_N"], res["heat_W"], *res["temperatures_K"], *res["positions_m"]]
    if res.get("converged") is not True or not np.all(np.isfinite(values)):
        raise ValueError(
            f"DEM case {rec.get('case_id')!r} is not a converged, finite result; refusing to "
            "tabulate it"
        )


def dem_tables(records: Iterable[Mapping[str, Any]]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-case and per-particle tables of converged DEM results.

    Each record has ``case_id``, ``case`` (``DEMCase.to_dict()``) and ``result``
    (``DEMResult.to_dict()``). Run-time measurements (wall time) are left out so that the
    tables depend on the physics only; u is measured from X_m = (2m − 1) R_ref.
    """
    cases, particles = [], []
    for rec in records:
        case, res = rec["case"], rec["result"]
        _check_record(rec)
        material = case["material"]
        n, radius = int(case["n_particles"]), float(case["radius"])
        area = 4.0 * radius**2
        load = {
            "engine": str(case["engine"]),
            "case": str(rec["case_id"]),
            "strain": float(case["strain"]),
            "delta_T_K": float(case["t_hot"]) - float(case["t_cold"]),
        }
        cases.append(
            {
                **load,
                "material": str(material["name"]),
                "n_particles": n,
                "columns": "x".join(str(c) for c in case["columns"]),
                "radius_m": radius,
                "t_cold_K": float(case["t_cold"]),
                "t_hot_K": float(case["t_hot"]),
                "t_ref_K": float(case["t_ref"]),
                "wall": str(case["wall"]),
                "conductance": str(case["conductance"]),
                "tolerance": float(case["tolerance"]),
                "force_N": float(res["force_N"]),
                "heat_W": float(res["heat_W"]),
                "stress_Pa": float(res["force_N"]) / area,
                "heat_flux_W_m2": float(res["heat_W"]) / area,
                "force_cold_N": float(res["force_cold_N"]),
                "force_hot_N": float(res["force_hot_N"]),
                "heat_cold_W": float(res["heat_cold_W"]),
                "heat_hot_W": float(res["heat_hot_W"]),
                "steps": int(res["steps"]),
                "converged": bool(res["converged"]),
                "heat_capacity_scale": float(res["heat_capacity_scale"]),
                "timestep_s": float(res["timestep_s"]),
            }
        )
        x0 = (2.0 * np.arange(1, n + 1) - 1.0) * radius
        x = np.asarray(res["positions_m"], dtype=float)
        t = np.asarray(res["temperatures_K"], dtype=float)
        r = np.asarray(res["radii_m"], dtype=float)
        for m in range(n):
            particles.append(
                {
                    **load,
                    "particle": m + 1,
                    "initial_position_m": float(x0[m]),
                    "position_m": float(x[m]),
                    "displacement_m": float(x[m] - x0[m]),
                    "temperature_K": float(t[m]),
                    "radius_m": float(r[m]),
                }
            )
    case_cols = ["engine", "case", "strain", "delta_T_K"]
    order = ["engine", "strain", "delta_T_K"]
    cases_df = pd.DataFrame(cases, columns=None if cases else case_cols)
    particles_df = pd.DataFrame(particles, columns=None if particles else [*case_cols, "particle"])
    if cases:
        cases_df = cases_df.sort_values(order, ignore_index=True)
        particles_df = particles_df.sort_values([*order, "particle"], ignore_index=True)
    return cases_df, particles_df


VALIDATION_COLUMNS: tuple[str, ...] = (
    "engine", "case", "strain", "delta_T_K", "conductance", "wall", "tolerance",
    "force_dem_N", "force_pma_N", "heat_dem_W", "heat_pma_W",
    "err_force", "err_heat", "err_temperature", "err_position",
    "force_cma_N", "heat_cma_W", "force_icma_N", "heat_icma_W",
    "force_ratio_cma_dem", "heat_ratio_cma_dem",
)  # fmt: skip


def dem_validation(
    dem_cases: pd.DataFrame, dem_particles: pd.DataFrame, readings: Readings
) -> pd.DataFrame:
    """DEM against the PMA solved with the case's own conductance law and wall model.

    Relative errors: ``err_force`` = |F_DEM/F_PMA − 1|, ``err_heat`` likewise (NaN at
    ΔT = 0), ``err_temperature`` = max_m |T_DEM − T_PMA| / |ΔT| (/ T_PMA at ΔT = 0),
    ``err_position`` = max_m |u_DEM − u_PMA| / max_m |u_PMA|. The CMA and Improved-CMA at
    the same loads (under ``readings``) are added for the Fig 2/3 overlays.
    """
    rows = []
    for case in dem_cases.itertuples():
        setup = Setup(
            get_material(case.material),
            int(case.n_particles),
            float(case.radius_m),
            float(case.t_cold_K),
            float(case.t_ref_K),
            readings.with_(conductance=case.conductance, wall=case.wall),
        )
        pma = setup.solve("pma", case.strain, case.delta_T_K)
        parts = dem_particles[
            (dem_particles["engine"] == case.engine) & (dem_particles["case"] == case.case)
        ].sort_values("particle")
        t_dem = parts["temperature_K"].to_numpy(dtype=float)
        u_dem = parts["displacement_m"].to_numpy(dtype=float)
        dt = case.delta_T_K
        t_err = np.max(np.abs(t_dem - pma.temperatures_K))
        cma = setup.solve("cma", case.strain, dt)
        icma = setup.solve("icma", case.strain, dt)
        heat_ok = dt != 0.0
        rows.append(
            {
                "engine": case.engine,
                "case": case.case,
                "strain": case.strain,
                "delta_T_K": dt,
                "conductance": case.conductance,
                "wall": case.wall,
                "tolerance": case.tolerance,
                "force_dem_N": case.force_N,
                "force_pma_N": pma.force_N,
                "heat_dem_W": case.heat_W,
                "heat_pma_W": pma.heat_W,
                "err_force": abs(case.force_N / pma.force_N - 1.0),
                "err_heat": abs(case.heat_W / pma.heat_W - 1.0) if heat_ok else np.nan,
                "err_temperature": float(
                    t_err / abs(dt) if heat_ok else np.max(t_err / pma.temperatures_K)
                ),
                "err_position": float(
                    np.max(np.abs(u_dem - pma.displacements_m))
                    / np.max(np.abs(pma.displacements_m))
                ),
                "force_cma_N": cma.force_N,
                "heat_cma_W": cma.heat_W,
                "force_icma_N": icma.force_N,
                "heat_icma_W": icma.heat_W,
                "force_ratio_cma_dem": cma.force_N / case.force_N,
                "heat_ratio_cma_dem": cma.heat_W / case.heat_W if heat_ok else np.nan,
            }
        )
    return pd.DataFrame(rows, columns=list(VALIDATION_COLUMNS))


def dem_case(params: Mapping[str, Any]) -> DEMCase:
    """A ``DEMCase`` from typed keyword arguments with the material given by preset name.

    Raises ``ParameterError`` (before any engine runs) if the case is invalid or its engine
    cannot run it (``analysis.dem.check_case``).
    """
    values = dict(params)
    values["material"] = get_material(str(values["material"]))
    values["columns"] = tuple(values["columns"])
    return check_case(DEMCase(**values))
