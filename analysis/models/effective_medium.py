"""Effective-medium properties of a compacted bed of spheres (paper Eqs 12–15)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.readings import PACKING_FRACTIONS
from analysis.validation import choice

FloatArray = NDArray[np.float64]


def packing_fraction(strain: ArrayLike, reading: str = "printed") -> FloatArray:
    """Solid fraction φ_s of the compacted simple-cubic bed.

    ``printed``: φ_s = (π/6)(1 − ε), the text of Secs 2.3 and 3 read literally (default).
    ``compacted``: φ_s = π/(6(1 − ε)), the solid fraction of a cube of spheres compressed
    uniaxially by ε. ``undeformed``: φ_s = π/6.
    """
    choice("packing_fraction", reading, PACKING_FRACTIONS)
    eps = np.asarray(strain, dtype=float)
    if reading == "printed":
        return np.pi / 6.0 * (1.0 - eps)
    if reading == "compacted":
        return np.pi / (6.0 * (1.0 - eps))
    return np.full_like(eps, np.pi / 6.0)


def modulus_scale(
    stress: ArrayLike, c_n: ArrayLike, phi_s: ArrayLike, coordination: ArrayLike
) -> FloatArray:
    """K = C_n (φ_s Z)^{2/3} (6πσ/C_n)^{1/3}, the common factor of Eqs 13–14."""
    c_n = np.asarray(c_n, dtype=float)
    sigma = np.maximum(np.asarray(stress, dtype=float), 0.0)
    return (
        c_n
        * (np.asarray(phi_s) * np.asarray(coordination)) ** (2 / 3)
        * np.cbrt(6.0 * np.pi * sigma / c_n)
    )


def p_wave_modulus(
    stress: ArrayLike, c_n: ArrayLike, phi_s: ArrayLike, coordination: ArrayLike
) -> FloatArray:
    """λ̃ + 2μ̃ = (3/(20π)) C_n (φ_s Z)^{2/3} (6πσ/C_n)^{1/3} (Eq 13)."""
    return 3.0 / (20.0 * np.pi) * modulus_scale(stress, c_n, phi_s, coordination)


def thermal_modulus(
    stress: ArrayLike, c_n: ArrayLike, phi_s: ArrayLike, coordination: ArrayLike
) -> FloatArray:
    """3λ̃ + 2μ̃ = (1/(4π)) C_n (φ_s Z)^{2/3} (6πσ/C_n)^{1/3} (Eq 14)."""
    return modulus_scale(stress, c_n, phi_s, coordination) / (4.0 * np.pi)


def lame_constants(
    stress: ArrayLike, c_n: ArrayLike, phi_s: ArrayLike, coordination: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """(λ̃, μ̃) solved from Eqs 13–14: both equal K/(20π)."""
    p = p_wave_modulus(stress, c_n, phi_s, coordination)
    t = thermal_modulus(stress, c_n, phi_s, coordination)
    lam = (t - p) / 2.0
    return lam, (p - lam) / 2.0


def effective_conductivity(
    conductivity: ArrayLike, stress: ArrayLike, c_n: ArrayLike
) -> FloatArray:
    """k̃ = k (6σ/C_n)^{1/3} (Eq 15, Batchelor and O'Brien)."""
    sigma = np.maximum(np.asarray(stress, dtype=float), 0.0)
    return np.asarray(conductivity, dtype=float) * np.cbrt(6.0 * sigma / np.asarray(c_n))


def stress_from_b(
    b: ArrayLike, c_n: ArrayLike, phi_s: ArrayLike, coordination: ArrayLike
) -> FloatArray:
    """Invert B = [σ/(C_n φ_s Z (6π)^{1/2})]^{2/3}: σ = C_n φ_s Z (6π)^{1/2} B^{3/2}."""
    b = np.maximum(np.asarray(b, dtype=float), 0.0)
    return (
        np.asarray(c_n) * np.asarray(phi_s) * np.asarray(coordination) * np.sqrt(6 * np.pi) * b**1.5
    )


def b_from_stress(
    stress: ArrayLike, c_n: ArrayLike, phi_s: ArrayLike, coordination: ArrayLike
) -> FloatArray:
    """B = [σ/(C_n φ_s Z (6π)^{1/2})]^{2/3}; 4πB = σ/(3λ̃ + 2μ̃) by Eq 14."""
    sigma = np.maximum(np.asarray(stress, dtype=float), 0.0)
    denom = np.asarray(c_n) * np.asarray(phi_s) * np.asarray(coordination) * np.sqrt(6 * np.pi)
    return (sigma / denom) ** (2.0 / 3.0)
