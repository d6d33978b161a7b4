import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis.materials import STAINLESS_304
from analysis.models.alpha_tilde import (
    alpha_tilde_eq22,
    alpha_tilde_eq23,
    one_minus_cbrt_inverse_over_x,
)
from analysis.models.effective_medium import packing_fraction
from analysis.models.icma import icma_column
from analysis.readings import Readings

S = STAINLESS_304


@given(st.floats(1e-3, 5.0) | st.floats(-0.5, -1e-3))
def test_helper_matches_definition(x):
    assert one_minus_cbrt_inverse_over_x(x) == pytest.approx(
        (1 - (1 + x) ** (-1 / 3)) / x, rel=1e-12
    )


@given(st.floats(-1e-3, 1e-3))
def test_helper_matches_series_near_zero(x):
    # (1 + x)^{-1/3} = 1 − x/3 + (2/9)x² − (14/81)x³ + …
    series = 1 / 3 - 2 / 9 * x + 14 / 81 * x**2
    assert one_minus_cbrt_inverse_over_x(x) == pytest.approx(series, rel=1e-9)


def test_eq22_reference_temperature_limit():
    # T → T_ref: α̃ = (3/5)α + (4π/3) B α
    phi = packing_fraction(0.01)
    b = (1e8 / (S.normal_stiffness * phi * 6 * np.sqrt(6 * np.pi))) ** (2 / 3)
    lim = 0.6 * S.expansion + 4 * np.pi / 3 * b * S.expansion
    a = alpha_tilde_eq22(1e8, 300.0, 300.0, S.expansion, S.normal_stiffness, phi)
    assert a == pytest.approx(lim, rel=1e-14)
    assert alpha_tilde_eq23(
        1e8, 300.0, 300.0, S.expansion, S.normal_stiffness, phi
    ) == pytest.approx(lim)


def test_eq22_at_zero_stress_is_three_fifths_alpha():
    phi = packing_fraction(0.01)
    assert alpha_tilde_eq22(
        0.0, 800.0, 300.0, S.expansion, S.normal_stiffness, phi
    ) == pytest.approx(0.6 * S.expansion)


@pytest.mark.parametrize("strain", np.geomspace(0.001, 0.05, 6))
@pytest.mark.parametrize("dt", [0.0, 10.0, 200.0, 600.0, 1000.0])
def test_eq22_and_eq23_agree_within_one_percent(strain, dt):
    # the paper (Sec 3): the two forms differ by less than 1% in stress and heat flux
    t1 = 300.0
    phi = packing_fraction(strain)
    col22 = icma_column(strain, t1, t1 + dt, t1, S, 20e-3, Readings(alpha_tilde="eq22"))
    col23 = icma_column(strain, t1, t1 + dt, t1, S, 20e-3, Readings(alpha_tilde="eq23"))
    sigma = col22.stress()
    temps = np.linspace(t1, t1 + dt, 11)
    a22 = alpha_tilde_eq22(sigma, temps, t1, S.expansion, S.normal_stiffness, phi)
    a23 = alpha_tilde_eq23(sigma, temps, t1, S.expansion, S.normal_stiffness, phi)
    assert np.max(np.abs(a23 / a22 - 1)) < 0.01
    assert abs(col23.stress() / sigma - 1) < 0.01
    assert abs(col23.heat_flux() / col22.heat_flux() - 1) < 0.01 if dt else True


@pytest.mark.parametrize("t", [50.0, 300.0, 1000.0])
def test_eq23_is_the_first_order_expansion_of_eq22(t):
    # [1 − (1 + x)^{-1/3}]/x = 1/3 − (2/9)x + (14/81)x² − …, so Eq 22 − Eq 23 = 4πBα(14/81)x²
    phi = packing_fraction(0.01)
    sigma = 5e7
    b = (sigma / (S.normal_stiffness * phi * 6 * np.sqrt(6 * np.pi))) ** (2 / 3)
    x = S.expansion * t
    a22 = alpha_tilde_eq22(sigma, 300.0 + t, 300.0, S.expansion, S.normal_stiffness, phi)
    a23 = alpha_tilde_eq23(sigma, 300.0 + t, 300.0, S.expansion, S.normal_stiffness, phi)
    assert (a22 - a23) / (4 * np.pi * b * S.expansion * x**2) == pytest.approx(14 / 81, rel=0.02)


def test_eq22_hand_value():
    # Eq 22 written out directly: (3/5)α + 4π/t (σ/(C_n φ Z √(6π)))^{2/3} [1 − (1 + αt)^{-1/3}]
    sigma, t, phi = 9.5e7, 500.0, np.pi / 6 * 0.995
    expected = 0.6 * S.expansion + 4 * np.pi / t * (
        sigma / (S.normal_stiffness * phi * 6 * np.sqrt(6 * np.pi))
    ) ** (2 / 3) * (1 - (1 + S.expansion * t) ** (-1 / 3))
    got = alpha_tilde_eq22(sigma, 800.0, 300.0, S.expansion, S.normal_stiffness, phi)
    assert got == pytest.approx(expected, rel=1e-12)
