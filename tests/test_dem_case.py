"""DEM cases in parts, their serialisation, the numerics from the contact network."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_beds import jammed_bed

from analysis.dem import numerics
from analysis.dem.api import check_case, lattice_case
from analysis.dem.case import DEMCase, Laws, Loads, PackingBed, RunControl
from analysis.dem.numerics import choose_numerics, contact_state
from analysis.dem.result import convergence_metrics
from analysis.geometry.lattice import SimpleCubic
from analysis.geometry.network import ContactNetwork
from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain, solve_pma
from analysis.validation import ParameterError


def _case(**kw):
    base = {"strain": 0.05, "t_cold": 300.0, "t_hot": 1300.0}
    return check_case(DEMCase.lattice(**{**base, **kw}), "lammps")


def test_defaults_and_parts():
    case = _case()
    assert case.bed.n_particles == 10
    assert case.bed.columns == (1, 1)
    assert case.t_ref == 300.0  # defaults to T1
    assert case.gap == pytest.approx(0.019)
    assert case.lateral == "locked"
    assert case.conductance == "batchelor-obrien"  # the engine's own law
    assert _case(columns=[4, 4]).bed.columns == (4, 4)
    assert (
        check_case(
            DEMCase.lattice(strain=0.01, t_cold=300.0, t_hot=400.0), "liggghts"
        ).laws.conductance
        == "liggghts"
    )
    with pytest.raises(ParameterError, match="not resolved"):
        _ = DEMCase.lattice(strain=0.01, t_cold=300.0, t_hot=400.0).conductance


def test_round_trip_through_json():
    case = _case(columns=(2, 3), wall="rigid", tolerance=1e-8, max_steps=5000, lateral_pitch=2.5e-3)
    back = DEMCase.from_dict(json.loads(json.dumps(case.to_dict())))
    assert back.to_dict() == case.to_dict()
    packing = SimpleCubic(4, 3, 3, 1e-3, 0.01).packing()
    bed = DEMCase(
        PackingBed(packing, "x.data"), Loads(300.0, 500.0), Laws(conductance="arithmetic")
    )
    back = DEMCase.from_dict(json.loads(json.dumps(bed.to_dict())), packing)
    assert back.to_dict() == bed.to_dict()
    other = SimpleCubic(4, 3, 3, 1e-3, 0.02).packing()
    with pytest.raises(ParameterError, match="sha256"):
        DEMCase.from_dict(bed.to_dict(), other)
    with pytest.raises(ParameterError, match="needs its packing"):
        DEMCase.from_dict(bed.to_dict())


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"strain": 0.0}, "strain"),
        ({"strain": 1.0}, "strain"),
        ({"strain": math.nan}, "strain"),
        ({"t_cold": 0.0}, "t_cold"),
        ({"t_hot": math.inf}, "t_hot"),
        ({"t_ref": -1.0}, "t_ref"),
        ({"wall": "soft"}, "wall"),
        ({"conductance": "fourier"}, "conductance"),
        ({"n_particles": 0}, "n_particles"),
        ({"n_particles": 2.5}, "n_particles"),
        ({"columns": (1,)}, "columns"),
        ({"columns": (0, 1)}, "ny"),
        ({"radius": 0.0}, "radius"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": 1e-15}, "tolerance"),
        ({"heat_tolerance": 1e-13}, "heat_tolerance must be >= 1e-12"),
        ({"heat_tolerance": 1.0}, "heat_tolerance"),
        ({"max_steps": 0}, "max_steps"),
        ({"expansion_every": -1}, "expansion_every"),
        ({"heat_capacity_scale": -1.0}, "heat_capacity_scale"),
        ({"thermal_safety": 1.0}, "thermal_safety"),
        ({"timestep_safety": 0.0}, "timestep_safety"),
        ({"material": "304ss"}, "material"),
        ({"t_ref": 1300.0, "t_cold": 300.0, "strain": 0.001}, "do not fill the gap"),
    ],
)
def test_invalid_parameters_are_rejected(kw, match):
    with pytest.raises(ParameterError, match=match):
        DEMCase.lattice(**{"strain": 0.05, "t_cold": 300.0, "t_hot": 1300.0, **kw})


def test_engine_names_and_pipeline_params_are_checked():
    with pytest.raises(ParameterError, match="engine"):
        check_case(DEMCase.lattice(strain=0.01, t_cold=300.0, t_hot=400.0), "gromacs")
    params = {"n_particles": 4, "columns": [1, 1], "radius": 1e-3, "material": "304ss",
              "strain": 0.01, "t_cold": 300.0, "t_hot": 400.0, "t_ref": 300.0,
              "wall": "same", "conductance": "liggghts", "tolerance": 1e-6, "max_steps": None}  # fmt: skip
    assert lattice_case("liggghts", params).conductance == "liggghts"
    with pytest.raises(ParameterError, match="cannot represent it"):
        lattice_case("lammps", params)
    with pytest.raises(ParameterError, match="n_particles >= 2"):
        lattice_case("liggghts", {**params, "n_particles": 1})
    with pytest.raises(ParameterError, match="wall 'rigid' is not supported"):
        lattice_case("liggghts", {**params, "wall": "rigid"})


def test_contact_state_of_a_chain_is_hertz():
    """At the affine positions the chain's overlaps are R ε (walls) and 2 R ε (pairs)."""
    case = _case(t_hot=300.0)
    network = ContactNetwork.build(case.packing)
    r = case.packing.radii_ref
    state = contact_state(case, network, case.packing.positions, r)
    walls = state.j < 0
    assert np.allclose(state.overlap_m[walls], 0.05e-3, rtol=1e-12)
    assert np.allclose(state.overlap_m[~walls], 0.1e-3, rtol=1e-12)
    assert np.allclose(state.stiffness_N_m, 1.5 * state.force_N / state.overlap_m, rtol=1e-12)
    assert np.all(state.normal[:, 0] == pytest.approx(1.0))


@settings(max_examples=25, deadline=None)
@given(
    strain=st.floats(0.001, 0.2),
    dt=st.floats(0.0, 1500.0),
    n=st.integers(1, 200),
    safety=st.floats(0.05, 0.95),
    every=st.integers(1, 50),
)
def test_numerics_respect_their_bounds(strain, dt, n, safety, every):
    case = _case(strain=strain, t_hot=300.0 + dt, n_particles=n, thermal_safety=safety,
                 expansion_every=every)  # fmt: skip
    num = choose_numerics(case)
    # explicit integrator at a quarter of its bound 2/ω_max, heat update at `safety` of its
    assert num.timestep_s * num.omega_max_rad_s == pytest.approx(2 * case.control.timestep_safety)
    assert num.thermal_stability == pytest.approx(2 * safety)
    assert num.heat_capacity_J_kgK == pytest.approx(
        STAINLESS_304.heat_capacity * num.heat_capacity_scale
    )
    # drag critical for the lowest mode
    assert num.damping_kg_s == pytest.approx(2 * num.mass_kg * num.omega_min_rad_s)
    assert num.omega_min_rad_s <= num.omega_max_rad_s
    assert num.window_steps % every == 0
    assert num.max_steps % num.window_steps == 0
    slowest = max(num.tau_thermal_s, num.tau_mechanical_s) / num.timestep_s
    assert num.window_steps >= min(0.5 * slowest, num.max_steps)
    assert num.initial_temperature_K.min() >= 300.0
    assert num.initial_temperature_K.max() <= 300.0 + dt + 1e-9


def test_lowest_mode_of_uniform_chain_is_analytic():
    """Equal springs k between fixed ends: ω_1 = 2 √(k/m) sin(π/(2(N+1)))."""
    case = _case(t_hot=300.0, wall="rigid")
    num = choose_numerics(case)
    state = contact_state(case, ContactNetwork.build(case.packing), case.packing.positions,
                          case.packing.radii_ref)  # fmt: skip
    k = state.stiffness_N_m
    s = math.sin(math.pi / 22)
    assert 2 * math.sqrt(k.min() / num.mass_kg) * s <= num.omega_min_rad_s
    assert num.omega_min_rad_s <= 2 * math.sqrt(k.max() / num.mass_kg) * s


def test_lowest_mode_of_a_random_bed_is_its_hessians():
    """ω_min² is the smallest non-zero eigenvalue of M^{-1} Σ_c k_c n nᵀ over x, y, z of the
    load-bearing particles (assembled here contact by contact), below that of the scalar
    Laplacian of k, which stiffens every contact in all three directions (a jittered FCC
    bed, Z ≈ 12: 0.63×; 0.09× for the generated n = 30 bed of docs/assumptions.md D8)."""
    case = check_case(DEMCase(PackingBed(jammed_bed(2)), Loads(300.0, 340.0)), "lammps")
    packing = case.packing
    num = choose_numerics(case)
    state = contact_state(case, ContactNetwork.build(packing), packing.positions,
                          case.radius_at(num.initial_temperature_K))  # fmt: skip
    n = packing.n
    hessian, laplacian = np.zeros((3 * n, 3 * n)), np.zeros((n, n))
    for i, j, k, normal in zip(state.i, state.j, state.stiffness_N_m, state.normal, strict=True):
        block = k * np.outer(normal, normal)
        hessian[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] += block
        laplacian[i, i] += k
        if j >= 0:
            hessian[3 * j : 3 * j + 3, 3 * j : 3 * j + 3] += block
            hessian[3 * i : 3 * i + 3, 3 * j : 3 * j + 3] -= block
            hessian[3 * j : 3 * j + 3, 3 * i : 3 * i + 3] -= block
            laplacian[j, j] += k
            laplacian[i, j] -= k
            laplacian[j, i] -= k
    held = np.unique(state.i[state.overlap_m > 0])  # the jammed bed has no rattler
    dofs = (3 * held[:, None] + np.arange(3)).ravel()
    m = num.masses_kg
    scaled = hessian[np.ix_(dofs, dofs)] / np.sqrt(np.outer(m[dofs // 3], m[dofs // 3]))
    values = np.linalg.eigvalsh(scaled)
    lowest = values[values > 1e-12 * values.max()].min()
    assert num.omega_min_rad_s == pytest.approx(math.sqrt(lowest), rel=1e-9)
    scalar = np.linalg.eigvalsh(laplacian[np.ix_(held, held)] / np.sqrt(np.outer(m[held], m[held])))
    assert num.omega_min_rad_s < 0.7 * math.sqrt(scalar.min())  # 0.63 for this bed


@pytest.mark.parametrize("lateral", ["free", "locked"])
def test_sparse_lowest_mode_is_the_dense_one(monkeypatch, lateral):
    """The shift-invert path (above ``DENSE_LIMIT`` degrees of freedom) finds the dense path's
    lowest non-zero mode of a random bed, its zero modes skipped alike."""
    bed = PackingBed(jammed_bed(2), lateral=lateral)
    case = check_case(DEMCase(bed, Loads(300.0, 340.0)), "lammps")
    dense = choose_numerics(case).omega_min_rad_s
    monkeypatch.setattr(numerics, "DENSE_LIMIT", 0)
    assert choose_numerics(case).omega_min_rad_s == pytest.approx(dense, rel=1e-8)


@pytest.mark.parametrize("t_hot", [300.0, 340.0, 1300.0, 3300.0])
def test_heat_floor_is_the_series_conductance_of_the_chain(t_hot):
    """Floor = max(10⁻³ ΔT, 1 K) / Σ H⁻¹: the heat at 1 K up to ΔT = 1000 K (a uniform case
    is judged against it), 10⁻³ of the heat at ΔT above."""
    case = _case(t_hot=t_hot)
    num = choose_numerics(case)
    state = contact_state(case, ContactNetwork.build(case.packing), case.packing.positions,
                          case.radius_at(num.initial_temperature_K))  # fmt: skip
    per_kelvin = 1.0 / np.sum(1.0 / state.conductance_W_K)
    delta_t = t_hot - 300.0
    assert num.heat_floor_W == pytest.approx(max(1e-3 * delta_t, 1.0) * per_kelvin, rel=1e-10)


def test_physical_heat_capacity_is_accepted_and_unstable_scale_rejected():
    num = choose_numerics(_case(heat_capacity_scale=1.0))
    assert num.heat_capacity_scale == 1.0
    assert num.thermal_stability < 1e-5
    with pytest.raises(ParameterError, match="unstable"):
        choose_numerics(_case(heat_capacity_scale=1e-9))


def test_step_limit_and_window():
    num = choose_numerics(_case(max_steps=95, expansion_every=10))
    assert num.max_steps == 90
    assert num.window_steps <= 90


def test_a_packing_nothing_touches_is_refused():
    lattice = SimpleCubic(3, radius=1e-3, strain=0.01)
    packing = lattice.packing()
    loose = packing.with_positions(packing.positions)
    far = type(packing)(loose.positions, loose.radii_ref * 0.5, loose.types, loose.box_lo,
                        loose.box_hi, loose.periodic)  # fmt: skip
    case = check_case(DEMCase(PackingBed(far), Loads(300.0, 400.0)), "lammps")
    with pytest.raises(ParameterError, match="nothing is loaded"):
        choose_numerics(case)


def test_convergence_metrics():
    m = convergence_metrics(100.0, 100.0, 2.0, 2.0, 100.0, 2.0, 1.0, 1e-3)
    assert m == {
        "force_change": 0.0,
        "heat_change": 0.0,
        "force_imbalance": 0.0,
        "heat_imbalance": 0.0,
    }
    m = convergence_metrics(101.0, 99.0, 1.0, 3.0, 99.0, 2.0, 1.0, 1e-3)
    assert m["force_change"] == pytest.approx(0.01)
    assert m["force_imbalance"] == pytest.approx(0.02)
    assert m["heat_imbalance"] == pytest.approx(1.0)
    m = convergence_metrics(10.0, 10.0, 0.0, 0.0, 10.0, 0.0, 1.0, 1e-3)
    assert m["heat_change"] == 0.0


def test_numpy_integers_become_python_integers():
    case = DEMCase.lattice(strain=0.01, t_cold=300.0, t_hot=400.0, n_particles=np.int64(4),
                           max_steps=np.int32(1000))  # fmt: skip
    assert type(case.bed.n_particles) is int
    assert type(case.control.max_steps) is int
    json.dumps(case.to_dict())


def test_reference_chain_is_the_pma():
    from analysis.dem.reference import reference

    case = _case(columns=(2, 2))
    ref = reference(case)
    pma = solve_pma(Chain.uniform(10, 1e-3, STAINLESS_304), 0.05, 300.0, 1300.0)
    assert ref.force_N == pytest.approx(4 * pma.force_N, rel=1e-15)
    assert np.array_equal(ref.temperatures_K[:10], pma.temperatures_K)
    assert ref.x_m.shape == (40,)


def test_run_control_is_validated_alone():
    with pytest.raises(ParameterError, match="tolerance"):
        RunControl(tolerance=2.0)


def test_heat_tolerance_defaults_to_the_tolerance_and_weighs_the_heat_measures():
    one = RunControl(1e-9)
    assert (one.heat_limit, one.heat_weight) == (1e-9, 1.0)
    assert "heat_tolerance" not in one.to_dict()  # cases with one tolerance read as before
    two = RunControl(1e-9, heat_tolerance=1e-6)
    assert two.heat_limit == 1e-6
    assert two.heat_weight == pytest.approx(1e-3, rel=1e-15)
    case = _case(tolerance=1e-9, heat_tolerance=1e-6)
    back = DEMCase.from_dict(json.loads(json.dumps(case.to_dict())))
    assert back.control == case.control
