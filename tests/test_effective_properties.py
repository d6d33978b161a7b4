"""Effective properties: the simple-cubic calibration against Eq 22, and the definitions."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from random_beds import COLLAPSING_BED, generated_bed

from analysis.geometry.generate import PackingSpec, generate_packing, packing_statistics
from analysis.geometry.io import read_data
from analysis.geometry.lattice import lone_column
from analysis.materials import STAINLESS_304
from analysis.models import effective_properties
from analysis.models.alpha_tilde import alpha_tilde_eq22
from analysis.models.effective_properties import (
    MAX_BOX_EXPANSION,
    STRESS_HOLDS,
    alpha_tilde_matched,
    conductivity,
    contact_strain,
    dead_load_solver,
    measure,
    oedometric_stiffness,
    pair_changes,
    secant_expansion,
    state_at_stress,
    thermal_stress_coefficient,
)
from analysis.models.network import NetworkConvergenceError, solve_network
from analysis.report.random_beds import random_states, rearrangement_table
from analysis.validation import ParameterError

R, N, T_REF = 1e-3, 6, 300.0
SCHEMA = Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml"
E, NU, ALPHA = STAINLESS_304.youngs_modulus, STAINLESS_304.poisson_ratio, STAINLESS_304.expansion
C_N = 2.0 * E / (1.0 - NU**2)


@pytest.mark.parametrize("hold", STRESS_HOLDS)
@pytest.mark.parametrize("mean", ["force", "number"])
@pytest.mark.parametrize(("stress", "dt"), [(1e6, 40.0), (1e7, 500.0), (3e6, 1000.0)])
def test_simple_cubic_chain_reproduces_eq22(stress, dt, mean, hold):
    """The calibration: the construction on the chain equals Eq 22 to ≤ 1e-6 (under
    either contact mean: the chain's contacts are all alike; σ held by the gap search or
    by a dead load on the hot wall)."""
    base = lone_column(N, R, (6 * stress / C_N) ** (2 / 3))  # near the strain carrying σ (Eq 17)
    area = 4 * R**2  # σ = F/(4 R_ref²), Eq 17
    kw = {"area": area, "lateral": "locked"}
    if hold == "dead-load":
        kw["held"] = dead_load_solver(STAINLESS_304, stress, area=area, lateral="locked")
    _, cold = state_at_stress(base, STAINLESS_304, stress, T_REF, T_REF, **kw)
    _, hot = state_at_stress(base, STAINLESS_304, stress, T_REF + dt, T_REF, **kw)
    ratio = contact_strain(hot, base.radii_ref, mean) / contact_strain(cold, base.radii_ref, mean)
    assert ratio == pytest.approx((1 + ALPHA * dt) ** (-1 / 3), rel=1e-9)
    phi_s, z = np.pi / 6 * (1 - 0.005), 6.0
    got = alpha_tilde_matched(stress, T_REF + dt, T_REF, ALPHA, ratio, C_N, phi_s, z)
    want = float(alpha_tilde_eq22(stress, T_REF + dt, T_REF, ALPHA, C_N, phi_s, z))
    assert abs(got / want - 1) <= 1e-6


@dataclasses.dataclass(frozen=True)
class _Contacts:
    """The pair contacts of a steady state, all ``contact_strain`` reads."""

    pairs: np.ndarray
    overlaps_m: np.ndarray


def test_force_mean_weights_each_contact_by_its_hertz_force():
    """Two contacts of equal spheres, γ = 1 and 4 µm: weights γ^{3/2} = 1 and 8, so
    ε_c = (1·1 + 8·4)/9 µm / 2R; the plain mean is 2.5 µm / 2R. Unknown means are refused."""
    state = _Contacts(np.array([[0, 1], [1, 2]]), np.array([1e-6, 4e-6]))
    radii = np.full(3, R)
    assert contact_strain(state, radii) == pytest.approx(33e-6 / 9 / (2 * R), rel=1e-12)
    assert contact_strain(state, radii, "number") == pytest.approx(2.5e-6 / (2 * R), rel=1e-12)
    with pytest.raises(ParameterError, match="allowed: force, number"):
        contact_strain(state, radii, "median")


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(1e-7, 1e-5), min_size=5, max_size=40),
    st.floats(1e-16, 1e-13),
    st.floats(0.8e-3, 1.2e-3),
)
def test_a_marginal_contact_does_not_move_the_force_mean(overlaps, marginal, radius):
    """A contact closing at (almost) zero overlap moves the force mean by < 1e-9 relative,
    and the plain mean by ≈ 1/(m + 1) of itself: why ``force`` is the default (RB10)."""
    m = len(overlaps)
    pairs = np.array([[k, k + 1] for k in range(m + 1)])
    radii = np.full(m + 2, radius)
    before = _Contacts(pairs[:m], np.array(overlaps))
    after = _Contacts(pairs, np.array([*overlaps, marginal]))
    force = contact_strain(after, radii) / contact_strain(before, radii)
    number = contact_strain(after, radii, "number") / contact_strain(before, radii, "number")
    assert abs(force - 1.0) < 1e-9
    assert number == pytest.approx(m / (m + 1), rel=1e-6)


def test_chain_secant_expansion_thermal_stress_and_stiffness():
    """At constant σ the chain's gap grows with the radii and its overlaps shrink: β > α;
    β equals (∂σ/∂T)_L/(∂σ/∂ε)_T from the fixed-gap and fixed-temperature increments."""
    base = lone_column(N, R, (6e6 / C_N) ** (2 / 3))
    area = 4 * R**2
    kw = {"area": area, "lateral": "locked"}
    p_ref, r_ref = state_at_stress(base, STAINLESS_304, 1e6, T_REF, T_REF, **kw)
    p_hot, _ = state_at_stress(base, STAINLESS_304, 1e6, T_REF + 1.0, T_REF, **kw)
    beta = secant_expansion(p_ref.gap, p_hot.gap, T_REF, T_REF + 1.0)
    # the chain's gap is 2NR(1+αΔT) − overlaps; the overlaps shrink: β slightly above α
    assert ALPHA < beta < 1.01 * ALPHA
    heated = solve_network(
        p_ref, STAINLESS_304, T_REF + 1, T_REF + 1, t_ref=T_REF, path="sudden", lateral="locked"
    )
    dsig = thermal_stress_coefficient(r_ref.force_N / area, heated.force_N / area, T_REF, T_REF + 1)
    squeezed = solve_network(
        p_ref.__class__(
            p_ref.positions * [1 - 1e-6, 1, 1],
            p_ref.radii_ref,
            p_ref.types,
            p_ref.box_lo,
            (p_ref.gap * (1 - 1e-6), 4 * R, 4 * R),
            p_ref.periodic,
        ),
        STAINLESS_304,
        T_REF,
        T_REF,
        t_ref=T_REF,
        path="sudden",
        lateral="locked",
    )
    m = oedometric_stiffness(
        r_ref.force_N / area, squeezed.force_N / area, p_ref.gap, p_ref.gap * (1 - 1e-6)
    )
    assert dsig > 0
    assert m > 0
    # tangent identity β = (∂σ/∂T)_L / (∂σ/∂ε)_T; the 1 K secant moves the overlap by
    # αΔT/ε_c ≈ 3 %, so the identity holds to that order only (measured 0.6 %)
    assert dsig / m == pytest.approx(beta, rel=1e-2)


def test_conductivity_of_a_chain_is_positive_and_definitions_refuse_degenerate_input():
    base = lone_column(N, R, 0.005)
    r = solve_network(base, STAINLESS_304, T_REF, T_REF + 10, path="sudden", lateral="locked")
    k = conductivity(r, 4 * R**2, base.gap)
    assert 0 < k < STAINLESS_304.conductivity
    with pytest.raises(ParameterError):
        secant_expansion(1.0, 1.0, 300.0, 300.0)
    with pytest.raises(ParameterError):
        oedometric_stiffness(1.0, 2.0, 1.0, 1.0)
    with pytest.raises(ParameterError):
        thermal_stress_coefficient(1.0, 2.0, 300.0, 300.0)


def test_constant_stress_contact_changes_count_pairs_by_identity():
    """The chain keeps its N − 1 pair contacts at constant σ (no change); ``pair_changes``
    counts a contact swapped for another as two changes even when the count is unchanged."""
    base = lone_column(N, R, (6e6 / C_N) ** (2 / 3))
    props = measure(
        base, STAINLESS_304, 1e6, T_REF + 40.0, T_REF, packing_fraction=0.52,
        coordination=6.0, area=4 * R**2, lateral="locked",
    )  # fmt: skip
    assert props.pair_contacts == N - 1
    assert props.constant_stress_changes == 0
    state = solve_network(base, STAINLESS_304, T_REF, T_REF, lateral="locked", path="sudden")
    assert pair_changes(state, state) == 0
    swapped = dataclasses.replace(state, pairs=np.array([[1, 0], *state.pairs[1:-1], [0, 5]]))
    assert swapped.pairs.shape == state.pairs.shape
    assert pair_changes(state, swapped) == 2  # (4, 5) gone, (0, 5) new; (1, 0) is (0, 1)


def test_chain_heating_path_does_not_depend_on_its_steps():
    """The chain never rearranges: its constant-σ state at ΔT = 1000 K is the same reached in
    one step or in 20 steps of 50 K (and Eq 22's calibration holds on both)."""
    base = lone_column(N, R, (6 * 3e6 / C_N) ** (2 / 3))
    kw = {"area": 4 * R**2, "lateral": "locked"}
    one, _ = state_at_stress(
        base, STAINLESS_304, 3e6, T_REF + 1000, T_REF, heating_step=1000.0, **kw
    )
    steps, _ = state_at_stress(base, STAINLESS_304, 3e6, T_REF + 1000, T_REF, **kw)
    assert steps.gap == pytest.approx(one.gap, rel=1e-12)
    direct, _ = state_at_stress(base, STAINLESS_304, 3e6, T_REF + 1000, T_REF, path="direct", **kw)
    assert direct.gap == pytest.approx(one.gap, rel=1e-12)
    with pytest.raises(ParameterError, match="path"):
        state_at_stress(base, STAINLESS_304, 3e6, T_REF + 1000, T_REF, path="sideways", **kw)


def test_heated_random_bed_snaps_through_a_branch_end(monkeypatch):
    """Generated bed n = 30, seed 4 at 10 MPa heated to 800 K: on the way σ(L) jumps across
    σ (contacts open) and the bed held at σ snaps to the state past the jump; without snaps
    there is no constant-σ state, and the error says so."""
    bed = generate_packing(PackingSpec(n=30, seed=4, stress=1e7)).packing
    stats = packing_statistics(bed, STAINLESS_304)
    kw = {"packing_fraction": stats.packing_fraction, "coordination": stats.coordination}
    props = measure(bed, STAINLESS_304, 1e7, T_REF + 500.0, T_REF, **kw)
    assert props.beta > ALPHA
    assert props.constant_stress_changes > 0.1 * props.pair_contacts  # a rearranged state
    assert props.snaps >= 1
    monkeypatch.setattr(effective_properties, "MAX_SNAPS", 0)
    with pytest.raises(RuntimeError, match="passed 0 branch ends in one heating step"):
        measure(bed, STAINLESS_304, 1e7, T_REF + 500.0, T_REF, **kw)


def test_a_heating_step_that_fails_is_done_as_two_halves():
    """A step whose gap search fails (here: the network solve of its first iterate does not
    converge) is done as two halves, and the path records it: the state is the one the path
    of half the heating step reaches, bit for bit; a step that fails at every size raises
    after ``STEP_SPLITS`` halvings, the last failure's error."""
    bed = generated_bed()
    solve = effective_properties.network_solver(STAINLESS_304)
    t = T_REF + 40.0
    failed: list[float] = []

    def fails_once_at_t(p, t1, t2, t_ref):
        if t1 == t and not failed:
            failed.append(t1)
            raise NetworkConvergenceError("does not converge (this test's solver)")
        return solve(p, t1, t2, t_ref)

    events: list[tuple[float, str]] = []
    split, _ = state_at_stress(
        bed, STAINLESS_304, 1e6, t, T_REF, solver=fails_once_at_t, events=events
    )
    assert failed == [t]
    assert events == [(t, "split")]  # a row's path_splits
    halves, _ = state_at_stress(bed, STAINLESS_304, 1e6, t, T_REF, heating_step=20.0)
    assert split.gap == halves.gap
    assert np.array_equal(split.positions, halves.positions)
    tried: list[float] = []

    def never_above_t_ref(p, t1, t2, t_ref):
        if t1 > T_REF:
            tried.append(t1)
            raise NetworkConvergenceError(f"does not converge at {t1} K (this test's solver)")
        return solve(p, t1, t2, t_ref)

    with pytest.raises(NetworkConvergenceError, match=f"at {T_REF + 5.0} K"):
        state_at_stress(bed, STAINLESS_304, 1e6, t, T_REF, solver=never_above_t_ref)
    assert tried == [t, T_REF + 20.0, T_REF + 10.0, T_REF + 5.0]  # 3 halvings, then given up
    assert effective_properties.STEP_SPLITS == 3


def test_a_failing_step_of_a_real_path_is_halved_and_the_bed_reaches_its_state(monkeypatch):
    """The stored n = 30 bed at 1 MPa heated to 800 K (50 K steps, the network solver): the
    step to 550 K does not converge (measured: force residual 1.2 after 210 iterations) and
    ended the state; done as two halves it converges, and the bed reaches 800 K carrying σ
    past a snap and a collapse (measured L/L_ref − 1 = −1.45e-2: it settles)."""
    bed = generated_bed()
    events: list[tuple[float, str]] = []
    p, state = state_at_stress(bed, STAINLESS_304, 1e6, 800.0, T_REF, events=events)
    assert (550.0, "split") in events
    assert {kind for _, kind in events} == {"snap", "split", "collapse"}
    assert state.force_N / p.cross_section == pytest.approx(1e6, rel=1e-9)
    assert p.gap / bed.gap - 1.0 == pytest.approx(-1.4536e-2, rel=1e-2)
    monkeypatch.setattr(effective_properties, "STEP_SPLITS", 0)
    with pytest.raises(NetworkConvergenceError, match="at wall temperatures 550 K"):
        state_at_stress(bed, STAINLESS_304, 1e6, 800.0, T_REF)


def test_a_dead_load_reaches_the_searched_state_unless_the_bed_rearranges():
    """The stored n = 30 bed at 1 MPa: heated to 340 K (1 pair contact changed) a dead load
    on the hot wall gives the searched β; heated to 800 K the searched path snaps, collapses
    and halves a step (measured: β = −1.68 α, ``test_a_failing_step_of_a_real_path…``),
    the dead load's descent passes none and ends elsewhere (measured: β = 1.535 α, 25 pair
    contacts changed), carrying σ either way. A given solver is refused under a dead load."""
    bed = generated_bed()
    stats = packing_statistics(bed, STAINLESS_304)
    kw = {"packing_fraction": stats.packing_fraction, "coordination": stats.coordination}
    searched = measure(bed, STAINLESS_304, 1e6, 340.0, T_REF, **kw)
    held = measure(bed, STAINLESS_304, 1e6, 340.0, T_REF, hold="dead-load", **kw)
    assert held.beta == pytest.approx(searched.beta, rel=1e-8)
    assert held.alpha_tilde == pytest.approx(searched.alpha_tilde, rel=1e-8)
    assert held.stiffness == pytest.approx(searched.stiffness, rel=1e-6)
    hot = measure(bed, STAINLESS_304, 1e6, 800.0, T_REF, hold="dead-load", **kw)
    assert (hot.snaps, hot.collapses, hot.splits) == (0, 0, 0)
    assert hot.beta / ALPHA == pytest.approx(1.5347, rel=1e-3)
    assert hot.constant_stress_changes == 25
    solver = effective_properties.dead_load_solver(STAINLESS_304, 1e6)
    p, state = solver(bed, T_REF)
    assert state.force_N / p.cross_section == pytest.approx(1e6, rel=1e-9)
    assert p.gap == state.walls_m[1]
    with pytest.raises(ParameterError, match="hold 'dead-load' is the network solver's own"):
        measure(
            bed,
            STAINLESS_304,
            1e6,
            340.0,
            T_REF,
            hold="dead-load",
            solver=effective_properties.network_solver(STAINLESS_304),
            **kw,
        )


def test_a_dead_load_step_that_fails_is_done_as_two_halves():
    """A dead-load heating step whose descent fails is halved like a searched one: the state
    is the one of the path with half the step, bit for bit."""
    bed = generated_bed()
    held = dead_load_solver(STAINLESS_304, 1e6)
    t = T_REF + 40.0
    failed: list[float] = []

    def fails_once_at_t(p, temperature):
        if temperature == t and not failed:
            failed.append(temperature)
            raise NetworkConvergenceError("does not converge (this test's solver)")
        return held(p, temperature)

    events: list[tuple[float, str]] = []
    split, _ = state_at_stress(
        bed, STAINLESS_304, 1e6, t, T_REF, held=fails_once_at_t, events=events
    )
    assert failed == [t]
    assert events == [(t, "split")]
    halves, _ = state_at_stress(bed, STAINLESS_304, 1e6, t, T_REF, heating_step=20.0, held=held)
    assert split.gap == halves.gap
    assert np.array_equal(split.positions, halves.positions)


def test_tangents_at_the_heated_state_are_that_state_measured_as_its_own_reference():
    """``tangents="state"``: (∂σ/∂T)_L, (∂σ/∂ε)_T and k_eff at (σ, T) are those of the heated
    constant-σ state measured as a bed of its own at T_ref' = T (radii R(T)). The squeeze and
    the wall difference are the same solves; the fixed-gap heating grows the radii by
    R_ref α dt in the one and R(T) α dt in the other, (1 + αΔT) apart (6.8e-4 at 40 K). β, α̃
    do not depend on the choice; on this bed the choice moves the stiffness by 6.6 %
    (docs/assumptions.md RB12)."""
    bed = generated_bed()
    stats = packing_statistics(bed, STAINLESS_304)
    fabric = {"packing_fraction": stats.packing_fraction, "coordination": stats.coordination}
    t = T_REF + 40.0
    ref = measure(bed, STAINLESS_304, 1e6, t, T_REF, **fabric)
    state = measure(bed, STAINLESS_304, 1e6, t, T_REF, tangents="state", **fabric)
    assert (ref.tangent_temperature, state.tangent_temperature) == (T_REF, t)
    assert (state.beta, state.alpha_tilde) == (ref.beta, ref.alpha_tilde)
    assert abs(state.stiffness / ref.stiffness - 1.0) > 0.03
    heated, _ = state_at_stress(bed, STAINLESS_304, 1e6, t, T_REF, rtol=1e-9)
    own = measure(heated, STAINLESS_304, 1e6, t + 40.0, t, **fabric)
    assert own.tangent_temperature == t
    assert state.stiffness == pytest.approx(own.stiffness, rel=1e-8)  # measured 1.1e-10
    assert state.conductivity == pytest.approx(own.conductivity, rel=1e-8)  # 4e-13
    # the heating's ΔR ratio (1 + αΔT) to first order: measured 1.6e-5 beyond it
    assert state.thermal_stress_coefficient * (1 + ALPHA * 40.0) == pytest.approx(
        own.thermal_stress_coefficient, rel=5e-5
    )
    with pytest.raises(ParameterError, match="tangents"):
        measure(bed, STAINLESS_304, 1e6, t, T_REF, tangents="heated", **fabric)


def test_a_box_growing_with_the_grains_scales_the_bed_and_gives_beta_alpha():
    """α_box = α: the heated state is the T_ref state scaled by 1 + αΔT in x, y and z (Hertz
    forces grow as s², the cross-section too, so σ is carried unchanged): β = α, every
    contact strain grows by s (ε_c with R_ref) and no contact changes; the rigid box (the
    default) gives β ≈ 2α on this bed (docs/assumptions.md RB13)."""
    bed = generated_bed()
    stats = packing_statistics(bed, STAINLESS_304)
    fabric = {"packing_fraction": stats.packing_fraction, "coordination": stats.coordination}
    dt = 40.0
    grown = measure(bed, STAINLESS_304, 1e6, T_REF + dt, T_REF, box_expansion=ALPHA, **fabric)
    assert grown.beta / ALPHA == pytest.approx(1.0, abs=1e-8)  # measured 3e-12
    assert grown.contact_strain_ratio == pytest.approx(1 + ALPHA * dt, rel=1e-8)
    assert grown.constant_stress_changes == 0
    # the fixed-gap heating in the grown box, σ over its own cross-section (over the unheated
    # one it would read 2α σ = 35 Pa/K, 0.16 %, higher): measured 1.00358
    tangent = grown.thermal_stress_coefficient / grown.stiffness / ALPHA
    assert tangent == pytest.approx(1.0035766, rel=2e-4)
    # K = σ_lat/σ of a scaled state is the T_ref state's, which is the stored packing's own
    assert grown.lateral_stress_ratio == pytest.approx(grown.lateral_stress_ratio_ref, rel=1e-8)
    own = stats.lateral_stress / stats.wall_stress
    assert grown.lateral_stress_ratio_ref == pytest.approx(own, rel=1e-8)
    rigid = measure(bed, STAINLESS_304, 1e6, T_REF + dt, T_REF, **fabric)
    assert rigid.beta > 1.5 * ALPHA
    assert grown.stiffness == rigid.stiffness  # the tangents at T_ref: the same state
    schema = yaml.safe_load(SCHEMA.read_text())["properties"]["random"]["properties"]
    box = schema["box_expansion"]
    assert (box["minimum"], box["maximum"]) == (-MAX_BOX_EXPANSION, MAX_BOX_EXPANSION)
    with pytest.raises(ParameterError, match=r"box_expansion must lie in \[-0.0001, 0.0001\]"):
        measure(bed, STAINLESS_304, 1e6, T_REF + dt, T_REF, box_expansion=2e-4, **fabric)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 2.0), st.floats(0.5, 2.0))
def test_with_width_scales_the_lateral_coordinates_only(sy, sz):
    """``with_width``: y, z of every centre scaled about box_lo by the new widths' ratio,
    x and the gap unchanged, so fractional lateral coordinates are kept."""
    bed = generated_bed()
    widths = (float(bed.lengths[1] * sy), float(bed.lengths[2] * sz))
    wide = effective_properties.with_width(bed, widths)
    np.testing.assert_array_equal(wide.positions[:, 0], bed.positions[:, 0])
    assert wide.gap == bed.gap
    np.testing.assert_allclose(wide.lengths[1:], widths, rtol=1e-15)
    lo = np.asarray(bed.box_lo)[1:]
    before = (bed.positions[:, 1:] - lo) / bed.lengths[1:]
    after = (wide.positions[:, 1:] - lo) / wide.lengths[1:]
    np.testing.assert_allclose(after, before, rtol=1e-12, atol=1e-15)


def test_the_gap_search_reads_an_unjammed_gap_as_zero_stress():
    """A chain started at a gap where no contact is closed (the solver raises
    ``UnjammedError``) has σ(L) = 0 there: the search brackets from it and finds the same
    state as from a gap that carries load (docs/assumptions.md RB8)."""
    kw = {"area": 4 * R**2, "lateral": "locked"}
    loaded = lone_column(N, R, (6 * 1e6 / C_N) ** (2 / 3))
    loose = effective_properties.with_gap(loaded, 2 * N * R * 1.001)  # nothing touches
    with pytest.raises(effective_properties.UnjammedError):
        solve_network(loose, STAINLESS_304, T_REF, T_REF, lateral="locked")
    want, _ = state_at_stress(loaded, STAINLESS_304, 1e6, T_REF, T_REF, **kw)
    got, state = state_at_stress(loose, STAINLESS_304, 1e6, T_REF, T_REF, **kw)
    assert got.gap == pytest.approx(want.gap, rel=1e-12)
    assert state.force_N / (4 * R**2) == pytest.approx(1e6, rel=1e-9)
    assert np.isnan(effective_properties.lateral_ratio(got, STAINLESS_304))  # not periodic


def test_rearrangement_table_counts_each_path_and_names_its_failures():
    """One group per (method, n, σ, T, heating step, hold, box): reached, rearranged, shortened
    (β < 0) and failed rows add up to the states, each failure by its reason; the changed
    fraction and K are over the reached rows."""
    bed = generated_bed()
    spec = PackingSpec(n=30, seed=1, stress=1e6)
    (row,) = random_states({1e6: (bed, spec)}, [T_REF + 40.0], T_REF)
    assert (row["path_snaps"], row["path_collapses"], row["path_splits"]) == (0, 0, 0)
    collapsed = {**row, "seed": 2, "beta_per_K": -0.4 * ALPHA, "rearranged": True}
    collapsed["path_collapses"], collapsed["path_splits"] = 1, 2
    collapsed["constant_stress_changes"] = row["pair_contacts"] // 2
    # a failed row as _row leaves it: NaN numbers, −1 counts (its K far off, to be seen)
    unmeasured = {"beta_per_K": np.nan, "pair_contacts": -1, "constant_stress_changes": -1}
    unmeasured |= {"lateral_stress_ratio": 50.0, "rearranged": None, "path_collapses": -1}
    errors = {
        3: "UnjammedError: the bed unloaded as it relaxed",
        4: "RuntimeError: the bed passed 5 branch ends in one heating step",
        5: "UnjammedError: no cluster of load-bearing particles",
    }
    failures = [{**row, **unmeasured, "seed": k, "error": e} for k, e in errors.items()]
    other = {**row, "stress_Pa": 1e7}  # another group
    table = pd.DataFrame([row, collapsed, *failures, other])
    got = rearrangement_table(table)
    assert len(got) == 2
    first = got.iloc[0]
    assert (first["states"], first["reached"], first["failed"]) == (5, 2, 3)
    assert (first["rearranged"], first["shortened"], first["collapsed"]) == (1, 1, 1)
    assert (first["snapped"], first["split"]) == (0, 1)
    assert first["failure_reasons"] == "snaps 1; unjams 2"
    fractions = [row["constant_stress_changes"] / row["pair_contacts"], 0.5]
    assert first["changed_fraction_max"] == pytest.approx(max(fractions), rel=0.02)
    assert first["lateral_stress_ratio_mean"] == pytest.approx(row["lateral_stress_ratio"])
    assert first["changed_fraction_median"] > 0.0  # the failures' −1/−1 left out
    assert (got.iloc[1]["states"], got.iloc[1]["failure_reasons"]) == (1, "")


def test_random_rows_hold_sigma_as_asked_and_say_so():
    """``random_states(hold=…)``: the stored bed's 340 K row under the search and under the
    dead load, the same β (no rearrangement), ``stress_hold`` naming each; the
    rearrangements table keeps them apart."""
    bed = generated_bed()
    spec = PackingSpec(n=30, seed=1, stress=1e6)
    (searched,) = random_states({1e6: (bed, spec)}, [T_REF + 40.0], T_REF)
    (held,) = random_states({1e6: (bed, spec)}, [T_REF + 40.0], T_REF, hold="dead-load")
    assert (searched["stress_hold"], held["stress_hold"]) == ("search", "dead-load")
    assert held["error"] == ""
    assert held["beta_per_K"] == pytest.approx(searched["beta_per_K"], rel=1e-8)
    assert len(rearrangement_table(pd.DataFrame([searched, held]))) == 2


def test_a_heated_bed_that_collapses_settles_and_carries_its_stress_again():
    """The stored n = 100 bed at 1 MPa heated to 350 K in one step: σ(L) falls from
    1.10 MPa to 0 across a branch end (the gap beyond it unjams the bed), the bed held at σ
    collapses, and the search goes on from the solver's unjammed positions to a smaller gap
    that carries σ: shorter than at 300 K (measured L/L_ref − 1 = −2.9e-4), one collapse
    in ``events``. Before, the state ended in ``UnjammedError``."""
    bed = read_data(COLLAPSING_BED).packing
    events: list[tuple[float, str]] = []
    p, state = state_at_stress(bed, STAINLESS_304, 1e6, 350.0, T_REF, events=events)
    assert events == [(350.0, "collapse")]
    assert p.gap / bed.gap - 1.0 == pytest.approx(-2.9078e-4, rel=1e-3)
    assert state.force_N / bed.cross_section == pytest.approx(1e6, rel=1e-9)
