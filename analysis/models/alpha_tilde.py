"""The effective thermal expansion coefficient α̃(σ, T) of a compacted bed (Eqs 22–23)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.models.effective_medium import b_from_stress

FloatArray = NDArray[np.float64]

_SMALL = 1e-6


def one_minus_cbrt_inverse_over_x(x: ArrayLike) -> FloatArray:
    """[1 − (1 + x)^{-1/3}]/x, continuous at x = 0 where it equals 1/3."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < _SMALL
    safe = np.where(small, 1.0, x)
    exact = -np.expm1(-np.log1p(safe) / 3.0) / safe
    return np.where(small, 1.0 / 3.0 - 2.0 / 9.0 * x, exact)


def alpha_tilde_eq22(
    stress: ArrayLike,
    temperature: ArrayLike,
    t_ref: ArrayLike,
    expansion: ArrayLike,
    c_n: ArrayLike,
    phi_s: ArrayLike,
    coordination: ArrayLike = 6.0,
    strain_ratio: ArrayLike = 0.6,
) -> FloatArray:
    """Eq 22: α̃ = (3/5)α + 4π/(T − T_ref) · B · [1 − (1 + α(T − T_ref))^{-1/3}].

    B = [σ/(C_n φ_s Z (6π)^{1/2})]^{2/3}. The T → T_ref limit, (3/5)α + (4π/3) B α, is
    evaluated without cancellation. ``strain_ratio`` is the 3/5 (the (λ+2μ) reading).
    """
    alpha = np.asarray(expansion, dtype=float)
    t = np.asarray(temperature, dtype=float) - np.asarray(t_ref, dtype=float)
    b = b_from_stress(stress, c_n, phi_s, coordination)
    return np.asarray(strain_ratio) * alpha + 4.0 * np.pi * b * alpha * (
        one_minus_cbrt_inverse_over_x(alpha * t)
    )


def alpha_tilde_eq23(
    stress: ArrayLike,
    temperature: ArrayLike,
    t_ref: ArrayLike,
    expansion: ArrayLike,
    c_n: ArrayLike,
    phi_s: ArrayLike,
    coordination: ArrayLike = 6.0,
    strain_ratio: ArrayLike = 0.6,
) -> FloatArray:
    """Eq 23: α̃ ≈ (3/5)α + 4π σ^{2/3} α [1 − (2/3)α(T − T_ref)] / (3 (C_n φ_s Z)^{2/3} (6π)^{1/3}).

    The first-order expansion of Eq 22 in α(T − T_ref).
    """
    alpha = np.asarray(expansion, dtype=float)
    t = np.asarray(temperature, dtype=float) - np.asarray(t_ref, dtype=float)
    b = b_from_stress(stress, c_n, phi_s, coordination)
    return np.asarray(strain_ratio) * alpha + 4.0 * np.pi / 3.0 * b * alpha * (
        1.0 - 2.0 / 3.0 * alpha * t
    )


ALPHA_TILDE = {"eq22": alpha_tilde_eq22, "eq23": alpha_tilde_eq23}
