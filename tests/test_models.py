import numpy as np
import pytest

from analysis.models.solve import MODELS, solve_model
from analysis.validation import ParameterError


@pytest.mark.parametrize("model", MODELS)
def test_models_return_consistent_fields(model):
    r = solve_model(model, 0.005, 300.0, 1300.0, n_particles=8, radius=2e-3)
    assert r.force_N == pytest.approx(r.stress_Pa * 16e-6)
    assert r.heat_W == pytest.approx(r.heat_flux_W_m2 * 16e-6)
    assert r.temperatures_K.shape == r.displacements_m.shape == (8,)
    np.testing.assert_allclose(r.initial_positions_m, (2 * np.arange(1, 9) - 1) * 2e-3)
    assert (r.alpha_tilde_per_K is not None) == (model == "icma")
    d = r.to_dict()
    assert isinstance(d["temperatures_K"], list)
    assert d["model"] == model


def test_icma_alpha_tilde_is_below_bulk_alpha_at_paper_loads():
    r = solve_model("icma", 0.005, 300.0, 1300.0)
    assert 0.5 * 17.3e-6 < r.alpha_tilde_per_K < 17.3e-6


def test_cma_and_pma_differ_at_zero_thermal_load():
    pma = solve_model("pma", 0.005, 300.0, 300.0).force_N
    cma = solve_model("cma", 0.005, 300.0, 300.0).force_N
    assert abs(cma / pma - 1) > 0.05


def test_unknown_model_and_bad_loads():
    with pytest.raises(ParameterError, match="unknown model 'fem'"):
        solve_model("fem", 0.005, 300.0, 400.0)
    with pytest.raises(ParameterError, match=r"strain must lie in \(0, 1\)"):
        solve_model("cma", -0.1, 300.0, 400.0)
    with pytest.raises(ParameterError, match=r"particles \(N\) must be an integer >= 1"):
        solve_model("icma", 0.01, 300.0, 400.0, n_particles=0)


def test_icma_alpha_tilde_reference_value():
    # Eq 22 at the mean wall temperature (800 K) and the Improved-CMA stress
    from analysis.materials import STAINLESS_304 as S
    from analysis.models.alpha_tilde import alpha_tilde_eq22
    from analysis.models.effective_medium import packing_fraction

    r = solve_model("icma", 0.005, 300.0, 1300.0)
    at_mean = alpha_tilde_eq22(
        r.stress_Pa, 800.0, 300.0, S.expansion, S.normal_stiffness, packing_fraction(0.005)
    )
    at_hot = alpha_tilde_eq22(
        r.stress_Pa, 1300.0, 300.0, S.expansion, S.normal_stiffness, packing_fraction(0.005)
    )
    assert r.alpha_tilde_per_K == pytest.approx(at_mean, rel=1e-14)
    # α̃ varies only weakly along the column (2.6e-5 between 800 K and 1300 K here)
    assert abs(r.alpha_tilde_per_K / at_hot - 1) > 1e-5


def test_models_reject_wrong_types():
    with pytest.raises(ParameterError, match="readings must be a Readings instance"):
        solve_model("cma", 0.01, 300.0, 400.0, readings={})
