import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.contact import conductance, hertz_force, reduced_modulus, reduced_radius
from analysis.materials import STAINLESS_304, Material
from analysis.models.pma import (
    RIGID_WALL,
    Chain,
    ContactLostError,
    OverlapTooLargeError,
    PMAConvergenceError,
    Wall,
    solve_pma,
)
from analysis.validation import ParameterError

CN = STAINLESS_304.normal_stiffness


@pytest.mark.parametrize("n", [1, 2, 3, 10, 57])
@pytest.mark.parametrize("strain", [1e-4, 0.005, 0.05, 0.3])
def test_rigid_isothermal_stress_is_cn_over_6_eps_3_2(n, strain):
    # Eq 17 at T = T_ref: σ = (C_n/6) ε^{3/2}; rigid walls act as mirror planes, every N
    r = solve_pma(Chain.uniform(n, 1e-3, STAINLESS_304), strain, 300.0, 300.0, wall="rigid")
    # closure 2ΣR − L cancels to ~1e-16/ε relative
    assert r.stress_Pa == pytest.approx(CN / 6 * strain**1.5, rel=1e-10)
    assert r.heat_W == 0.0
    np.testing.assert_allclose(r.overlaps_m[1:-1], 2e-3 * strain, rtol=1e-10)


def test_same_wall_single_particle_analytic():
    # one sphere against two walls of its own material: γ = R ε at each wall,
    # F = (4/3)(C_n/4) √R (Rε)^{3/2} ⇒ σ = (C_n/12) ε^{3/2}
    r = solve_pma(Chain.uniform(1, 1e-3, STAINLESS_304), 0.01, 300.0, 300.0, wall="same")
    assert r.stress_Pa == pytest.approx(CN / 12 * 0.01**1.5, rel=1e-12)


def test_single_particle_with_thermal_load_analytic():
    # N = 1, rigid walls: by symmetry T_1 = (T1 + T2)/2, so R_1 is known in closed form;
    # each wall contact has H = 2 a (2k) and they are in series: Q = 2 a k ΔT.
    s = STAINLESS_304
    t1, t2, eps, r0 = 300.0, 700.0, 0.01, 1e-3
    res = solve_pma(Chain.uniform(1, r0, s), eps, t1, t2, wall="rigid")
    r1 = r0 * (1 + s.expansion * (0.5 * (t1 + t2) - t1))
    gamma = (2 * r1 - 2 * r0 * (1 - eps)) / 2
    force = 4 / 3 * s.plane_strain_modulus * math.sqrt(r1) * gamma**1.5
    heat = 2 * math.sqrt(gamma * r1) * s.conductivity * (t2 - t1)
    assert res.temperatures_K[0] == pytest.approx(0.5 * (t1 + t2), rel=1e-13)
    assert res.force_N == pytest.approx(force, rel=1e-12)
    assert res.heat_W == pytest.approx(heat, rel=1e-12)


@pytest.mark.parametrize(
    ("strain", "dt"), [(0.005, 0.0), (0.05, 0.0), (0.005, 40.0), (0.05, 1000.0), (0.005, 1000.0)]
)
def test_rigid_wall_results_independent_of_n(strain, dt):
    # exact at ΔT = 0; with a thermal load the discrete temperature profile gives a
    # relative N-dependence below 3e-4 (measured: 2.3e-4 at ε = 0.005, ΔT = 1000 K)
    ref = solve_pma(Chain.uniform(2, 1e-3, STAINLESS_304), strain, 300.0, 300.0 + dt, wall="rigid")
    tol = 1e-12 if dt == 0 else 3e-4
    for n in (5, 10, 40):
        r = solve_pma(
            Chain.uniform(n, 1e-3, STAINLESS_304), strain, 300.0, 300.0 + dt, wall="rigid"
        )
        assert r.stress_Pa == pytest.approx(ref.stress_Pa, rel=tol)
        # q·L_i (conductance per unit area times length) is the N-free heat measure
        assert r.heat_flux_W_m2 * n == pytest.approx(ref.heat_flux_W_m2 * 2, rel=tol, abs=1e-300)


@pytest.mark.parametrize("wall", ["same", "rigid"])
def test_scale_free_in_reference_radius(wall):
    a = solve_pma(Chain.uniform(10, 1e-3, STAINLESS_304), 0.02, 300.0, 900.0, wall=wall)
    for radius in (1e-6, 0.37):
        b = solve_pma(Chain.uniform(10, radius, STAINLESS_304), 0.02, 300.0, 900.0, wall=wall)
        s = radius / 1e-3
        assert b.stress_Pa == pytest.approx(a.stress_Pa, rel=1e-11)
        assert b.heat_flux_W_m2 * s == pytest.approx(a.heat_flux_W_m2, rel=1e-11)
        np.testing.assert_allclose(b.temperatures_K, a.temperatures_K, rtol=1e-12)
        np.testing.assert_allclose(b.displacements_m / s, a.displacements_m, rtol=1e-9)


def _contact_balance(chain, res, wall_cold, wall_hot, t1, t2, law):
    """Recompute every contact's force and heat from positions and temperatures alone."""
    e = chain.prop("youngs_modulus")
    nu = chain.prop("poisson_ratio")
    k = chain.prop("conductivity")
    x, r = res.positions_m, res.radii_m
    forces, heats = [], []
    bodies = [(0.0, np.inf, wall_cold, t1)]
    bodies += [(x[i], r[i], Wall(e[i], nu[i], k[i]), res.temperatures_K[i]) for i in range(chain.n)]
    bodies += [(res.gap_m, np.inf, wall_hot, t2)]
    for (xa, ra, wa, ta), (xb, rb, wb, tb) in itertools.pairwise(bodies):
        gap = xb - xa
        ra_eff = 0.0 if np.isinf(ra) else ra
        rb_eff = 0.0 if np.isinf(rb) else rb
        gamma = ra_eff + rb_eff - gap
        ered = reduced_modulus(
            wa.youngs_modulus, wa.poisson_ratio, wb.youngs_modulus, wb.poisson_ratio
        )
        rred = reduced_radius(ra, rb)
        forces.append(float(hertz_force(ered, rred, gamma)))
        heats.append(
            float(conductance(law, wa.conductivity, wb.conductivity, ra, rb, gamma) * (tb - ta))
        )
    return np.array(forces), np.array(heats)


@pytest.mark.parametrize("law", ["batchelor-obrien", "eq8-printed", "arithmetic"])
def test_heterogeneous_chain_balances_every_contact(law):
    soft = Material("soft", 70e9, 0.33, 200.0, 23e-6)
    mats = [STAINLESS_304, soft] * 4
    radii = [1e-3, 0.8e-3, 1.2e-3, 1e-3, 0.9e-3, 1.1e-3, 1e-3, 1e-3]
    chain = Chain.of(radii, mats)
    res = solve_pma(chain, 0.01, 300.0, 800.0, wall="same", conductance_law=law)
    f, q = _contact_balance(chain, res, Wall.of(STAINLESS_304), Wall.of(soft), 300.0, 800.0, law)
    np.testing.assert_allclose(f, res.force_N, rtol=1e-9)
    np.testing.assert_allclose(q, res.heat_W, rtol=1e-9)
    assert res.residuals["force"] < 1e-10
    assert res.residuals["heat"] < 1e-10


def test_rigid_wall_balance_with_infinite_properties(chain10):
    res = solve_pma(chain10, 0.01, 300.0, 800.0, wall="rigid")
    f, q = _contact_balance(chain10, res, RIGID_WALL, RIGID_WALL, 300.0, 800.0, "batchelor-obrien")
    np.testing.assert_allclose(f, res.force_N, rtol=1e-9)
    np.testing.assert_allclose(q, res.heat_W, rtol=1e-9)


def test_explicit_wall_between_same_and_rigid(chain10):
    same = solve_pma(chain10, 0.01, 300.0, 300.0, wall="same").force_N
    rigid = solve_pma(chain10, 0.01, 300.0, 300.0, wall="rigid").force_N
    stiff = solve_pma(chain10, 0.01, 300.0, 300.0, wall=Wall(1e13, 0.2, 50.0)).force_N
    assert same < stiff < rigid


def test_result_fields_and_sign_conventions(chain10):
    r = solve_pma(chain10, 0.005, 300.0, 1300.0)
    assert r.heat_W > 0
    assert r.force_N > 0
    assert np.all(np.diff(r.temperatures_K) > 0)
    assert np.all(r.displacements_m < 0)  # compression: every centre moves towards x = 0
    assert r.positions_m[-1] + r.radii_m[-1] - r.overlaps_m[-1] == pytest.approx(r.gap_m)
    assert r.gap_m == pytest.approx(20e-3 * 0.995)
    assert r.stress_Pa == pytest.approx(r.force_N / 4e-6)
    assert r.heat_flux_W_m2 == pytest.approx(r.heat_W / 4e-6)
    assert max(r.residuals["force"], r.residuals["heat"], r.residuals["closure"]) <= 1e-10


def test_t_ref_defaults_to_t_cold(chain10):
    a = solve_pma(chain10, 0.005, 350.0, 600.0)
    b = solve_pma(chain10, 0.005, 350.0, 600.0, t_ref=350.0)
    assert a.force_N == b.force_N


def test_thermal_expansion_raises_force(chain10):
    cold = solve_pma(chain10, 0.005, 300.0, 300.0).force_N
    hot = solve_pma(chain10, 0.005, 300.0, 1300.0).force_N
    assert hot > 3 * cold


def test_contact_lost_when_colder_than_reference(chain10):
    with pytest.raises(ContactLostError, match="no longer fill the gap"):
        solve_pma(chain10, 0.001, 300.0, 300.0, t_ref=500.0)


def test_unconverged_raises(chain10):
    with pytest.raises(PMAConvergenceError, match="did not converge"):
        solve_pma(chain10, 0.005, 300.0, 1300.0, max_iter=1)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"strain": 0.0}, r"strain must lie in \(0, 1\)"),
        ({"strain": 1.0}, r"strain must lie in \(0, 1\)"),
        ({"strain": math.nan}, "strain must be finite"),
        ({"t_cold": 0.0}, "t_cold must be > 0 K"),
        ({"t_hot": -5.0}, "t_hot must be > 0 K"),
        ({"t_ref": math.inf}, "t_ref must be finite"),
        ({"wall": "soft"}, "unknown wall 'soft'"),
        ({"conductance_law": "x"}, "unknown conductance 'x'"),
    ],
)
def test_invalid_loads_rejected(chain10, kwargs, message):
    args = {"strain": 0.005, "t_cold": 300.0, "t_hot": 400.0} | kwargs
    with pytest.raises(ParameterError, match=message):
        solve_pma(chain10, **args)


def test_expansion_factor_must_stay_positive():
    m = Material("weird", 1e9, 0.3, 1.0, 1e-3)
    with pytest.raises(ParameterError, match=r"alpha\*\(T - T_ref\) must be > -1"):
        solve_pma(Chain.uniform(3, 1e-3, m), 0.1, 10.0, 400.0, t_ref=1200.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((0, 1e-3), r"particles \(N\) must be an integer >= 1"),
        ((3, 0.0), "radius must be > 0 m"),
        ((3, math.nan), "radius must be finite"),
    ],
)
def test_invalid_chain_rejected(args, message):
    with pytest.raises(ParameterError, match=message):
        Chain.uniform(*args, STAINLESS_304)


def test_invalid_wall_rejected():
    with pytest.raises(ParameterError, match="wall youngs_modulus must be > 0"):
        Wall(0.0, 0.3, 1.0)
    with pytest.raises(ParameterError, match=r"wall poisson_ratio must lie in \(-1, 0.5\)"):
        Wall(1e9, 0.7, 1.0)


loads = st.tuples(
    st.floats(1e-4, 0.2),
    st.floats(200.0, 1500.0),
    st.floats(200.0, 1500.0),
    st.integers(1, 30),
)


@settings(max_examples=60, deadline=None)
@given(loads)
def test_swapping_walls_mirrors_solution(case):
    strain, ta, tb, n = case
    chain = Chain.uniform(n, 1e-3, STAINLESS_304)
    t_ref = min(ta, tb)
    a = solve_pma(chain, strain, ta, tb, t_ref=t_ref)
    b = solve_pma(chain, strain, tb, ta, t_ref=t_ref)
    assert b.force_N == pytest.approx(a.force_N, rel=1e-10)
    assert b.heat_W == pytest.approx(-a.heat_W, rel=1e-10, abs=1e-300)
    np.testing.assert_allclose(b.temperatures_K, a.temperatures_K[::-1], rtol=1e-11)
    np.testing.assert_allclose(b.positions_m, a.gap_m - a.positions_m[::-1], rtol=1e-9)


@settings(max_examples=60, deadline=None)
@given(loads, st.floats(1.0001, 3.0))
def test_more_strain_never_lowers_force(case, factor):
    strain, ta, tb, n = case
    chain = Chain.uniform(n, 1e-3, STAINLESS_304)
    t_ref = min(ta, tb)
    lo = solve_pma(chain, strain, ta, tb, t_ref=t_ref)
    hi = solve_pma(chain, min(strain * factor, 0.3), ta, tb, t_ref=t_ref)
    assert hi.force_N >= lo.force_N
    assert abs(hi.heat_W) >= abs(lo.heat_W) * (1 - 1e-12)


def test_perfectly_conducting_wall_pins_the_first_temperature(chain10):
    r = solve_pma(chain10, 0.01, 300.0, 800.0, wall="rigid", conductance_law="arithmetic")
    assert r.temperatures_K[0] == 300.0
    assert r.temperatures_K[-1] == 800.0
    assert r.residuals["heat"] < 1e-10


def test_same_wall_uses_the_end_particles_materials():
    # A-B-A chain: the hot wall is made of A (the last particle), not of the last new material
    soft = Material("soft", 70e9, 0.33, 200.0, 23e-6)
    chain = Chain.of([1e-3, 1e-3, 1e-3], [STAINLESS_304, soft, STAINLESS_304])
    res = solve_pma(chain, 0.01, 300.0, 800.0, wall="same")
    wall = Wall.of(STAINLESS_304)
    f, q = _contact_balance(chain, res, wall, wall, 300.0, 800.0, "batchelor-obrien")
    np.testing.assert_allclose(f, res.force_N, rtol=1e-9)
    np.testing.assert_allclose(q, res.heat_W, rtol=1e-9)
    # symmetric chain and walls: the mirror image of the solution
    flipped = solve_pma(chain, 0.01, 800.0, 300.0, t_ref=300.0)
    again = solve_pma(chain, 0.01, 300.0, 800.0, t_ref=300.0)
    assert flipped.force_N == pytest.approx(again.force_N, rel=1e-12)


def test_eq8_printed_hand_value_for_unequal_conductivities():
    # two spheres, k = 10 and 40 W/mK, rigid walls: the middle contact has k^{mn} = ½[1/10+1/40]^{-1} = 4
    a = Material("a", 193e9, 0.29, 10.0, 0.0)
    b = Material("b", 193e9, 0.29, 40.0, 0.0)
    chain = Chain.of([1e-3, 1e-3], [a, b])
    res = solve_pma(chain, 0.01, 300.0, 400.0, wall="rigid", conductance_law="eq8-printed")
    radius_mid = np.sqrt(res.overlaps_m[1] * 0.5e-3)
    assert res.conductances_W_K[1] == pytest.approx(2 * radius_mid * 4.0, rel=1e-12)
    # rigid, perfectly conducting wall: ½[1/k + 0]^{-1} = k/2
    radius_wall = np.sqrt(res.overlaps_m[0] * 1e-3)
    assert res.conductances_W_K[0] == pytest.approx(2 * radius_wall * 5.0, rel=1e-12)


@pytest.mark.parametrize("strain", [1e-9, 1e-7, 1e-6])
@pytest.mark.parametrize("n", [10, 1000])
def test_tiny_strains_converge_without_cancellation(strain, n):
    r = solve_pma(Chain.uniform(n, 1e-3, STAINLESS_304), strain, 300.0, 300.0, wall="rigid")
    assert r.stress_Pa == pytest.approx(CN / 6 * strain**1.5, rel=1e-12)


@pytest.mark.parametrize(("n", "dt"), [(10, 1e-12), (10_000, 1e-9), (200_000, 1000.0)])
def test_heat_residual_is_checked_at_every_scale(n, dt):
    r = solve_pma(Chain.uniform(n, 1e-3, STAINLESS_304), 0.005, 300.0, 300.0 + dt)
    assert max(r.residuals.values()) <= 1e-10
    # the drops sum to the wall temperature difference
    assert r.temperatures_K[-1] < 300.0 + dt


def test_overlap_beyond_small_strain_is_refused(chain10):
    with pytest.raises(OverlapTooLargeError, match="too large for Hertzian contact"):
        solve_pma(chain10, 0.9, 300.0, 300.0)


def test_all_ideal_contacts_is_ill_posed():
    chain = Chain.uniform(1, 1e-3, STAINLESS_304)
    with pytest.raises(ParameterError, match="every contact is perfectly conducting"):
        solve_pma(chain, 0.01, 300.0, 400.0, wall="rigid", conductance_law="arithmetic")


@pytest.mark.parametrize("bad", [True, "0.01", None, np.bool_(True)])
def test_non_numbers_are_rejected(chain10, bad):
    with pytest.raises(ParameterError, match="strain must be a real number"):
        solve_pma(chain10, bad, 300.0, 400.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"t_ref": 0.0}, "t_ref must be > 0 K"),
        ({"t_hot": math.nan}, "t_hot must be finite"),
        ({"t_hot": math.inf}, "t_hot must be finite"),
        ({"t_cold": True}, "t_cold must be a real number"),
    ],
)
def test_more_invalid_loads(chain10, kwargs, message):
    args = {"strain": 0.005, "t_cold": 300.0, "t_hot": 400.0} | kwargs
    with pytest.raises(ParameterError, match=message):
        solve_pma(chain10, **args)


def test_expansion_limit_checked_on_hot_side_and_per_material():
    shrinking = Material("shrinking", 1e9, 0.3, 1.0, -1e-3)
    with pytest.raises(ParameterError, match=r"t_hot for material shrinking: alpha\*\(T - T_ref\)"):
        solve_pma(Chain.of([1e-3, 1e-3], [STAINLESS_304, shrinking]), 0.1, 300.0, 1400.0)


def test_invalid_walls_and_chains():
    with pytest.raises(ParameterError, match="wall conductivity must be > 0"):
        Wall(1e9, 0.3, 0.0)
    with pytest.raises(ParameterError, match="wall youngs_modulus must be a real number"):
        Wall("abc", 0.3, 1.0)
    with pytest.raises(ParameterError, match="material_index must hold integers"):
        Chain(np.array([1e-3, 1e-3]), np.array([0.9, 0.2]), (STAINLESS_304,))
    with pytest.raises(ParameterError, match="radii_ref must be one-dimensional"):
        Chain(np.ones((2, 2)) * 1e-3, np.zeros((2, 2), dtype=int), (STAINLESS_304,))
