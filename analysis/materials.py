"""Bulk material properties of the particles (SI units)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.properties import (
    EN1993_1_2,
    PropertyTable,
    stainless_304_tables,
    thermal_strain_expression,
)
from analysis.validation import ParameterError, finite, in_open_interval, positive, real

#: The temperature-dependent properties a ``Material`` may tabulate, by field name.
TABLE_FIELDS: tuple[str, ...] = (
    "conductivity_table",
    "thermal_strain_table",
    "youngs_modulus_table",
    "poisson_ratio_table",
    "yield_strength_table",
)


#: Largest |α| [1/K] of a material (solids lie below 3e-4 1/K).
MAX_EXPANSION_PER_K = 1e-3


@dataclass(frozen=True)
class Material:
    """An isotropic, linear thermo-elastic solid, optionally with tabulated T-dependence.

    The scalar properties are the constant-property values: the CMA, the Improved-CMA and
    the engines' per-type coefficients use them, and so does every solver for a property
    that has no table. A table (``analysis.properties.PropertyTable``) replaces its
    scalar wherever the solver evaluates properties at a temperature (the PMA).

    Attributes:
        name: short identifier (letters, digits, ``-``, ``_``).
        youngs_modulus: E [Pa], > 0.
        poisson_ratio: ν [-], in (−1, 0.5).
        conductivity: k [W/(m K)], > 0.
        expansion: linear thermal expansion coefficient α [1/K], |α| ≤ ``MAX_EXPANSION_PER_K``.
        density: ρ [kg/m³], > 0 (engines only: the steady state does not depend on it).
        heat_capacity: specific heat c_p [J/(kg K)], > 0 (engines only).
        yield_strength: σ_y [Pa], > 0; ``inf`` (default) for a solid that never yields.
        conductivity_table: k(T) [W/(m K)], values > 0.
        thermal_strain_table: ε_th(T) [-], linear interpolation, increasing with T
            (the mean coefficient from the source's reference T_0 times T − T_0).
        youngs_modulus_table: E(T) [Pa], values > 0.
        poisson_ratio_table: ν(T) [-], values in (−1, 0.5).
        yield_strength_table: σ_y(T) [Pa], values > 0.
    """

    name: str
    youngs_modulus: float
    poisson_ratio: float
    conductivity: float
    expansion: float
    density: float = 8000.0
    heat_capacity: float = 500.0
    yield_strength: float = math.inf
    conductivity_table: PropertyTable | None = None
    thermal_strain_table: PropertyTable | None = None
    youngs_modulus_table: PropertyTable | None = None
    poisson_ratio_table: PropertyTable | None = None
    yield_strength_table: PropertyTable | None = None

    def __post_init__(self) -> None:
        if not self.name or not all(c.isalnum() or c in "-_" for c in self.name):
            raise ParameterError(
                f"material name must be non-empty letters, digits, '-' or '_', got {self.name!r}"
            )
        object.__setattr__(self, "youngs_modulus", positive("youngs_modulus", self.youngs_modulus))
        object.__setattr__(
            self, "poisson_ratio", in_open_interval("poisson_ratio", self.poisson_ratio, -1.0, 0.5)
        )
        object.__setattr__(self, "conductivity", positive("conductivity", self.conductivity))
        object.__setattr__(self, "expansion", finite("expansion", self.expansion))
        if abs(self.expansion) > MAX_EXPANSION_PER_K:
            raise ParameterError(
                f"material {self.name}: expansion must lie in [-{MAX_EXPANSION_PER_K:g}, "
                f"{MAX_EXPANSION_PER_K:g}] 1/K, got {self.expansion!r}"
            )
        object.__setattr__(self, "density", positive("density", self.density))
        object.__setattr__(self, "heat_capacity", positive("heat_capacity", self.heat_capacity))
        sigma_y = real("yield_strength", self.yield_strength)
        if not sigma_y > 0.0:
            raise ParameterError(f"yield_strength must be > 0 Pa (inf allowed), got {sigma_y!r}")
        object.__setattr__(self, "yield_strength", sigma_y)
        for field in TABLE_FIELDS:
            table = getattr(self, field)
            if table is not None and not isinstance(table, PropertyTable):
                raise ParameterError(f"{field} must be a PropertyTable or None, got {table!r}")
        self._check_table_values()

    def _check_table_values(self) -> None:
        """Every tabulated value inside its property's allowed range."""
        bounds = {
            "conductivity_table": (0.0, math.inf),
            "youngs_modulus_table": (0.0, math.inf),
            "yield_strength_table": (0.0, math.inf),
            "poisson_ratio_table": (-1.0, 0.5),
        }
        for field, (low, high) in bounds.items():
            table = getattr(self, field)
            if table is not None and not all(low < v < high for v in table.values):
                raise ParameterError(f"{field} values must lie in ({low:g}, {high:g})")
        strain = self.thermal_strain_table
        if strain is not None:
            if strain.interpolation != "linear":
                raise ParameterError(
                    "thermal_strain_table must use linear interpolation (the engines evaluate "
                    "the same piecewise-linear law)"
                )
            if not all(v > -1.0 for v in strain.values):
                raise ParameterError("thermal_strain_table values must be > -1")

    @property
    def temperature_dependent(self) -> bool:
        """True if any property is tabulated against temperature."""
        return any(getattr(self, f) is not None for f in TABLE_FIELDS)

    @property
    def temperature_range_K(self) -> tuple[float, float]:
        """(T_min, T_max) [K] inside every table; (0, inf) without tables."""
        ranges = [getattr(self, f).range_K for f in TABLE_FIELDS if getattr(self, f) is not None]
        if not ranges:
            return 0.0, math.inf
        return max(r[0] for r in ranges), min(r[1] for r in ranges)

    def check_temperatures(self, t: ArrayLike, what: str = "temperature") -> None:
        """Raise ``ParameterError`` unless every ``t`` lies inside ``temperature_range_K``."""
        lo, hi = self.temperature_range_K
        t = np.asarray(t, dtype=float)
        if t.size and not (np.all(t >= lo) and np.all(t <= hi)):
            raise ParameterError(
                f"{what} must lie in [{lo:g}, {hi:g}] K, the range of material {self.name}'s "
                f"property tables; got {float(np.min(t)):g} to {float(np.max(t)):g} K"
            )

    def _at(self, field: str, t: ArrayLike) -> NDArray:
        table = getattr(self, f"{field}_table")
        if table is None:
            return np.full(np.shape(t), getattr(self, field), dtype=float)
        return table(t)

    def conductivity_at(self, t: ArrayLike) -> NDArray:
        """k(T) [W/(m K)] at temperatures ``t`` [K] (the constant k without a table)."""
        return self._at("conductivity", t)

    def youngs_modulus_at(self, t: ArrayLike) -> NDArray:
        """E(T) [Pa] at temperatures ``t`` [K]."""
        return self._at("youngs_modulus", t)

    def poisson_ratio_at(self, t: ArrayLike) -> NDArray:
        """ν(T) [-] at temperatures ``t`` [K]."""
        return self._at("poisson_ratio", t)

    def yield_strength_at(self, t: ArrayLike) -> NDArray:
        """σ_y(T) [Pa] at temperatures ``t`` [K] (inf: never yields)."""
        return self._at("yield_strength", t)

    def thermal_strain(self, theta: ArrayLike, t_origin: float, t_ref: float) -> NDArray:
        """ε_th(T) − ε_th(T_ref) at T = t_origin + θ: the strain of the one R(T) law.

        Constant α: α (θ + t_origin − T_ref), the paper's R_ref[1 + α(T − T_ref)] (Sec 2.1)
        evaluated from offsets θ without cancellation. Tabulated: ε_th(T) − ε_th(T_ref), i.e.
        the paper's law with α read as the secant (mean) coefficient between T_ref and T,
        α_sec = [ε_th(T) − ε_th(T_ref)]/(T − T_ref); the instantaneous α(T) = dε_th/dT.
        """
        theta = np.asarray(theta, dtype=float)
        table = self.thermal_strain_table
        if table is None:
            return self.expansion * (theta + (t_origin - t_ref))
        return table(t_origin + theta) - table(np.asarray(t_ref, dtype=float))

    @property
    def plane_strain_modulus(self) -> float:
        """E/(1 − ν²) [Pa]: the modulus of one body in the Hertz reduced modulus, Eq 5."""
        return self.youngs_modulus / (1.0 - self.poisson_ratio**2)

    @property
    def normal_stiffness(self) -> float:
        """C_n = 4μ/(1 − ν) = 2E/(1 − ν²) [Pa], Eq 12."""
        return 2.0 * self.plane_strain_modulus

    @property
    def shear_modulus(self) -> float:
        """μ = E/(2(1 + ν)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


def thermal_radius(r_ref: ArrayLike, alpha: ArrayLike, t: ArrayLike, t_ref: ArrayLike) -> NDArray:
    """R = R_ref [1 + α (T − T_ref)] (paper, Section 2.1): the one R(T) law, vectorised.

    The PMA, the network solver and the DEM numerics evaluate it here (through
    ``material_radius`` for a tabulated thermal strain); the engine inputs render the same
    law with ``thermal_radius_expression``.
    """
    return np.asarray(r_ref, dtype=float) * (
        1.0 + np.asarray(alpha, dtype=float) * (np.asarray(t, dtype=float) - t_ref)
    )


def material_radius(
    material: Material, r_ref: ArrayLike, theta: ArrayLike, t_origin: float, t_ref: float
) -> NDArray:
    """R = R_ref [1 + ε_th(T) − ε_th(T_ref)] at T = t_origin + θ (``Material.thermal_strain``).

    For a constant α this is ``thermal_radius`` exactly; for a tabulated thermal strain it
    is the same law with the secant coefficient.
    """
    return np.asarray(r_ref, dtype=float) * (1.0 + material.thermal_strain(theta, t_origin, t_ref))


def thermal_radius_expression(
    r_ref: str,
    alpha: str,
    temperature: str,
    t_ref: str,
    *,
    strain_table: PropertyTable | None = None,
) -> str:
    """``thermal_radius`` as engine-variable text, e.g. ``d_rref*(1.0+d_alpha*(c_temp-300.0))``.

    The operands are engine variable names built in code or numbers already validated by
    the engine input writer; the text is the same for LAMMPS and LIGGGHTS variables. With a
    ``strain_table`` (a material's ``thermal_strain_table``) the law is
    R_ref [1 + ε_th(T) − ε_th(T_ref)] with the piecewise-linear ε_th written out by
    ``analysis.properties.thermal_strain_expression``; ``alpha`` is then unused.
    """
    if strain_table is None:
        return f"{r_ref}*(1.0+{alpha}*({temperature}-{t_ref}))"
    offset = float(strain_table(float(t_ref)))
    return f"{r_ref}*(1.0+{thermal_strain_expression(strain_table, temperature)}-({offset!r}))"


#: 304 stainless steel, the paper's material (Section 2.3). Density and heat capacity
#: are typical handbook values, used only to set engine time scales.
STAINLESS_304 = Material(
    name="304ss",
    youngs_modulus=193e9,
    poisson_ratio=0.29,
    conductivity=15.0,
    expansion=17.3e-6,
    density=8000.0,
    heat_capacity=500.0,
    yield_strength=215e6,
)

_TABLES_304 = stainless_304_tables()
#: 304 stainless steel with temperature-dependent k, thermal strain, E and σ_y
#: (EN 1993-1-2:2005 Annex C shapes, equal to the paper's values at 300 K; ν constant).
STAINLESS_304_T = dataclasses.replace(
    STAINLESS_304,
    name="304ss-t",
    conductivity_table=_TABLES_304["conductivity"],
    thermal_strain_table=_TABLES_304["thermal_strain"],
    youngs_modulus_table=_TABLES_304["youngs_modulus"],
    yield_strength_table=_TABLES_304["yield_strength"],
)

#: 304 stainless steel with only its thermal strain tabulated (k, E, ν constant): what the
#: DEM engines can represent (their radius update takes the table; moduli and
#: conductivities are per atom type), so DEM validates the tabulated R(T) law alone.
STAINLESS_304_ALPHA_T = dataclasses.replace(
    STAINLESS_304, name="304ss-alpha-t", thermal_strain_table=_TABLES_304["thermal_strain"]
)

MATERIALS: dict[str, Material] = {
    m.name: m for m in (STAINLESS_304, STAINLESS_304_T, STAINLESS_304_ALPHA_T)
}

#: Where the tabulated 304 data come from.
SOURCES: dict[str, str] = {STAINLESS_304_T.name: EN1993_1_2, STAINLESS_304_ALPHA_T.name: EN1993_1_2}


def get_material(name: str) -> Material:
    """Look up a preset material by name."""
    try:
        return MATERIALS[name]
    except KeyError:
        raise ParameterError(
            f"unknown material {name!r}; allowed: {', '.join(sorted(MATERIALS))}"
        ) from None
