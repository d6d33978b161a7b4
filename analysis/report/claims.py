"""The paper's own statements, each checked by computation.

A claim is a function of the column (``Setup``, including its readings) and the loads of
the paper's figures (``ClaimLoads``). It returns the number found, the number it is
compared with where the statement is a comparison, the criterion applied and whether it
holds, and the conditions it was judged under (N, wall model, readings). The paper's
claims are judged on the paper's case, N = 10 (``PAPER_N``), whatever N the setup has,
unless ``paper_case=False``; the ``judged_on`` column says which, and ``material`` names the
material (``304ss-t``: the same claims under temperature-dependent properties). ``claims_by_readings``
re-checks every claim under each alternative reading of ``analysis.readings.ALTERNATIVES``
to show which verdicts depend on a reading.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from analysis.models.cma import cma_column, cma_stress_eq16
from analysis.models.icma import icma_column
from analysis.models.solve import ModelResult, Setup
from analysis.readings import DEFAULT_READINGS, Readings
from analysis.report.friction import frictional_rows
from analysis.report.random_beds import (
    DEM_RTOL,
    STATE_RTOL,
    converged,
    dem_rows,
    network_rows,
    random_summary,
    seed_count,
)
from analysis.report.tables import alternatives, grid, validity_columns
from analysis.validation import ParameterError

#: The paper's chain (Sec 2.3, Figs 2–8): ten spheres per column.
PAPER_N = 10

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ClaimLoads:
    """Loads at which the claims are checked (the paper's figure sweeps).

    Attributes:
        strains: strain sweep of Figs 4 and 7, each in (0, 1).
        thermal_loads: ΔT sweep of Figs 5 and 6 [K], each ≥ 0.
        low_strain, high_strain: ε of Figs 5a/6a/8a and 5b/6b/8b.
        low_thermal_load, high_thermal_load: ΔT of Figs 4a/7a and 4b/7b/8 [K].
        map_strains, map_thermal_loads: the ε × ΔT grid of Figs 2 and 3.
    """

    strains: FloatArray
    thermal_loads: FloatArray
    low_strain: float
    high_strain: float
    low_thermal_load: float
    high_thermal_load: float
    map_strains: FloatArray
    map_thermal_loads: FloatArray

    def __post_init__(self) -> None:
        for name in ("strains", "map_strains"):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.size < 2 or not np.all((values > 0.0) & (values < 1.0)):
                raise ParameterError(f"{name} must hold at least 2 strains in (0, 1)")
            object.__setattr__(self, name, values)
        for name in ("thermal_loads", "map_thermal_loads"):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.size < 2 or not np.all(np.isfinite(values) & (values >= 0.0)):
                raise ParameterError(f"{name} must hold at least 2 finite thermal loads >= 0 K")
            object.__setattr__(self, name, values)
        if not 0.0 < self.low_strain < self.high_strain < 1.0:
            raise ParameterError("need 0 < low_strain < high_strain < 1")
        if not 0.0 < self.low_thermal_load < self.high_thermal_load:
            raise ParameterError("need 0 < low_thermal_load < high_thermal_load [K]")

    @classmethod
    def from_config(cls, curves: Mapping[str, Any], grid_map: Mapping[str, Any]) -> ClaimLoads:
        """From the workflow config's ``curves`` and ``map`` sections."""
        return cls(
            strains=grid(curves["strain"]),
            thermal_loads=grid(curves["thermal_load"]),
            low_strain=min(curves["figure_strains"]),
            high_strain=max(curves["figure_strains"]),
            low_thermal_load=min(curves["figure_thermal_loads"]),
            high_thermal_load=max(curves["figure_thermal_loads"]),
            map_strains=grid(grid_map["strain"]),
            map_thermal_loads=grid(grid_map["thermal_load"]),
        )


@dataclass(frozen=True)
class ClaimResult:
    """One checked statement."""

    claim: str
    source: str
    statement: str
    measure: str
    found: float
    compared_to: float
    criterion: str
    holds: bool
    n_particles: int = PAPER_N
    wall: str = "same"
    readings: str = "default"
    judged_on: str = "paper case (N = 10)"


def readings_label(readings: Readings) -> str:
    """``default`` or the readings that differ from the defaults, ``field=value,...``."""
    changed = [
        f"{f}={getattr(readings, f)}"
        for f in readings.__dataclass_fields__
        if getattr(readings, f) != getattr(DEFAULT_READINGS, f)
    ]
    return ",".join(changed) if changed else "default"


def _relerr(a: ArrayLike, b: ArrayLike) -> FloatArray:
    return np.abs(np.asarray(a, dtype=float) / np.asarray(b, dtype=float) - 1.0)


class Evidence:
    """Model solutions at the claim loads, each computed once and shared by the claims.

    ``memo`` may be shared between setups that differ only in their readings or material:
    a solution is keyed by the material's name, and a PMA solution by the two readings the
    PMA uses (conductance law, wall model), a continuum solution by all readings, so
    re-checking the claims under an alternative reading only solves what that reading
    changes.
    """

    def __init__(
        self,
        setup: Setup,
        loads: ClaimLoads,
        memo: dict[tuple[object, ...], ModelResult] | None = None,
    ) -> None:
        self.setup = setup
        self.loads = loads
        self._memo: dict[tuple[object, ...], ModelResult] = {} if memo is None else memo

    def solve(self, model: str, eps: float, dt: float) -> ModelResult:
        """``Setup.solve`` through the memo."""
        s = self.setup
        rd = s.readings
        key_readings = (rd.conductance, rd.wall) if model == "pma" else rd
        key = (model, s.material.name, s.n_particles, key_readings, float(eps), float(dt))
        if key not in self._memo:
            # A PMA solution carries its validity block, so the map's validity claims
            # reuse the map's solves instead of solving the PMA again.
            self._memo[key] = s.solve(model, eps, dt, validity=model == "pma")
        return self._memo[key]

    def validity(self, eps: float, dt: float) -> dict[str, object]:
        """The ``VALIDITY_COLUMNS`` of the PMA at (ε, ΔT), from its memoised solution
        (``validity_row``'s values: the same solve and ``pma_validity``)."""
        return validity_columns(self.solve("pma", eps, dt))

    def strain_sweep(self, model: str, dt: float) -> FloatArray:
        """(F, Q) of ``model`` along the strain sweep at fixed ΔT, shape (2, n)."""
        out = [self.solve(model, float(e), dt) for e in self.loads.strains]
        return np.array([[r.force_N for r in out], [r.heat_W for r in out]])

    def load_sweep(self, model: str, eps: float, loads: FloatArray) -> FloatArray:
        """(F, Q) of ``model`` along ΔT at fixed ε, shape (2, n)."""
        out = [self.solve(model, eps, float(dt)) for dt in loads]
        return np.array([[r.force_N for r in out], [r.heat_W for r in out]])

    def map_ratio(self, quantity: str) -> pd.DataFrame:
        """CMA/PMA ratio of ``force`` or ``heat`` on the Fig 2/3 grid (strain, delta_T_K, ratio)."""
        s, lo = self.setup, self.loads
        e, t = np.meshgrid(lo.map_strains, lo.map_thermal_loads, indexing="ij")
        col = cma_column(
            e, s.t_cold, s.t_cold + t, s.t_ref, s.material, s.initial_length, s.readings
        )
        cma = (col.stress() if quantity == "force" else col.heat_flux()) * s.cross_section
        pma = np.array(
            [
                self.solve("pma", float(ei), float(ti)).force_N
                if quantity == "force"
                else self.solve("pma", float(ei), float(ti)).heat_W
                for ei, ti in zip(e.ravel(), t.ravel(), strict=True)
            ]
        ).reshape(e.shape)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(pma != 0.0, cma / pma, np.nan)
        return pd.DataFrame({"strain": e.ravel(), "delta_T_K": t.ravel(), "ratio": ratio.ravel()})


def eq22_vs_eq23(ev: Evidence) -> ClaimResult:
    """Sec 3: the continuum solution with Eq 22 and with Eq 23 differ by < 1%."""
    setup, loads = ev.setup, ev.loads
    e, t = np.meshgrid(loads.map_strains, loads.map_thermal_loads, indexing="ij")
    cols = [
        icma_column(
            e,
            setup.t_cold,
            setup.t_cold + t,
            setup.t_ref,
            setup.material,
            setup.initial_length,
            setup.readings.with_(alpha_tilde=form),
        )
        for form in ("eq22", "eq23")
    ]
    d_sigma = np.max(_relerr(cols[1].stress(), cols[0].stress()))
    heat = t > 0.0
    d_q = np.max(_relerr(cols[1].heat_flux()[heat], cols[0].heat_flux()[heat]))
    found = float(max(d_sigma, d_q))
    return ClaimResult(
        "eq22_vs_eq23",
        "Sec 3",
        "The Improved-CMA solved with Eq 22 and with its first-order form Eq 23 differ by "
        "less than 1% in stress and heat flux.",
        "max relative difference of σ and q over the Fig 2/3 grid",
        found,
        0.01,
        "found < 1%",
        found < 0.01,
    )


def icma_overlaps_cma_low_load(ev: Evidence) -> ClaimResult:
    """Fig 4a: at ΔT = 40 K the Improved-CMA force overlaps the CMA force."""
    loads = ev.loads
    dt = loads.low_thermal_load
    f_i = ev.strain_sweep("icma", dt)[0]
    f_c = ev.strain_sweep("cma", dt)[0]
    f_p = ev.strain_sweep("pma", dt)[0]
    found = float(np.max(np.abs(f_i - f_c)) / np.max(f_p))
    return ClaimResult(
        "icma_overlaps_cma_low_dT",
        "Fig 4a",
        f"At ΔT = {dt:g} K the Improved-CMA force curve overlaps the CMA curve.",
        "max |F_ICMA − F_CMA| over ε, relative to the panel's largest PMA force",
        found,
        0.02,
        "found < 2% (indistinguishable on the figure)",
        found < 0.02,
    )


def icma_overlaps_cma_low_load_local(ev: Evidence) -> ClaimResult:
    """Fig 4a judged locally: |F_ICMA − F_CMA| relative to F_CMA at each strain."""
    dt = ev.loads.low_thermal_load
    f_i = ev.strain_sweep("icma", dt)[0]
    f_c = ev.strain_sweep("cma", dt)[0]
    local = _relerr(f_i, f_c)
    worst = int(np.argmax(local))
    return ClaimResult(
        "icma_overlaps_cma_low_dT_local",
        "Fig 4a",
        f"At ΔT = {dt:g} K the Improved-CMA force curve overlaps the CMA curve.",
        "max over ε of |F_ICMA/F_CMA − 1| (local; the max-normalised row hides it), "
        f"largest at ε = {ev.loads.strains[worst]:g}",
        float(local[worst]),
        0.02,
        "found < 2% at every strain",
        bool(local[worst] < 0.02),
    )


def _pointwise_better(ev: Evidence, eps: float, source: str) -> ClaimResult:
    """Share of the ΔT > 0 sweep at ε where the Improved-CMA force is closer to the PMA."""
    dts = ev.loads.thermal_loads[ev.loads.thermal_loads > 0.0]
    f_p = ev.load_sweep("pma", eps, dts)[0]
    err_i = _relerr(ev.load_sweep("icma", eps, dts)[0], f_p)
    err_c = _relerr(ev.load_sweep("cma", eps, dts)[0], f_p)
    worse = dts[err_i >= err_c]
    share = float(np.mean(err_i < err_c))
    where = ", ".join(f"{d:g}" for d in worse) if worse.size else "none"
    return ClaimResult(
        f"icma_force_closer_pointwise_eps_{eps:g}",
        source,
        f"At ε = {eps:g} the Improved-CMA force is closer to the PMA than the CMA's.",
        "share of ΔT > 0 in the sweep where |F_ICMA/F_PMA − 1| < |F_CMA/F_PMA − 1|; "
        f"the CMA is closer at ΔT = {where} K",
        share,
        1.0,
        "found = 1 (closer at every ΔT)",
        share == 1.0,
    )


def icma_force_closer_pointwise_low_strain(ev: Evidence) -> ClaimResult:
    """Fig 5a point by point: where along ΔT the Improved-CMA force beats the CMA's."""
    return _pointwise_better(ev, ev.loads.low_strain, "Fig 5a")


def icma_force_closer_pointwise_high_strain(ev: Evidence) -> ClaimResult:
    """Fig 5b point by point: where along ΔT the Improved-CMA force beats the CMA's."""
    return _pointwise_better(ev, ev.loads.high_strain, "Fig 5b")


def icma_force_better_high_load(ev: Evidence) -> ClaimResult:
    """Fig 4b: at ΔT = 1000 K and low strain the Improved-CMA force is closer to the PMA."""
    loads = ev.loads
    eps, dt = loads.low_strain, loads.high_thermal_load
    f = {m: ev.solve(m, eps, dt).force_N for m in ("pma", "cma", "icma")}
    err_i = float(_relerr(f["icma"], f["pma"]))
    err_c = float(_relerr(f["cma"], f["pma"]))
    return ClaimResult(
        "icma_force_better_high_dT_low_eps",
        "Fig 4b",
        f"At ΔT = {dt:g} K and low strain (ε = {eps:g}) the Improved-CMA estimates the "
        "compaction force better than the CMA.",
        "|F_ICMA/F_PMA − 1| (compared to |F_CMA/F_PMA − 1|)",
        err_i,
        err_c,
        "found < compared_to",
        err_i < err_c,
    )


def icma_force_improves_fig5a(ev: Evidence) -> ClaimResult:
    """Fig 5a: at ε = 0.005 α̃ significantly improves the force over the ΔT sweep."""
    loads = ev.loads
    eps = loads.low_strain
    dts = loads.thermal_loads[loads.thermal_loads > 0.0]
    f_p = ev.load_sweep("pma", eps, dts)[0]
    err_i = float(np.max(_relerr(ev.load_sweep("icma", eps, dts)[0], f_p)))
    err_c = float(np.max(_relerr(ev.load_sweep("cma", eps, dts)[0], f_p)))
    return ClaimResult(
        "icma_force_improves_fig5a",
        "Fig 5a",
        f"At ε = {eps:g} the effective expansion α̃ significantly improves the continuum "
        "prediction of the compaction force over the thermal-load sweep.",
        "max over ΔT > 0 of |F_ICMA/F_PMA − 1| (compared to the CMA's)",
        err_i,
        err_c,
        "found ≤ ½ compared_to",
        err_i <= 0.5 * err_c,
    )


def continuum_differs_zero_load(ev: Evidence) -> ClaimResult:
    """Sec 4 (Fig 5b): continuum and particle solutions differ at zero thermal load."""
    f_p = ev.strain_sweep("pma", 0.0)[0]
    f_c = ev.strain_sweep("cma", 0.0)[0]
    found = float(np.min(_relerr(f_c, f_p)))
    return ClaimResult(
        "continuum_differs_zero_dT",
        "Sec 4, Fig 5b",
        "The CMA and the PMA differ at zero thermal load (effective-medium moduli).",
        "min over ε of |F_CMA/F_PMA − 1| at ΔT = 0",
        found,
        0.01,
        "found > 1% at every strain",
        found > 0.01,
    )


def _heat_agreement(ev: Evidence, model: str) -> float:
    loads = ev.loads
    dts = loads.thermal_loads[loads.thermal_loads > 0.0]
    errs = [
        _relerr(ev.load_sweep(model, eps, dts)[1], ev.load_sweep("pma", eps, dts)[1])
        for eps in (loads.low_strain, loads.high_strain)
    ]
    dt = loads.low_thermal_load
    errs.append(
        _relerr(
            ev.strain_sweep(model, dt)[1],
            ev.strain_sweep("pma", dt)[1],
        )
    )
    return float(max(np.max(e) for e in errs))


def heat_agreement(ev: Evidence) -> ClaimResult:
    """Figs 6a,b and 7a: good agreement of heat between particle and continuum scales."""
    found = _heat_agreement(ev, "icma")
    return ClaimResult(
        "heat_agreement_figs_6_7a",
        "Figs 6a,b, 7a",
        "Particle-scale and continuum-scale (Improved-CMA) heat flows agree well in "
        "Figs 6a, 6b and 7a.",
        "max |Q_ICMA/Q_PMA − 1| over the three sweeps",
        found,
        0.05,
        "found ≤ 5%",
        found <= 0.05,
    )


def _fig7b_heat_error(ev: Evidence) -> float:
    dt = ev.loads.high_thermal_load
    return float(np.max(_relerr(ev.strain_sweep("icma", dt)[1], ev.strain_sweep("pma", dt)[1])))


def icma_heat_within_6pct(ev: Evidence) -> ClaimResult:
    """Fig 7b read as a bound: the Improved-CMA and PMA heat flux differ by at most 6%."""
    dt = ev.loads.high_thermal_load
    found = _fig7b_heat_error(ev)
    return ClaimResult(
        "icma_pma_heat_max_6pct",
        "Fig 7b",
        f"At ΔT = {dt:g} K the maximum difference between the Improved-CMA and the PMA "
        "heat flux over the strain sweep is 6% (read as: at most 6%).",
        "max over ε of |Q_ICMA/Q_PMA − 1|",
        found,
        0.06,
        "found ≤ 6%",
        found <= 0.06,
    )


def icma_heat_is_6pct(ev: Evidence) -> ClaimResult:
    """Fig 7b read as a value: the maximum difference is 6% (to a whole percent)."""
    dt = ev.loads.high_thermal_load
    found = _fig7b_heat_error(ev)
    return ClaimResult(
        "icma_pma_heat_is_6pct",
        "Fig 7b",
        f"At ΔT = {dt:g} K the maximum difference between the Improved-CMA and the PMA "
        "heat flux over the strain sweep is 6% (read as: equals 6%).",
        "max over ε of |Q_ICMA/Q_PMA − 1|",
        found,
        0.06,
        "5.5% ≤ found < 6.5% (6% to a whole percent)",
        0.055 <= found < 0.065,
    )


def _map_validity(ev: Evidence) -> list[dict[str, object]]:
    lo = ev.loads
    return [ev.validity(float(e), float(t)) for e in lo.map_strains for t in lo.map_thermal_loads]


def elastic_share_of_map(ev: Evidence) -> ClaimResult:
    """Sec 2.1 (Hertz, Eq 10): share of the Fig 2/3 map where every contact is elastic."""
    blocks = _map_validity(ev)
    share = float(np.mean([b["elastic"] for b in blocks]))
    worst = max(float(b["max_pressure_to_yield_ratio"]) for b in blocks)
    least = min(float(b["max_pressure_to_yield_ratio"]) for b in blocks)
    return ClaimResult(
        "elastic_share_of_map",
        "Sec 2.1 (Hertz contacts)",
        "The particles deform elastically (Hertz) over the map of Figs 2 and 3.",
        "share of the Fig 2/3 grid with every contact's p0 = 3F/(2πa²) below "
        f"p_y = 1.6 σ_y(T); max p0/p_y ranges {least:.3g}–{worst:.3g}",
        share,
        1.0,
        "reported, not judged: holds only if found = 1",
        share == 1.0,
    )


def _limit_share(ev: Evidence, key: str, flag: str, claim: str, what: str) -> ClaimResult:
    blocks = _map_validity(ev)
    share = float(np.mean([b[flag] for b in blocks]))
    values = [float(b[key]) for b in blocks]  # type: ignore[arg-type]
    return ClaimResult(
        claim,
        "Sec 2.1 (Eqs 9, 10)",
        f"The contacts stay in the range of the model ({what} ≤ 0.1) over the map of Figs 2 and 3.",
        f"share of the Fig 2/3 grid with every contact's {what} ≤ 0.1; the largest ranges "
        f"{min(values):.3g}–{max(values):.3g}",
        share,
        1.0,
        "reported, not judged: holds only if found = 1",
        share == 1.0,
    )


def small_contact_share_of_map(ev: Evidence) -> ClaimResult:
    """Eq 9 (Hertz assumes a ≪ R): share of the Fig 2/3 map with every a/R ≤ 0.1."""
    return _limit_share(
        ev, "max_contact_radius_ratio", "small_contact", "small_contact_share_of_map", "a/R"
    )


def low_biot_share_of_map(ev: Evidence) -> ClaimResult:
    """Eq 10 (lumped particles): share of the Fig 2/3 map with every Bi ≤ 0.1."""
    return _limit_share(
        ev, "biot_number", "low_biot", "low_biot_share_of_map", "Biot number Bi = 2a/(πR)"
    )


def _displacement_error(ev: Evidence, model: str, eps: float, dt: float, *, node: bool) -> float:
    """Largest displacement error of ``model`` against the PMA at one load.

    ``node=True``: max_m |u_m − u_PMA,m|/|u_PMA,m| (per particle); otherwise
    max_m |u_m − u_PMA,m| / max_m |u_PMA,m| (relative to the profile, as Fig 8 shows it).
    """
    u_m = ev.solve(model, eps, dt).displacements_m
    u_p = ev.solve("pma", eps, dt).displacements_m
    scale = np.abs(u_p) if node else np.max(np.abs(u_p))
    return float(np.max(np.abs(u_m - u_p) / scale))


def cma_position_40pct(ev: Evidence) -> ClaimResult:
    """Sec 4: CMA vs PMA nodal positions differ by up to ~40% at high ΔT and low ε."""
    loads = ev.loads
    eps, dt = loads.low_strain, loads.high_thermal_load
    found = _displacement_error(ev, "cma", eps, dt, node=True)
    return ClaimResult(
        "cma_pma_position_up_to_40pct",
        "Sec 4 (from ref. 39)",
        "Under high thermal and low mechanical load the CMA nodal position differs from "
        "the PMA particle position by up to about 40%.",
        f"max over particles of |u_CMA − u_PMA|/|u_PMA| at ε = {eps:g}, ΔT = {dt:g} K",
        found,
        0.40,
        "30% ≤ found ≤ 50%",
        0.30 <= found <= 0.50,
    )


def icma_displacement_better(ev: Evidence) -> ClaimResult:
    """Fig 8: α̃ significantly improves the displacement of the individual particles."""
    loads = ev.loads
    dt = loads.high_thermal_load
    strains = (loads.low_strain, loads.high_strain)
    err_i = max(_displacement_error(ev, "icma", e, dt, node=False) for e in strains)
    err_c = max(_displacement_error(ev, "cma", e, dt, node=False) for e in strains)
    return ClaimResult(
        "icma_displacement_better",
        "Fig 8a,b",
        f"At ΔT = {dt:g} K the Improved-CMA predicts the particle displacements "
        "significantly better than the CMA.",
        "max over both strains of max |u_ICMA − u_PMA| / max |u_PMA| (the profile's "
        "scale, as Fig 8 shows it; compared to the CMA's)",
        err_i,
        err_c,
        "found ≤ ½ compared_to",
        err_i <= 0.5 * err_c,
    )


def _discrepancy_corner(ev: Evidence, quantity: str) -> ClaimResult:
    loads = ev.loads
    table = ev.map_ratio(quantity)
    dev = (table["ratio"] - 1.0).abs()
    worst = table.loc[dev.idxmax()]
    corner = bool(
        worst["delta_T_K"] >= 0.5 * loads.map_thermal_loads.max()
        and worst["strain"] <= 0.5 * loads.map_strains.max()
    )
    name = "force" if quantity == "force" else "heat flow"
    return ClaimResult(
        f"discrepancy_{quantity}_high_dT_low_eps",
        "Fig 2" if quantity == "force" else "Fig 3",
        f"The CMA/PMA {name} discrepancy is largest at high thermal and low mechanical load.",
        f"largest |{quantity} CMA/PMA − 1| on the Fig {2 if quantity == 'force' else 3} grid, "
        f"found at ε = {worst['strain']:g}, ΔT = {worst['delta_T_K']:g} K",
        float(dev.max()),
        float("nan"),
        "largest deviation at ΔT ≥ ½ ΔT_max and ε ≤ ½ ε_max",
        corner,
    )


def discrepancy_force_corner(ev: Evidence) -> ClaimResult:
    """Fig 2: the force discrepancy is largest at high ΔT and low ε."""
    return _discrepancy_corner(ev, "force")


def discrepancy_heat_corner(ev: Evidence) -> ClaimResult:
    """Fig 3: the heat discrepancy is largest at high ΔT and low ε."""
    return _discrepancy_corner(ev, "heat")


def eq26_reduces_to_eq16(ev: Evidence) -> ClaimResult:
    """Sec 3: without thermal load (T1 = T2 = T_ref) Eq 26 reduces to Eq 16.

    The Improved-CMA stress is the column solution (Eq 26 under the printed readings,
    its general form under the others), compared with Eq 16 under the same readings.
    """
    setup, loads = ev.setup, ev.loads
    t = setup.t_ref
    col = icma_column(loads.strains, t, t, t, setup.material, setup.initial_length, setup.readings)
    s16 = cma_stress_eq16(loads.strains, t, t, t, setup.material, setup.readings)
    found = float(np.max(_relerr(col.stress(), s16)))
    return ClaimResult(
        "eq26_to_eq16",
        "Sec 3",
        "Without thermal load the Improved-CMA stress, Eq 26, approaches the conventional "
        "CMA stress, Eq 16.",
        "max over ε of |σ_ICMA/σ_Eq16 − 1| at T1 = T2 = T_ref",
        found,
        1e-9,
        "found < 1e-9",
        found < 1e-9,
    )


CLAIMS: tuple[Callable[[Evidence], ClaimResult], ...] = (
    eq22_vs_eq23,
    eq26_reduces_to_eq16,
    discrepancy_force_corner,
    discrepancy_heat_corner,
    icma_overlaps_cma_low_load,
    icma_overlaps_cma_low_load_local,
    icma_force_better_high_load,
    icma_force_improves_fig5a,
    icma_force_closer_pointwise_low_strain,
    icma_force_closer_pointwise_high_strain,
    continuum_differs_zero_load,
    heat_agreement,
    icma_heat_within_6pct,
    icma_heat_is_6pct,
    cma_position_40pct,
    icma_displacement_better,
    elastic_share_of_map,
    small_contact_share_of_map,
    low_biot_share_of_map,
)


CLAIMS_MEMO = dict[tuple[object, ...], ModelResult]


def paper_setup(setup: Setup) -> Setup:
    """``setup`` with the paper's N = 10 spheres per column (everything else kept)."""
    if setup.n_particles == PAPER_N:
        return setup
    return replace(setup, n_particles=PAPER_N)


def claims_table(
    setup: Setup,
    loads: ClaimLoads,
    memo: CLAIMS_MEMO | None = None,
    *,
    paper_case: bool = True,
) -> pd.DataFrame:
    """Every claim checked under the setup's readings, one row each.

    With ``paper_case`` (default) the claims are judged on the paper's N = 10 whatever
    ``setup.n_particles`` is; otherwise on the setup's N, and ``judged_on`` says so.
    ``memo`` shares model solutions between calls (see ``Evidence``).
    """
    judged = paper_setup(setup) if paper_case else setup
    n = judged.n_particles
    where = f"paper case (N = {n})" if n == PAPER_N else f"config case (N = {n}), not the paper's"
    ev = Evidence(judged, loads, memo)
    conditions = {
        "material": judged.material.name,
        "n_particles": n,
        "wall": judged.readings.wall,
        "readings": readings_label(judged.readings),
        "judged_on": where,
    }
    return pd.DataFrame([{**vars(check(ev)), **conditions} for check in CLAIMS])


def claims_by_readings(
    setup: Setup,
    loads: ClaimLoads,
    base: pd.DataFrame | None = None,
    *,
    paper_case: bool = True,
    memo: CLAIMS_MEMO | None = None,
) -> pd.DataFrame:
    """Every claim under the base readings and under each alternative reading.

    Columns: reading (``default`` or ``field=value``), claim, found, holds, and
    ``verdict_changed`` (holds differs from the base readings' verdict). ``base`` is
    ``claims_table(setup, loads)`` if already computed; pass the ``memo`` it was computed
    with, so that alternatives sharing the PMA's readings reuse its solutions.
    """
    memo = {} if memo is None else memo
    if base is None:
        base = claims_table(setup, loads, memo, paper_case=paper_case)
    frames = [base.assign(reading="default")]
    for label, readings in alternatives(setup.readings):
        table = claims_table(setup.with_readings(readings), loads, memo, paper_case=paper_case)
        frames.append(table.assign(reading=label))
    table = pd.concat(frames, ignore_index=True)[["reading", "claim", "found", "holds"]]
    verdict = dict(zip(base["claim"], base["holds"], strict=True))
    table["verdict_changed"] = table["holds"] != table["claim"].map(verdict)
    return table


def verdict_matrix_markdown(by_readings: pd.DataFrame) -> str:
    """A Markdown table: claims as rows, readings as columns, ✓/✗ with the number found."""
    readings = list(dict.fromkeys(by_readings["reading"]))
    claims = list(dict.fromkeys(by_readings["claim"]))
    cell = {
        (r.reading, r.claim): f"{'✓' if r.holds else '✗'} {r.found:.3g}"
        + (" (changed)" if r.verdict_changed else "")
        for r in by_readings.itertuples()
    }
    lines = [
        "| claim | " + " | ".join(readings) + " |",
        "|---|" + "---|" * len(readings),
    ]
    lines += [f"| {c} | " + " | ".join(cell[(r, c)] for r in readings) + " |" for c in claims]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- random beds

#: Within how much the simple-cubic α̃ must predict the random bed's β (relative).
RANDOM_BETA_TOLERANCE = 0.10
#: Within how much the random bed's constructed α̃ must equal Eq 22 (relative).
RANDOM_ALPHA_TILDE_TOLERANCE = 0.10
#: The calibration: the chain's measured α̃ against Eq 22 (relative).
SC_CALIBRATION_TOLERANCE = 1e-6


def _eq22_claim(
    claim: str,
    statement: str,
    measure: str,
    part: pd.DataFrame,
    column: str,
    tol: float,
    n: int,
    where: str,
) -> dict[str, object]:
    """A claim row: ``part[column]`` within ``tol`` (relative) of the row's Eq 22 α̃ at
    every row; ``found`` the signed miss of the largest, ``compared_to`` Eq 22's α̃/α there."""
    rel = part[column] / part["alpha_tilde_eq22_per_K"] - 1.0
    worst = int(np.argmax(np.abs(rel.to_numpy())))
    return {
        "claim": claim,
        "source": "issue 10; Eq 22",
        "statement": statement,
        "measure": measure,
        "found": float(rel.iloc[worst]),
        "compared_to": float(
            part["alpha_tilde_eq22_per_K"].iloc[worst] / part["expansion_per_K"].iloc[worst]
        ),
        "criterion": f"|found| <= {tol:g} at every state",
        "holds": bool(np.all(np.abs(rel) <= tol)),
        "n_particles": n,
        "judged_on": where,
    }


def random_bed_claims(table: pd.DataFrame, dem_rtol: float = DEM_RTOL) -> pd.DataFrame:
    """Does the simple-cubic α̃ hold in a random consolidated bed? One row per claim and n.

    From ``results/tables/effective_properties.csv`` (``analysis.report.random_beds``):
    ``sc_calibration`` (the chain's α̃ by the construction equals Eq 22, largest relative
    difference over the states ≤ 1e-6); per size n, ``sc_alpha_tilde_predicts_random_beta``
    (the largest relative miss |⟨β⟩/α̃_Eq22 − 1| over the states of the seed mean ⟨β⟩,
    within ``RANDOM_BETA_TOLERANCE``) and ``random_alpha_tilde_is_eq22`` (the same for the
    seed mean of the random bed's own α̃ by the construction, within
    ``RANDOM_ALPHA_TILDE_TOLERANCE``). ``compared_to`` is the Eq 22 α̃/α at the state of
    the largest miss, ``found`` the signed relative difference there. ``judged_on`` names
    the states beyond the elastic limit (the table's ``elastic``, ``max_pressure_to_yield_ratio``).
    These are judged on the network solver's rows; per DEM engine with rows,
    ``<engine>_equals_network`` (the largest ``network_deviation`` of its rows, within
    ``dem_rtol``; the rows whose paths fork named) and, where rows were checked state by
    state (``random.dem.compare: states``), ``<engine>_states_are_network_states`` (the
    largest ``state_deviation``, within ``STATE_RTOL``). Per n, ``sticking_friction_moves_beta``: the mean over the (seed, σ)
    packings of the sticking limit's pushed-wall β over the frictionless tangent β
    (``sticking_beta_ratio``) off 1 by more than ``FRICTION_EFFECT``.
    """
    rows: list[dict[str, object]] = []
    dem = dem_rows(table)
    table = network_rows(table)

    def limit(part: pd.DataFrame) -> str:
        """``judged_on``'s note on states beyond the elastic limit (``elastic`` false)."""
        plastic = part[part["elastic"].eq(False)]
        if plastic.empty:
            return ""
        worst = plastic["max_pressure_to_yield_ratio"].max()
        return f"; {len(plastic)} of {len(part)} states beyond the elastic limit (p0/p_y up to {worst:.3g})"

    def forks(part: pd.DataFrame) -> str:
        """``judged_on``'s note on rows whose path forks from the solver's (``path_fork``)."""
        forked = part["path_fork"].fillna("").astype(str)
        forked = forked[forked != ""]
        return f"; paths fork in {len(forked)}: {', '.join(forked)}" if len(forked) else ""

    def held(part: pd.DataFrame) -> str:
        """``judged_on``'s note on how the states held σ (``stress_hold``, RB8)."""
        holds = sorted(set(part["stress_hold"].dropna()))
        return f" (σ held by {' and '.join(holds)})" if holds else ""

    def rearranged(part: pd.DataFrame) -> str:
        """``judged_on``'s note on the rearranged states left out of the means."""
        count = int(part["rearranged"].eq(True).sum())
        return f"; {count} rearranged state(s) left out" if count else ""

    sc = converged(table[table["packing"] == "sc"])
    if not sc.empty:
        rel = sc["alpha_tilde_per_K"] / sc["alpha_tilde_eq22_per_K"] - 1.0
        worst = int(np.argmax(np.abs(rel.to_numpy())))
        rows.append(
            {
                "claim": "sc_calibration",
                "source": "Eqs 17-22; docs/random-packings.md",
                "statement": "The construction applied to the simple-cubic chain reproduces Eq 22",
                "measure": "max over states |α̃_chain/α̃_Eq22 − 1|",
                "found": float(abs(rel.iloc[worst])),
                "compared_to": float(
                    sc["alpha_tilde_eq22_per_K"].iloc[worst] / sc["expansion_per_K"].iloc[worst]
                ),
                "criterion": f"<= {SC_CALIBRATION_TOLERANCE:g}",
                "holds": bool(np.all(np.abs(rel) <= SC_CALIBRATION_TOLERANCE)),
                "n_particles": int(sc["n"].iloc[0]),
                "judged_on": (
                    f"simple-cubic chain, {len(sc)} states, network solver{held(sc)}{limit(sc)}"
                ),
            }
        )
    summary = random_summary(table)
    for n, group in summary.groupby("n"):
        beds = table[(table["packing"] == "random") & (table["n"] == n)]
        where = (
            f"random beds n = {n}, {seed_count(group['seeds'])} per state, "
            f"{len(group)} states, network solver{held(beds)}"
            + limit(converged(beds))
            + rearranged(beds)
        )
        for claim, column, tol, statement in (
            (
                "sc_alpha_tilde_predicts_random_beta",
                "beta_per_K_mean",
                RANDOM_BETA_TOLERANCE,
                "The simple-cubic α̃ (Eq 22) predicts the random bed's measured thermal "
                "expansion β at constant wall stress",
            ),
            (
                "random_alpha_tilde_is_eq22",
                "alpha_tilde_per_K_mean",
                RANDOM_ALPHA_TILDE_TOLERANCE,
                "α̃ of the random bed by the paper's construction (its own φ_s, Z, contact "
                "strains) equals the simple-cubic Eq 22",
            ),
        ):
            measure = f"signed ⟨{column.removesuffix('_mean')}⟩/α̃_Eq22 − 1 of the largest miss"
            statement = f"{statement} within {tol:.0%} at every state"
            rows.append(_eq22_claim(claim, statement, measure, group, column, tol, int(n), where))
        beds = beds.drop_duplicates(["seed", "stress_Pa"])
        ratios = beds["sticking_beta_ratio"].to_numpy(dtype=float)
        ratios = ratios[np.isfinite(ratios)]
        if ratios.size:
            known = beds.dropna(subset=["sticking_beta_ratio"])
            per_stress = ", ".join(
                f"{s / 1e6:g} MPa {v.mean():.3f} ± {v.std(ddof=1) if len(v) > 1 else 0.0:.3f}"
                for s, v in known.groupby("stress_Pa")["sticking_beta_ratio"]
            )
            found = float(np.mean(ratios)) - 1.0
            rows.append(
                {
                    "claim": "sticking_friction_moves_beta",
                    "source": "issue 10; docs/assumptions.md F5",
                    "statement": "Sticking contacts (the small-increment limit of Coulomb "
                    "friction) move the random bed's tangent β under a pushed wall by more "
                    f"than {FRICTION_EFFECT:.0%}",
                    "measure": "mean over (seed, σ) of β_sticking/β_frictionless − 1 at T_ref",
                    "found": found,
                    "compared_to": float("nan"),
                    "criterion": f"|found| > {FRICTION_EFFECT:g}",
                    "holds": bool(abs(found) > FRICTION_EFFECT),
                    "n_particles": int(n),
                    "judged_on": f"random beds n = {n}, {ratios.size} of {len(beds)} (seed, σ) "
                    "states (the others' frictionless state has no tangent), exact linear "
                    f"response of the network states; ratio per σ {per_stress}",
                }
            )
    for engine, part in dem.groupby("method"):
        ok = part[part["error"].fillna("") == ""]
        found = float(ok["network_deviation"].max()) if not ok.empty else float("nan")
        rows.append(
            {
                "claim": f"{engine}_equals_network",
                "source": "issue 10; docs/random-packings.md",
                "statement": f"{engine} measures the random beds' effective properties of the "
                "network solver (same packings, path and laws)",
                "measure": "max over rows and properties |x_DEM/x_network − 1|",
                "found": found,
                "compared_to": float("nan"),
                "criterion": f"<= {dem_rtol:g}",
                "holds": bool(found <= dem_rtol),
                "n_particles": int(part["n"].max()),
                "judged_on": f"{len(ok)} of {len(part)} states ({seed_count(part.groupby(['n', 'stress_Pa', 'temperature_K']).size())}), "
                f"conductance {', '.join(sorted(set(part['conductance_law'])))}{forks(ok)}",
            }
        )
        exact = ok["state_deviation"].dropna()
        if not exact.empty:  # random.dem.compare: states
            worst = float(exact.max())
            rows.append(
                {
                    "claim": f"{engine}_states_are_network_states",
                    "source": "issue 10; docs/assumptions.md RB14",
                    "statement": f"every steady state {engine} reaches in the random beds is a "
                    "steady state of the network model (re-solved from its final positions)",
                    "measure": "max over states |F_DEM/F_network − 1| (and the heat where the "
                    "walls differ in temperature)",
                    "found": worst,
                    "compared_to": float("nan"),
                    "criterion": f"<= {STATE_RTOL:g}",
                    "holds": bool(worst <= STATE_RTOL),
                    "n_particles": int(part["n"].max()),
                    "judged_on": f"every engine state of {exact.size} of {len(part)} rows "
                    "(dem_states stops at a miss: this restates its gate with the number)",
                }
            )
    columns = [*ClaimResult.__dataclass_fields__]
    out = pd.DataFrame(rows)
    out["wall"], out["readings"] = "same", "default"
    out["material"] = ",".join(sorted(set(table["material"])))
    return out.reindex(columns=[*columns, "material"])


# --------------------------------------------------------------------------- friction

#: How much Coulomb friction must move a property (relative) for the claim that it does.
FRICTION_EFFECT = 0.10
#: Largest miss of a frictional row's ratios from the sticking limit's: the study's finite
#: increments (1 K, 1e-5) bend the response by ≈ 1e-3 (measured, docs/assumptions.md F5),
#: one contact that slides moves it by more.
STICKING_RTOL = 0.01


def _largest_within(
    claim: str,
    source: str,
    statement: str,
    measure: str,
    part: pd.DataFrame,
    column: str,
    tol: float,
    rows_are: str,
) -> dict[str, object]:
    """The claim that the largest ``column`` of ``part``'s rows is within ``tol``; rows
    without a value are named in ``judged_on`` (none with one: ``found`` NaN, not held)."""
    values = part[column].to_numpy(dtype=float)
    known = values[np.isfinite(values)]
    found = float(known.max()) if known.size else float("nan")
    missing = values.size - known.size
    note = f"; {missing} without a value" if missing else ""
    return {
        "claim": claim,
        "source": f"issue 10; {source}",
        "statement": statement,
        "measure": measure,
        "found": found,
        "compared_to": float("nan"),
        "criterion": f"<= {tol:g}",
        "holds": bool(found <= tol),
        "n_particles": int(part["n"].max()),
        "judged_on": f"{len(part)} state(s), {rows_are}{note}",
    }


def friction_claims(table: pd.DataFrame, rtol: float = DEM_RTOL) -> pd.DataFrame:
    """How friction moves the random bed's response, from ``results/tables/friction_effect.csv``
    (``analysis.report.friction``; DEM only, no exact reference for μ > 0).

    ``friction_moves_beta`` and ``friction_moves_thermal_stress``: the mean over the
    frictional rows of the tangent β's and of (∂σ/∂T)_L's ratio to the frictionless row, off 1
    by more than ``FRICTION_EFFECT`` (``found`` the signed mean ratio − 1, ``judged_on`` the
    rows and their standard deviation); ``frictional_<engine>_is_sticking_limit``: the
    frictional rows' largest ``sticking_deviation`` within ``STICKING_RTOL`` (rows without a
    sticking limit counted apart); ``sc_alpha_tilde_predicts_frictional_beta``: the
    largest miss of the frictional tangent β from Eq 22 within ``RANDOM_BETA_TOLERANCE``;
    ``frictionless_<engine>_equals_network``: the μ = 0 rows' largest ``network_deviation``
    within ``rtol``. Empty when the table has no frictional rows.
    """
    frictional = frictional_rows(table)
    if frictional.empty:
        return pd.DataFrame(columns=[*ClaimResult.__dataclass_fields__, "material"])
    mu = ", ".join(f"{m:g}" for m in sorted(set(frictional["friction"])))
    engines = ", ".join(sorted(set(frictional["method"])))
    where = (
        f"{len(frictional)} random bed state(s) (n = "
        f"{', '.join(str(n) for n in sorted(set(frictional['n'])))}, seeds "
        f"{', '.join(str(s) for s in sorted(set(frictional['seed'])))}), {engines}, μ = {mu}, "
        "DEM only"
    )
    n_max = int(frictional["n"].max())
    rows: list[dict[str, object]] = []
    for claim, column, what in (
        ("friction_moves_beta", "tangent_beta_ratio", "tangent β = (∂σ/∂T)_L/(∂σ/∂ε)_T"),
        ("friction_moves_thermal_stress", "thermal_stress_ratio", "thermal stress (∂σ/∂T)_L"),
    ):
        ratios = frictional[column].to_numpy(dtype=float)
        spread = f"; ratio std {np.std(ratios, ddof=1):.3g}" if ratios.size > 1 else ""
        found = float(np.mean(ratios)) - 1.0
        rows.append(
            {
                "claim": claim,
                "source": "issue 10; docs/random-packings.md",
                "statement": f"Coulomb friction (μ = {mu}) moves the random bed's {what} by "
                f"more than {FRICTION_EFFECT:.0%}",
                "measure": "mean over states of x_μ/x_0 − 1",
                "found": found,
                "compared_to": float("nan"),
                "criterion": f"|found| > {FRICTION_EFFECT:g}",
                "holds": bool(abs(found) > FRICTION_EFFECT),
                "n_particles": n_max,
                "judged_on": f"{where}{spread}",
            }
        )
    rows.append(
        _eq22_claim(
            "sc_alpha_tilde_predicts_frictional_beta",
            "The simple-cubic α̃ (Eq 22) predicts the frictional random bed's tangent β within "
            f"{RANDOM_BETA_TOLERANCE:.0%} at every state",
            "signed β_μ/α̃_Eq22 − 1 of the largest miss",
            frictional,
            "tangent_beta_per_K",
            RANDOM_BETA_TOLERANCE,
            n_max,
            where,
        )
    )
    for engine, part in frictional.groupby("method"):
        rows.append(
            _largest_within(
                f"frictional_{engine}_is_sticking_limit",
                "docs/assumptions.md F5",
                f"{engine} with friction ends at the sticking limit's response (no contact "
                "slides over the study's increments)",
                "max over rows and properties of |ratio_DEM/ratio_sticking − 1|",
                part,
                "sticking_deviation",
                STICKING_RTOL,
                f"μ = {mu}",
            )
        )
    frictionless = table[table["friction"].eq(0.0)]
    for engine, part in frictionless.groupby("method"):
        rows.append(
            _largest_within(
                f"frictionless_{engine}_equals_network",
                "docs/assumptions.md F4",
                f"{engine} without friction reaches the network solver's fixed-gap states of "
                "the friction study",
                "max over rows of the three properties' |x_DEM/x_network − 1|",
                part,
                "network_deviation",
                rtol,
                "μ = 0",
            )
        )
    out = pd.DataFrame(rows)
    out["wall"], out["readings"] = "same", "default"
    out["material"] = ",".join(sorted(set(table["material"])))
    return out.reindex(columns=[*ClaimResult.__dataclass_fields__, "material"])
