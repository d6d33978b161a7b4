"""The elastic–perfectly-plastic ``thornton`` normal law: the law against hand calculations,
the PMA and the network solver under it, α̃ and the effect table, the CLI option."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from analysis.cli import main
from analysis.contact import (
    YIELD_ONSET_FACTOR,
    hertz_force,
    normal_force,
    thornton_energy,
    thornton_force,
    thornton_overlap,
    thornton_stiffness,
    yield_overlap,
)
from analysis.geometry.lattice import simple_cubic
from analysis.materials import STAINLESS_304, get_material
from analysis.models.network import solve_network
from analysis.models.pma import Chain, contact_yield_strength, solve_pma
from analysis.models.solve import Setup, solve_model
from analysis.models.validity import hertz_peak_pressure, pma_validity
from analysis.report.tables import alpha_tilde_at, chain_alpha_tilde, normal_law_effect
from analysis.validation import ParameterError

E_RED, R_RED = 1.05e11, 5e-4  # two 304SS spheres of R = 1 mm
P_Y = YIELD_ONSET_FACTOR * STAINLESS_304.yield_strength
N, R, T1 = 10, 1e-3, 300.0
PAPER_LOADS = [(0.005, 40.0), (0.005, 1000.0), (0.05, 40.0), (0.05, 1000.0)]


def test_yield_point_by_hand():
    # δ_y = (π p_y/(2E*))² R*, F_y = (4/3) E* √R* δ_y^{3/2}: the Hertz peak pressure there
    # is p_y, and the law is Hertz up to it
    d_y = (math.pi * P_Y / (2 * E_RED)) ** 2 * R_RED
    f_y = 4 / 3 * E_RED * math.sqrt(R_RED) * d_y**1.5
    assert yield_overlap(E_RED, R_RED, P_Y) == pytest.approx(d_y, rel=1e-15)
    assert d_y == pytest.approx(1.3242e-8, rel=1e-4)  # 13 nm: ε ≈ 7e-6 of a 1 mm chain
    assert thornton_force(E_RED, R_RED, d_y, P_Y) == pytest.approx(f_y, rel=1e-14)
    assert hertz_peak_pressure(f_y, d_y, R_RED) == pytest.approx(P_Y, rel=1e-14)
    below = np.array([0.0, 0.3, 0.999]) * d_y
    np.testing.assert_array_equal(
        thornton_force(E_RED, R_RED, below, P_Y), hertz_force(E_RED, R_RED, below)
    )


def test_beyond_yield_by_hand_and_the_slopes_at_yield():
    d_y = float(yield_overlap(E_RED, R_RED, P_Y))
    f_y = 4 / 3 * E_RED * math.sqrt(R_RED) * d_y**1.5
    gamma = np.array([1.5, 10.0, 1e4]) * d_y
    want = f_y + math.pi * P_Y * R_RED * (gamma - d_y)
    np.testing.assert_allclose(thornton_force(E_RED, R_RED, gamma, P_Y), want, rtol=1e-13)
    np.testing.assert_allclose(thornton_overlap(want, E_RED, R_RED, P_Y), gamma, rtol=1e-13)
    # dF/dγ is continuous at δ_y: the Hertz slope 2E*(R* δ_y)^{1/2} equals π p_y R* ...
    hertz_slope = 2 * E_RED * math.sqrt(R_RED * d_y)
    assert hertz_slope == pytest.approx(math.pi * P_Y * R_RED, rel=1e-14)
    h = 1e-6 * d_y
    left = (thornton_force(E_RED, R_RED, d_y, P_Y) - thornton_force(E_RED, R_RED, d_y - h, P_Y)) / h
    right = (
        thornton_force(E_RED, R_RED, d_y + h, P_Y) - thornton_force(E_RED, R_RED, d_y, P_Y)
    ) / h
    assert left == pytest.approx(hertz_slope, rel=1e-5)
    assert right == pytest.approx(hertz_slope, rel=1e-9)
    # ... the curvature is not: E*(R*/δ_y)^{1/2} below, 0 above
    curv_below = E_RED * math.sqrt(R_RED / d_y)
    assert (hertz_slope - (left)) / (h / 2) == pytest.approx(curv_below, rel=1e-2)
    assert thornton_stiffness(E_RED, R_RED, gamma, P_Y) == pytest.approx(hertz_slope, rel=1e-15)


def test_energy_is_the_work_of_the_force_and_inf_p_y_is_hertz():
    d_y = float(yield_overlap(E_RED, R_RED, P_Y))
    gamma = np.array([0.2, 0.9, 1.1, 3.0, 50.0]) * d_y
    h = 1e-7 * d_y
    work = (
        thornton_energy(E_RED, R_RED, gamma + h, P_Y)
        - thornton_energy(E_RED, R_RED, gamma - h, P_Y)
    ) / (2 * h)
    np.testing.assert_allclose(work, thornton_force(E_RED, R_RED, gamma, P_Y), rtol=1e-6)
    np.testing.assert_array_equal(
        normal_force("thornton", E_RED, R_RED, gamma, math.inf), hertz_force(E_RED, R_RED, gamma)
    )
    assert thornton_force(E_RED, R_RED, -1e-9, P_Y) == 0.0
    assert thornton_overlap(-1.0, E_RED, R_RED, P_Y) == 0.0
    with pytest.raises(ParameterError, match="allowed: hertz, thornton"):
        normal_force("plastic", E_RED, R_RED, gamma, P_Y)


def test_pma_thornton_with_every_contact_elastic_is_hertz_exactly():
    # first yield needs ε ≈ 7e-6 at 300 K: at ε = 2e-6 no contact yields
    chain = Chain.uniform(N, R, STAINLESS_304)
    for wall in ("same", "rigid"):
        h = solve_pma(chain, 2e-6, T1, T1 + 0.5, wall=wall)
        t = solve_pma(chain, 2e-6, T1, T1 + 0.5, wall=wall, normal_law="thornton")
        assert t.plastic_contacts == 0
        assert (t.force_N, t.heat_W) == (h.force_N, h.heat_W)
        np.testing.assert_array_equal(t.temperatures_K, h.temperatures_K)
        np.testing.assert_array_equal(t.overlaps_m, h.overlaps_m)


@pytest.mark.parametrize("wall", ["same", "rigid"])
@pytest.mark.parametrize(("strain", "dt"), PAPER_LOADS)
def test_pma_thornton_is_exact_and_far_below_hertz(strain, dt, wall):
    chain = Chain.uniform(N, R, STAINLESS_304)
    h = solve_pma(chain, strain, T1, T1 + dt, wall=wall)
    t = solve_pma(chain, strain, T1, T1 + dt, wall=wall, normal_law="thornton")
    assert max(t.residuals.values()) <= 1e-10
    # every contact carries F under the law, the overlaps close the gap, Q is in series
    p_y = YIELD_ONSET_FACTOR * contact_yield_strength(chain, t.temperatures_K, T1, T1 + dt)
    r_a = np.concatenate(([math.inf], t.radii_m))
    r_b = np.concatenate((t.radii_m, [math.inf]))
    e_red = np.full(N + 1, STAINLESS_304.normal_stiffness / 4)  # E/(2(1 − ν²))
    if wall == "rigid":
        e_red[[0, -1]] = STAINLESS_304.normal_stiffness / 2  # E/(1 − ν²)
    f = thornton_force(e_red, 1 / (1 / r_a + 1 / r_b), t.overlaps_m, p_y)
    np.testing.assert_allclose(f, t.force_N, rtol=1e-10)
    assert np.sum(t.overlaps_m) == pytest.approx(
        2 * np.sum(t.radii_m) - chain.initial_length * (1 - strain), rel=1e-10
    )
    assert t.plastic_contacts == N + 1
    assert 0.01 < t.force_N / h.force_N < 0.06
    assert abs(t.heat_W / h.heat_W - 1) < 0.011


def test_p_y_follows_sigma_y_at_the_contact_temperature():
    hot = get_material("304ss-t")
    chain = Chain.uniform(N, R, hot)
    r = solve_pma(chain, 0.005, T1, T1 + 1000.0, normal_law="thornton")
    sigma = contact_yield_strength(chain, r.temperatures_K, T1, T1 + 1000.0)
    assert sigma[0] > 2 * sigma[-1]  # σ_y(T) falls: the hot contacts yield first
    assert max(r.residuals.values()) <= 1e-10
    block = pma_validity(r, chain, T1, T1 + 1000.0)
    assert block["normal_law"] == "thornton"
    assert block["plastic_contacts"] == N + 1
    # the validity's p0 of a plastic state: 1.5 × its mean pressure, which tends to p_y
    assert 1.0 < block["max_pressure_to_yield_ratio"] < 1.6


@pytest.mark.parametrize("wall", ["same", "rigid"])
@pytest.mark.parametrize(("strain", "dt"), PAPER_LOADS)
def test_network_thornton_equals_pma_thornton_on_a_chain(strain, dt, wall):
    packing = simple_cubic(N, radius=R, strain=strain)
    kw = {"wall": wall, "normal_law": "thornton"}
    net = solve_network(
        packing, STAINLESS_304, T1, T1 + dt, lateral="locked", path="sudden", rtol=1e-12, **kw
    )
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), strain, T1, T1 + dt, rtol=1e-13, **kw)
    for f in (net.force_cold_N, net.force_hot_N):
        assert abs(f / pma.force_N - 1) <= 1e-10
    for q in (net.heat_cold_W, net.heat_hot_W):
        assert abs(q / pma.heat_W - 1) <= 1e-10
    assert np.max(np.abs(net.temperatures_K / pma.temperatures_K - 1)) <= 1e-10
    assert np.max(np.abs(net.positions_m[:, 0] / pma.positions_m - 1)) <= 1e-10
    assert net.min_eigenvalue_N_m > 0.0


def test_network_quasi_static_path_under_thornton_equals_the_pma():
    packing = simple_cubic(N, radius=R, strain=0.005)
    net = solve_network(
        packing, STAINLESS_304, T1, T1 + 500.0, lateral="locked", normal_law="thornton"
    )
    pma = solve_pma(
        Chain.uniform(N, R, STAINLESS_304), 0.005, T1, T1 + 500.0, normal_law="thornton"
    )
    assert net.increments == 20
    assert net.force_N == pytest.approx(pma.force_N, rel=1e-9)
    assert net.heat_W == pytest.approx(pma.heat_W, rel=1e-9)


def test_alpha_tilde_construction_is_eq22_under_hertz_and_moves_under_thornton():
    setup = Setup(STAINLESS_304, N, R, T1, T1)
    sigma, t = 2.5e7, T1 + 20.0
    hertz = chain_alpha_tilde(setup, 0.005, sigma, t)
    assert hertz == pytest.approx(alpha_tilde_at(STAINLESS_304, setup, 0.005, t, sigma), rel=1e-8)
    plastic = chain_alpha_tilde(setup, 0.005, sigma, t, "thornton")
    assert plastic != pytest.approx(hertz, rel=1e-4)
    with pytest.raises(ParameterError, match="constant properties"):
        chain_alpha_tilde(Setup(get_material("304ss-t"), N, R, T1, T1), 0.005, sigma, t)


def test_normal_law_effect_table_on_the_paper_case():
    setup = Setup(STAINLESS_304, N, R, T1, T1)
    table = normal_law_effect(setup, [(0.005, 40.0), (0.05, 1000.0)])
    assert list(table["plastic_contacts"]) == [N + 1, N + 1]
    assert table["monotonic"].all()
    assert table["force_change"].between(-0.99, -0.9).all()
    assert table["heat_change"].between(-0.011, 0.0).all()
    assert table["alpha_tilde_change"].between(-0.02, 0.0).all()
    base = solve_model("pma", 0.05, T1, T1 + 1000.0)
    assert table["force_N_base"].iloc[1] == base.force_N
    with pytest.raises(ParameterError, match="allowed: hertz, thornton"):
        normal_law_effect(setup, [(0.005, 40.0)], "plastic")


def test_continuum_models_refuse_thornton():
    with pytest.raises(ParameterError, match="carried by the pma"):
        solve_model("icma", 0.005, T1, T1 + 40.0, normal_law="thornton")


def test_cli_normal_law(capsys):
    argv = ["solve", "--model", "pma", "--strain", "0.005", "--t-cold", "300", "--t-hot", "340"]
    assert main([*argv, "--json"]) == 0
    hertz = json.loads(capsys.readouterr().out)
    assert main([*argv, "--normal-law", "thornton", "--json"]) == 0
    captured = capsys.readouterr()
    plastic = json.loads(captured.out)
    assert hertz["validity"]["normal_law"] == "hertz"
    assert hertz["validity"]["plastic_contacts"] == 0
    assert plastic["validity"]["plastic_contacts"] == N + 1
    assert plastic["force_N"] / hertz["force_N"] == pytest.approx(0.0573, rel=1e-2)
    assert "11 contacts yielded under the thornton law" in captured.err
    cma = ["solve", "--model", "cma", "--strain", "0.005", "--t-cold", "300", "--t-hot", "340"]
    assert main([*cma, "--normal-law", "thornton"]) == 2
    assert "carried by the pma" in capsys.readouterr().err


def test_cli_network_normal_law_equals_the_pma(tmp_path, capsys):
    from analysis.geometry.io import write_data

    # one column, its periodic images 2.5 R away (a data file is periodic in y and z)
    column = simple_cubic(N, radius=R, strain=0.005, pitch=2.5 * R)
    path = write_data(column, tmp_path / "c.data", densities={1: 8000.0})
    argv = ["solve", "--model", "network", "--packing", str(path), "--t-cold", "300"]
    argv += ["--t-hot", "340", "--lateral", "locked", "--normal-law", "thornton", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    pma = solve_pma(Chain.uniform(N, R, STAINLESS_304), 0.005, T1, 340.0, normal_law="thornton")
    assert out["normal_law"] == "thornton"
    assert out["force_N"] == pytest.approx(pma.force_N, rel=1e-9)
    assert out["heat_W"] == pytest.approx(pma.heat_W, rel=1e-9)


def test_falling_yield_strength_makes_the_heating_path_non_monotonic():
    # with σ_y(T) the hot contacts flow and the others unload: thornton does not apply,
    # and the table says so
    table = normal_law_effect(Setup(get_material("304ss-t"), N, R, T1, T1), [(0.05, 1000.0)])
    assert not table["monotonic"].iloc[0]
    assert np.isnan(table["alpha_tilde_per_K"].iloc[0])
