"""Bulk material properties of the particles (SI units)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.validation import ParameterError, finite, in_open_interval, positive


@dataclass(frozen=True)
class Material:
    """An isotropic, linear thermo-elastic solid.

    Attributes:
        name: short identifier (letters, digits, ``-``, ``_``).
        youngs_modulus: E [Pa], > 0.
        poisson_ratio: ν [-], in (−1, 0.5).
        conductivity: k [W/(m K)], > 0.
        expansion: linear thermal expansion coefficient α [1/K], finite.
        density: ρ [kg/m³], > 0 (engines only: the steady state does not depend on it).
        heat_capacity: specific heat c_p [J/(kg K)], > 0 (engines only).
    """

    name: str
    youngs_modulus: float
    poisson_ratio: float
    conductivity: float
    expansion: float
    density: float = 8000.0
    heat_capacity: float = 500.0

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
        object.__setattr__(self, "density", positive("density", self.density))
        object.__setattr__(self, "heat_capacity", positive("heat_capacity", self.heat_capacity))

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

    The PMA, the network solver and the DEM numerics evaluate it here; the engine inputs
    render the same law with ``thermal_radius_expression``.
    """
    return np.asarray(r_ref, dtype=float) * (
        1.0 + np.asarray(alpha, dtype=float) * (np.asarray(t, dtype=float) - t_ref)
    )


def thermal_radius_expression(r_ref: str, alpha: str, temperature: str, t_ref: str) -> str:
    """``thermal_radius`` as engine-variable text, e.g. ``d_rref*(1.0+d_alpha*(c_temp-300.0))``.

    The operands are engine variable names built in code or numbers already validated by
    the engine input writer; the text is the same for LAMMPS and LIGGGHTS variables.
    """
    return f"{r_ref}*(1.0+{alpha}*({temperature}-{t_ref}))"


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
)

MATERIALS: dict[str, Material] = {STAINLESS_304.name: STAINLESS_304}


def get_material(name: str) -> Material:
    """Look up a preset material by name."""
    try:
        return MATERIALS[name]
    except KeyError:
        raise ParameterError(
            f"unknown material {name!r}; allowed: {', '.join(sorted(MATERIALS))}"
        ) from None
