import numpy as np
import pytest
from scipy import integrate, optimize

from analysis.materials import STAINLESS_304
from analysis.models.cma import cma_column, cma_stress_eq16
from analysis.models.effective_medium import p_wave_modulus, packing_fraction, thermal_modulus
from analysis.readings import Readings

S = STAINLESS_304
LI = 20e-3


def numerical_1d_law(strain, t1, t2, t_ref, modulus="lambda+2mu", phi_reading="printed"):
    """Solve σ = M_ε(σ) ε(x) + α(3λ̃+2μ̃)(σ)(T(x) − T_ref), (1/L_i)∫ε dx = ε, by brentq + quad."""
    phi = packing_fraction(strain, phi_reading)

    def mean_strain(sigma):
        m_t = thermal_modulus(sigma, S.normal_stiffness, phi, 6.0)
        p = p_wave_modulus(sigma, S.normal_stiffness, phi, 6.0)
        m_eps = p if modulus == "lambda+2mu" else (p + m_t) / 4.0  # λ̃ + μ̃ = (p + m_t)/4

        def eps_x(x):
            t = t1 + (t2 - t1) * x / LI
            return (sigma - S.expansion * m_t * (t - t_ref)) / m_eps

        return integrate.quad(eps_x, 0.0, LI, epsabs=0, epsrel=1e-12)[0] / LI - strain

    return optimize.brentq(mean_strain, 1e-3, 1e11, xtol=1e-12, rtol=1e-14)


@pytest.mark.parametrize("strain", [0.001, 0.005, 0.05])
@pytest.mark.parametrize(
    ("t1", "t2", "t_ref"), [(300, 300, 300), (300, 340, 300), (300, 1300, 300), (400, 900, 300)]
)
@pytest.mark.parametrize("modulus", ["lambda+2mu", "lambda+mu"])
def test_eq16_equals_direct_numerical_solution(strain, t1, t2, t_ref, modulus):
    readings = Readings(modulus=modulus)
    sigma16 = cma_stress_eq16(strain, t1, t2, t_ref, S, readings)
    assert sigma16 == pytest.approx(numerical_1d_law(strain, t1, t2, t_ref, modulus), rel=1e-9)
    col = cma_column(strain, t1, t2, t_ref, S, LI, readings)
    assert col.stress() == pytest.approx(sigma16, rel=1e-12)


def test_eq16_reference_value():
    # hand value: (π/6)(0.995)·6·C_n·(3/(32π²))^{1/2}·(0.6·0.005)^{3/2}
    expected = np.pi * 0.995 * S.normal_stiffness * np.sqrt(3 / (32 * np.pi**2)) * 0.003**1.5
    assert cma_stress_eq16(0.005, 300, 300, 300, S) == pytest.approx(expected, rel=1e-14)
    assert expected == pytest.approx(2.109744e7, rel=1e-6)


def test_bracket_clips_to_zero():
    assert cma_stress_eq16(0.001, 300, 300, 1000, S) == 0.0


def test_cma_fields():
    col = cma_column(0.005, 300.0, 1300.0, 300.0, S, LI)
    x = np.linspace(0, LI, 101)
    np.testing.assert_allclose(col.temperature(x), 300 + 1000 * x / LI)
    assert col.displacement(0.0) == 0.0
    assert col.displacement(LI) == pytest.approx(-0.005 * LI, rel=1e-12)
    u_num = -integrate.cumulative_trapezoid(col.strain_field(x), x, initial=0.0)
    np.testing.assert_allclose(col.displacement(x), u_num, atol=1e-12)
    assert col.heat_flux() > 0


def test_vectorised_sweep_matches_scalar():
    eps = np.linspace(0.001, 0.05, 7)[:, None]
    dt = np.linspace(0, 1000, 5)[None, :]
    grid = cma_column(eps, 300.0, 300.0 + dt, 300.0, S, LI).stress()
    assert grid.shape == (7, 5)
    assert grid[3, 2] == pytest.approx(cma_stress_eq16(eps[3, 0], 300.0, 300 + dt[0, 2], 300.0, S))
