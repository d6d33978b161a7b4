"""The sticking-limit tangent response (``analysis.models.sticking``): without springs it is
the network solver's tangent, with them it is invariant under the bed's symmetries and
stiffer; the real engines' frictional increments meet it in ``test_dem_friction.py``."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_beds import generated_bed

from analysis.geometry.generate import PackingSpec
from analysis.geometry.packing import Packing
from analysis.materials import STAINLESS_304
from analysis.models.effective_properties import with_gap
from analysis.models.network import NetworkResult, solve_network
from analysis.models.sticking import mindlin_modulus, tangent_response
from analysis.report.claims import random_bed_claims
from analysis.report.random_beds import COLUMNS, random_states
from analysis.validation import ParameterError

T_REF = 300.0


@cache
def bed() -> tuple[Packing, NetworkResult]:
    """The stored n = 30, seed 1 bed at 1 MPa and its network state at T_ref."""
    packing = generated_bed()
    return packing, solve_network(packing, STAINLESS_304, T_REF, T_REF, t_ref=T_REF)


def stress(packing: Packing, t: float) -> float:
    state = solve_network(packing, STAINLESS_304, t, t, t_ref=T_REF, path="quasi-static")
    return state.force_N / packing.cross_section


def test_mindlin_modulus_of_one_material():
    """G* = E/(4 (2 − ν)(1 + ν)) for two bodies of one material (k_t = 8 G* a)."""
    e, nu = 193e9, 0.29
    assert mindlin_modulus(e, nu, e, nu) == pytest.approx(e / (4 * (2 - nu) * (1 + nu)), 1e-14)


def test_frictionless_tangent_is_the_network_solvers():
    """Central differences of the network solver's states (±1e-3 K, ±1e-8 in strain)
    against the linear response without springs; both squeezes are one problem then."""
    packing, state = bed()
    smooth = tangent_response(packing, state, STAINLESS_304, sticking=False)
    h = 1e-3
    dsig = (stress(packing, T_REF + h) - stress(packing, T_REF - h)) / (2 * h)
    assert smooth.thermal_stress_coefficient_Pa_per_K == pytest.approx(dsig, rel=1e-6)
    e = 1e-8
    squeezed, opened = (with_gap(packing, packing.gap * (1 - s)) for s in (e, -e))
    modulus = (stress(squeezed, T_REF) - stress(opened, T_REF)) / (2 * e)
    assert smooth.stiffness_Pa == pytest.approx(modulus, rel=1e-5)
    assert smooth.reset_stiffness_Pa == pytest.approx(smooth.stiffness_Pa, rel=1e-9)


def test_springs_stiffen_the_bed_and_the_pushed_wall_most():
    """Sticking contacts resist the non-affine relaxation (reset squeeze) and, pushed by
    the wall, the affine shear as well: oedometric > reset > frictionless; the measured
    values of this bed (1.600 and 1.292 times the frictionless stiffness)."""
    packing, state = bed()
    smooth = tangent_response(packing, state, STAINLESS_304, sticking=False)
    rough = tangent_response(packing, state, STAINLESS_304, sticking=True)
    assert rough.stiffness_Pa / smooth.stiffness_Pa == pytest.approx(1.5998, abs=1e-3)
    assert rough.reset_stiffness_Pa / smooth.stiffness_Pa == pytest.approx(1.2920, abs=1e-3)
    ratio = rough.thermal_stress_coefficient_Pa_per_K / smooth.thermal_stress_coefficient_Pa_per_K
    assert ratio == pytest.approx(0.9348, abs=1e-3)
    assert rough.tangent_beta_per_K < rough.reset_tangent_beta_per_K < smooth.tangent_beta_per_K


def _moved(packing: Packing, state: NetworkResult, dy: float, dz: float, mirror: bool):
    """The bed shifted laterally by (dy, dz) (periodic) and, with ``mirror``, reflected
    x → L − x (the walls swapped): the same bed."""
    width = np.asarray(packing.box_hi) - np.asarray(packing.box_lo)
    pos = np.array(state.positions_m)
    pos[:, 1] = packing.box_lo[1] + (pos[:, 1] - packing.box_lo[1] + dy * width[1]) % width[1]
    pos[:, 2] = packing.box_lo[2] + (pos[:, 2] - packing.box_lo[2] + dz * width[2]) % width[2]
    if mirror:
        pos[:, 0] = packing.box_lo[0] + packing.box_hi[0] - pos[:, 0]
    moved = packing.with_positions(pos)
    return moved, solve_network(moved, STAINLESS_304, T_REF, T_REF, t_ref=T_REF)


@settings(max_examples=6, deadline=None)
@given(
    st.floats(0.0, 1.0, exclude_max=True),
    st.floats(0.0, 1.0, exclude_max=True),
    st.booleans(),
)
def test_response_does_not_depend_on_where_the_bed_sits(dy, dz, mirror):
    """A lateral periodic shift and the swap of the walls leave every tangent unchanged."""
    packing, state = bed()
    base = tangent_response(packing, state, STAINLESS_304, sticking=True)
    moved = tangent_response(*_moved(packing, state, dy, dz, mirror), STAINLESS_304, sticking=True)
    for field in dataclasses.fields(base):
        if field.name != "sticking":
            assert getattr(moved, field.name) == pytest.approx(getattr(base, field.name), 1e-7)


def test_a_gradient_state_is_refused():
    packing, _ = bed()
    hot = solve_network(packing, STAINLESS_304, T_REF, T_REF + 5.0, t_ref=T_REF)
    with pytest.raises(ParameterError, match="uniform temperature"):
        tangent_response(packing, hot, STAINLESS_304, sticking=True)


def test_random_rows_carry_the_sticking_limit_and_its_claim():
    """The effective-properties rows of a random packing carry the sticking limit's ratios
    at T_ref (the same at every T of the state), and the random claims judge them."""
    packing, state = bed()
    spec = PackingSpec(n=30, seed=1, stress=1e6)
    rows = random_states({1e6: (packing, spec)}, [301.0, 340.0], T_REF)
    smooth = tangent_response(packing, state, STAINLESS_304, sticking=False)
    rough = tangent_response(packing, state, STAINLESS_304, sticking=True)
    expected = rough.tangent_beta_per_K / smooth.tangent_beta_per_K
    for row in rows:
        assert row["sticking_beta_ratio"] == pytest.approx(expected, rel=1e-9)
        assert row["sticking_stiffness_ratio"] == pytest.approx(1.5998, abs=1e-3)
    table = pd.DataFrame(rows).reindex(columns=list(COLUMNS))
    claims = random_bed_claims(table).set_index("claim")
    claim = claims.loc["sticking_friction_moves_beta"]
    assert claim["found"] == pytest.approx(expected - 1.0, rel=1e-9)
    assert bool(claim["holds"])  # × 0.584: friction moves β by 42 %


def test_response_does_not_depend_on_the_size_of_the_spheres():
    """A bed scaled by 10⁻³ (radii, positions, box: the same stresses and strains) has the
    same tangents: translations and rotations (carried as R̄ θ) are regularised alike."""
    packing, state = bed()
    c = 1e-3
    small = dataclasses.replace(
        packing,
        positions=np.asarray(packing.positions) * c,
        radii_ref=np.asarray(packing.radii_ref) * c,
        box_lo=tuple(np.asarray(packing.box_lo) * c),
        box_hi=tuple(np.asarray(packing.box_hi) * c),
    )
    tiny = solve_network(small, STAINLESS_304, T_REF, T_REF, t_ref=T_REF)
    for sticking in (False, True):
        base = tangent_response(packing, state, STAINLESS_304, sticking=sticking)
        scaled = tangent_response(small, tiny, STAINLESS_304, sticking=sticking)
        for field in dataclasses.fields(base):
            if field.name != "sticking":
                assert getattr(scaled, field.name) == pytest.approx(getattr(base, field.name), 1e-6)


def test_states_the_model_does_not_describe_are_refused():
    """A frictionless state with a negative stiffness mode has no tangent (the springs'
    response is still defined); forces of another material's Hertz law are refused."""
    packing, state = bed()
    unstable = dataclasses.replace(state, min_eigenvalue_N_m=-1.0)
    with pytest.raises(ParameterError, match="not a stable minimum"):
        tangent_response(packing, unstable, STAINLESS_304, sticking=False)
    assert tangent_response(packing, unstable, STAINLESS_304, sticking=True).stiffness_Pa > 0
    soft = dataclasses.replace(STAINLESS_304, youngs_modulus=0.5 * STAINLESS_304.youngs_modulus)
    with pytest.raises(ParameterError, match="not Hertz forces"):
        tangent_response(packing, state, soft, sticking=True)
