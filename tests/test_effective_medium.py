import numpy as np
import pytest

from analysis.materials import STAINLESS_304
from analysis.models.effective_medium import (
    b_from_stress,
    effective_conductivity,
    lame_constants,
    p_wave_modulus,
    packing_fraction,
    stress_from_b,
    thermal_modulus,
)
from analysis.models.pma import Chain, solve_pma
from analysis.validation import ParameterError

CN = STAINLESS_304.normal_stiffness


def test_packing_fraction_readings():
    assert packing_fraction(0.05, "printed") == pytest.approx(np.pi / 6 * 0.95)
    assert packing_fraction(0.05, "compacted") == pytest.approx(np.pi / (6 * 0.95))
    assert packing_fraction(0.05, "undeformed") == pytest.approx(np.pi / 6)
    with pytest.raises(ParameterError, match="unknown packing_fraction"):
        packing_fraction(0.05, "dense")


def test_eqs_13_14_give_equal_lame_constants():
    # (3/(20π))K and K/(4π) ⇒ λ̃ = μ̃ = K/(20π), so (λ̃+2μ̃)/(3λ̃+2μ̃) = 3/5
    sigma, phi = 1e8, np.pi / 6
    lam, mu = lame_constants(sigma, CN, phi, 6.0)
    assert lam == pytest.approx(mu, rel=1e-14)
    ratio = p_wave_modulus(sigma, CN, phi, 6.0) / thermal_modulus(sigma, CN, phi, 6.0)
    assert ratio == pytest.approx(3 / 5)


def test_b_round_trip_and_definition():
    sigma = np.array([0.0, 1e3, 1e8])
    b = b_from_stress(sigma, CN, 0.5, 6.0)
    np.testing.assert_allclose(stress_from_b(b, CN, 0.5, 6.0), sigma, rtol=1e-14)
    # 4πB = σ/(3λ̃ + 2μ̃)
    assert 4 * np.pi * b[2] == pytest.approx(1e8 / thermal_modulus(1e8, CN, 0.5, 6.0))


def test_eq15_matches_pma_conductance_at_small_thermal_load():
    # rigid-wall PMA at T ≈ T_ref: σ = (C_n/6)ε^{3/2} and q = k ε^{1/2} ΔT/L_i = k̃(σ) ΔT/L_i
    eps, dt = 0.01, 1e-6
    pma = solve_pma(Chain.uniform(10, 1e-3, STAINLESS_304), eps, 300.0, 300.0 + dt, wall="rigid")
    k_eff = effective_conductivity(STAINLESS_304.conductivity, pma.stress_Pa, CN)
    assert k_eff * dt / 20e-3 == pytest.approx(pma.heat_flux_W_m2, rel=1e-6)
