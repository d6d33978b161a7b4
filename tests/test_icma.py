import numpy as np
import pytest
from scipy import integrate, optimize

from analysis.materials import STAINLESS_304
from analysis.models.alpha_tilde import alpha_tilde_eq22, alpha_tilde_eq23
from analysis.models.cma import cma_stress_eq16
from analysis.models.continuum import mean_cbrt_inverse
from analysis.models.effective_medium import p_wave_modulus, packing_fraction, thermal_modulus
from analysis.models.icma import icma_column, icma_displacement_eq25, icma_stress_eq26
from analysis.readings import Readings

S = STAINLESS_304
LI = 20e-3
CASES = [
    (0.005, 300, 340, 300),
    (0.005, 300, 1300, 300),
    (0.05, 300, 1300, 300),
    (0.02, 350, 800, 300),
]


def numerical_icma(strain, t1, t2, t_ref, form="eq22", c_t=1.0):
    """Solve Eq 18, σ = (λ̃+2μ̃)ε(x) + c_T α̃(σ,T)(3λ̃+2μ̃)(T − T_ref), by brentq + quad."""
    phi = packing_fraction(strain)
    fn = alpha_tilde_eq22 if form == "eq22" else alpha_tilde_eq23

    def mean_strain(sigma):
        p = p_wave_modulus(sigma, S.normal_stiffness, phi, 6.0)
        m = thermal_modulus(sigma, S.normal_stiffness, phi, 6.0)

        def eps_x(x):
            t = t1 + (t2 - t1) * x / LI
            a = fn(sigma, t, t_ref, S.expansion, S.normal_stiffness, phi)
            return (sigma - c_t * a * m * (t - t_ref)) / p

        return integrate.quad(eps_x, 0, LI, epsabs=0, epsrel=1e-12)[0] / LI - strain

    return optimize.brentq(mean_strain, 1e-3, 1e11, xtol=1e-12, rtol=1e-14)


@pytest.mark.parametrize("case", CASES)
def test_eq26_solves_eq18_with_eq22(case):
    assert icma_stress_eq26(*case, S) == pytest.approx(numerical_icma(*case), rel=1e-9)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize(("form", "printed"), [("eq23", False), ("eq22", True), ("eq23", True)])
def test_general_column_solves_other_readings(case, form, printed):
    readings = Readings(alpha_tilde=form, eq18_temperature="printed" if printed else "T-Tref")
    col = icma_column(*case, S, LI, readings)
    expected = numerical_icma(*case, form=form, c_t=0.5 if printed else 1.0)
    assert col.stress() == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("strain", [0.001, 0.005, 0.05])
def test_eq26_tends_to_eq16_without_thermal_load(strain):
    # σ depends on ΔT through [ε + αΔT/2]^{3/2}: relative sensitivity ≈ (3/4) αΔT/ε
    sigma16 = cma_stress_eq16(strain, 300.0, 300.0, 300.0, S)
    assert icma_stress_eq26(strain, 300.0, 300.0, 300.0, S) == pytest.approx(sigma16, rel=1e-13)
    for dt in (1.0, 1e-3, 1e-6):
        assert icma_stress_eq26(strain, 300.0, 300.0 + dt, 300.0, S) == pytest.approx(
            sigma16, rel=S.expansion * dt / strain
        )


@pytest.mark.parametrize("y", [0.0, 0.9e-6, 1.1e-6, 1e-4, -0.9e-6, -1.1e-6])
def test_mean_cbrt_inverse_is_smooth_across_the_series_switch(y):
    series = 1 - y / 6 + 2 / 27 * y**2 - 7 / 162 * y**3
    assert mean_cbrt_inverse(y) == pytest.approx(series, rel=1e-14)


@pytest.mark.parametrize("case", CASES)
def test_eq25_equals_integral_of_its_strain_field(case):
    col = icma_column(*case, S, LI)
    x = np.linspace(0, LI, 41)
    u25 = icma_displacement_eq25(x, *case, S, LI)
    u_int = np.array([-integrate.quad(col.strain_field, 0, xi, epsrel=1e-13)[0] for xi in x])
    np.testing.assert_allclose(u25, u_int, rtol=1e-9, atol=1e-16)
    np.testing.assert_allclose(col.displacement(x), u25, rtol=1e-10, atol=1e-18)
    assert u25[-1] == pytest.approx(-case[0] * LI, rel=1e-10)


def test_eq24_temperature_profile():
    col = icma_column(0.005, 300.0, 1300.0, 300.0, S, LI)
    assert col.temperature(LI / 2) == pytest.approx(800.0)


def test_icma_improves_force_at_high_thermal_low_mechanical_load():
    # the paper's Fig 4b / 5a claim, against the PMA
    from analysis.models.solve import solve_model

    pma = solve_model("pma", 0.005, 300, 1300).force_N
    cma = solve_model("cma", 0.005, 300, 1300).force_N
    icma = solve_model("icma", 0.005, 300, 1300).force_N
    assert abs(icma / pma - 1) < abs(cma / pma - 1)


def test_printed_closed_forms_refuse_other_readings():
    from analysis.validation import ParameterError

    for change in (
        {"modulus": "lambda+mu"},
        {"eq18_temperature": "printed"},
        {"alpha_tilde": "eq23"},
    ):
        with pytest.raises(ParameterError, match="use icma_column for other readings"):
            icma_stress_eq26(0.01, 300, 400, 300, S, Readings(**change))
    # packing fraction is allowed: Eq 26 carries φ_s explicitly
    col = icma_column(0.01, 300, 400, 300, S, LI, Readings(packing_fraction="compacted"))
    assert icma_stress_eq26(0.01, 300, 400, 300, S, Readings(packing_fraction="compacted")) == (
        pytest.approx(col.stress(), rel=1e-12)
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"strain": 1.5}, r"strain must be finite and in \(0, 1\)"),
        ({"t1": -1.0}, "t1 must be finite and > 0 K"),
        ({"initial_length": -1.0}, "initial_length must be > 0 m"),
    ],
)
def test_column_validates_its_inputs(kwargs, message):
    from analysis.validation import ParameterError

    args = {"strain": 0.01, "t1": 300.0, "t2": 400.0, "t_ref": 300.0, "initial_length": LI} | kwargs
    with pytest.raises(ParameterError, match=message):
        icma_column(
            args["strain"], args["t1"], args["t2"], args["t_ref"], S, args["initial_length"]
        )


@pytest.mark.parametrize("model", ["cma", "icma"])
def test_continuum_scale_free_in_reference_radius(model):
    from analysis.models.solve import solve_model

    a = solve_model(model, 0.02, 300.0, 900.0, radius=1e-3)
    b = solve_model(model, 0.02, 300.0, 900.0, radius=0.37)
    assert b.stress_Pa == pytest.approx(a.stress_Pa, rel=1e-13)
    assert b.heat_flux_W_m2 * 370 == pytest.approx(a.heat_flux_W_m2, rel=1e-13)
    np.testing.assert_allclose(b.displacements_m / 370, a.displacements_m, rtol=1e-12)
