"""Conventional continuum model (CMA): effective moduli and conductivity, bulk α (Eqs 11–16)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.materials import Material
from analysis.models.continuum import Column, column
from analysis.models.effective_medium import packing_fraction
from analysis.readings import DEFAULT_READINGS, Readings

FloatArray = NDArray[np.float64]


def cma_stress_eq16(
    strain: ArrayLike,
    t1: ArrayLike,
    t2: ArrayLike,
    t_ref: ArrayLike,
    material: Material,
    readings: Readings = DEFAULT_READINGS,
) -> FloatArray:
    """Eq 16: σ = φ_s Z C_n (3/(32π²))^{1/2} [r ε + α((T2 + T1)/2 − T_ref)]_+^{3/2}.

    r = 3/5 under the (λ + 2μ) reading (default) or 2/5 under (λ + μ).
    """
    eps = np.asarray(strain, dtype=float)
    phi = packing_fraction(eps, readings.packing_fraction)
    t_mean = 0.5 * (np.asarray(t1, dtype=float) + np.asarray(t2, dtype=float))
    bracket = readings.strain_ratio * eps + material.expansion * (t_mean - np.asarray(t_ref))
    return (
        phi
        * readings.coordination
        * material.normal_stiffness
        * np.sqrt(3.0 / (32.0 * np.pi**2))
        * np.maximum(bracket, 0.0) ** 1.5
    )


def cma_column(
    strain: ArrayLike,
    t1: ArrayLike,
    t2: ArrayLike,
    t_ref: ArrayLike,
    material: Material,
    initial_length: float,
    readings: Readings = DEFAULT_READINGS,
) -> Column:
    """The CMA column: stress (Eq 16), heat flux (Eq 15), T(x) and u(x) = −∫ε dx."""
    return column(strain, t1, t2, t_ref, material, readings, "bulk", initial_length)
