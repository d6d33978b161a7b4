"""Improved-CMA: the continuum column with the effective expansion α̃ (Eqs 24–26)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.materials import Material
from analysis.models.continuum import Column, column, mean_cbrt_inverse
from analysis.models.effective_medium import packing_fraction
from analysis.readings import DEFAULT_READINGS, Readings
from analysis.validation import ParameterError

FloatArray = NDArray[np.float64]


def _require_printed_readings(readings: Readings) -> None:
    """Eqs 25–26 are printed for (λ̃ + 2μ̃), α̃ (T − T_ref) in Eq 18 and α̃ from Eq 22."""
    for name in ("modulus", "eq18_temperature", "alpha_tilde"):
        if getattr(readings, name) != getattr(DEFAULT_READINGS, name):
            raise ParameterError(
                f"Eqs 25-26 are printed for {name}={getattr(DEFAULT_READINGS, name)!r}, got "
                f"{getattr(readings, name)!r}; use icma_column for other readings"
            )


def icma_stress_eq26(
    strain: ArrayLike,
    t1: ArrayLike,
    t2: ArrayLike,
    t_ref: ArrayLike,
    material: Material,
    readings: Readings = DEFAULT_READINGS,
) -> FloatArray:
    """Eq 26: σ^{2/3} = αΔT/(10π) (C_n φ_s Z (6π)^{1/2})^{2/3} [α(T̄ − T_ref) + ε]_+ / D,

    D = [1 + α(T2 − T_ref)]^{2/3} − [1 + α(T1 − T_ref)]^{2/3}. Eq 26 is 0/0 at ΔT = 0;
    writing αΔT/D = (3/2)(1 + αt₁)^{1/3}/g(y) with y = αΔT/(1 + αt₁) and
    g(y) = [(1 + y)^{2/3} − 1]/((2/3)y) removes the singularity (g(0) = 1). Only the
    default readings' form is printed; ``icma_column`` covers the others, and asking Eq 26
    for another modulus, Eq 18 or α̃ reading is an error rather than a silent default.
    """
    _require_printed_readings(readings)
    a = material.expansion
    eps = np.asarray(strain, dtype=float)
    t1 = np.asarray(t1, dtype=float) - np.asarray(t_ref, dtype=float)
    t2 = np.asarray(t2, dtype=float) - np.asarray(t_ref, dtype=float)
    base = 1.0 + a * t1
    alpha_dt_over_d = 1.5 * np.cbrt(base) / mean_cbrt_inverse(a * (t2 - t1) / base)
    phi = packing_fraction(eps, readings.packing_fraction)
    scale = (material.normal_stiffness * phi * readings.coordination * np.sqrt(6 * np.pi)) ** (
        2 / 3
    )
    bracket = np.maximum(a * 0.5 * (t1 + t2) + eps, 0.0)
    return (alpha_dt_over_d / (10.0 * np.pi) * scale * bracket) ** 1.5


def icma_displacement_eq25(
    x: ArrayLike,
    strain: ArrayLike,
    t1: ArrayLike,
    t2: ArrayLike,
    t_ref: ArrayLike,
    material: Material,
    initial_length: float,
    readings: Readings = DEFAULT_READINGS,
) -> FloatArray:
    """Eq 25: u(x) = αx[ΔT x/(2L_i) + (T1 − T_ref)] − 10πL_i B/(αΔT) {[1 + αt(x)]^{2/3} − [1 + αt₁]^{2/3}}.

    B = [σ/(C_n φ_s Z (6π)^{1/2})]^{2/3} with σ from Eq 26, t(x) = T(x) − T_ref from Eq 24.
    The brace over αΔT is evaluated as (2/3)(x/L_i)(1 + αt₁)^{-1/3} g(y_x), exact at ΔT = 0.
    """
    _require_printed_readings(readings)
    a = material.expansion
    x = np.asarray(x, dtype=float)
    t1c = np.asarray(t1, dtype=float) - np.asarray(t_ref, dtype=float)
    dt = np.asarray(t2, dtype=float) - np.asarray(t1, dtype=float)
    sigma = icma_stress_eq26(strain, t1, t2, t_ref, material, readings)
    phi = packing_fraction(np.asarray(strain, dtype=float), readings.packing_fraction)
    b = (
        sigma / (material.normal_stiffness * phi * readings.coordination * np.sqrt(6 * np.pi))
    ) ** (2 / 3)
    base = 1.0 + a * t1c
    brace_over_adt = (
        2.0
        / 3.0
        * x
        / initial_length
        * base ** (-1.0 / 3.0)
        * mean_cbrt_inverse(a * dt * x / initial_length / base)
    )
    return a * x * (dt * x / (2.0 * initial_length) + t1c) - 10.0 * np.pi * initial_length * b * (
        brace_over_adt
    )


def icma_column(
    strain: ArrayLike,
    t1: ArrayLike,
    t2: ArrayLike,
    t_ref: ArrayLike,
    material: Material,
    initial_length: float,
    readings: Readings = DEFAULT_READINGS,
) -> Column:
    """The Improved-CMA column under any readings (α̃ by Eq 22 or Eq 23)."""
    return column(strain, t1, t2, t_ref, material, readings, readings.alpha_tilde, initial_length)
