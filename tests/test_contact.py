import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from analysis.contact import (
    CONDUCTANCE_LAWS,
    conductance,
    contact_radius,
    harmonic_conductivity,
    hertz_force,
    hertz_overlap,
    reduced_modulus,
    reduced_radius,
)
from analysis.validation import ParameterError


def test_reduced_radius_eq4_and_flat_wall():
    assert reduced_radius(1.0, 1.0) == pytest.approx(0.5)
    assert reduced_radius(2.0, np.inf) == pytest.approx(2.0)


def test_reduced_modulus_eq5_and_rigid_wall():
    e = reduced_modulus(193e9, 0.29, 193e9, 0.29)
    assert e == pytest.approx(193e9 / (2 * (1 - 0.29**2)))
    assert reduced_modulus(193e9, 0.29, np.inf, 0.0) == pytest.approx(193e9 / (1 - 0.29**2))


def test_hertz_force_reference_value():
    # Eq 3 by hand: 4/3 · 1e11 · sqrt(1e-3) · (1e-6)^{3/2} = 4.21637e3·1e-9·1e... = 4.2164e-3 N
    assert hertz_force(1e11, 1e-3, 1e-6) == pytest.approx(4 / 3 * 1e11 * 1e-3**0.5 * 1e-9)
    assert hertz_force(1e11, 1e-3, -1e-6) == 0.0


@given(
    st.floats(1e6, 1e12),
    st.floats(1e-6, 1.0),
    st.floats(1e-12, 1e-3),
)
def test_hertz_overlap_inverts_force(e, r, gamma):
    f = hertz_force(e, r, gamma)
    assert hertz_overlap(f, e, r) == pytest.approx(gamma, rel=1e-12)


def test_contact_radius_eq9():
    assert contact_radius(4e-6, 1e-3) == pytest.approx(np.sqrt(4e-9))


def test_conductance_laws_for_identical_spheres():
    a = contact_radius(1e-5, 5e-4)
    bo = conductance("batchelor-obrien", 15.0, 15.0, 1e-3, 1e-3, 1e-5)
    assert bo == pytest.approx(2 * a * 15.0)
    assert conductance("eq8-printed", 15.0, 15.0, 1e-3, 1e-3, 1e-5) == pytest.approx(bo / 4)
    assert conductance("arithmetic", 15.0, 15.0, 1e-3, 1e-3, 1e-5) == pytest.approx(bo)


def test_conductance_mixed_and_perfect_wall():
    assert harmonic_conductivity(10.0, 30.0) == pytest.approx(15.0)
    assert harmonic_conductivity(10.0, np.inf) == pytest.approx(20.0)
    assert np.isinf(conductance("arithmetic", 10.0, np.inf, 1e-3, np.inf, 1e-6))


@pytest.mark.parametrize("law", CONDUCTANCE_LAWS)
def test_conductance_zero_without_overlap(law):
    assert conductance(law, 15.0, 15.0, 1e-3, 1e-3, -1e-9) == 0.0


def test_unknown_conductance_law():
    with pytest.raises(ParameterError, match="unknown conductance 'fourier'"):
        conductance("fourier", 1.0, 1.0, 1.0, 1.0, 1.0)
