"""Engine-agnostic DEM cases: validation, numerics choices and the convergence criterion."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analysis.dem.case import (
    DEMCase,
    DEMError,
    choose_numerics,
    column_state,
    convergence_metrics,
    parse_case,
)
from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain, solve_pma
from analysis.validation import ParameterError


def _case(**kw):
    base = {"strain": 0.05, "t_cold": 300.0, "t_hot": 1300.0}
    return DEMCase(**{**base, **kw})


def test_defaults_and_kwargs():
    case = _case()
    assert case.engine == "lammps"
    assert case.n_particles == 10
    assert case.columns == (1, 1)
    assert case.t_ref == 300.0  # defaults to T1
    assert case.gap == pytest.approx(0.019)
    assert _case(columns=[4, 4]).columns == (4, 4)
    json.dumps(case.to_dict())


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"strain": 0.0}, "strain"),
        ({"strain": 1.0}, "strain"),
        ({"strain": math.nan}, "strain"),
        ({"t_cold": 0.0}, "t_cold"),
        ({"t_hot": math.inf}, "t_hot"),
        ({"t_ref": -1.0}, "t_ref"),
        ({"engine": "gromacs"}, "engine"),
        ({"wall": "soft"}, "wall"),
        ({"conductance": "fourier"}, "conductance"),
        ({"n_particles": 0}, "n_particles"),
        ({"n_particles": 2.5}, "n_particles"),
        ({"columns": (1,)}, "columns"),
        ({"columns": (0, 1)}, "ny"),
        ({"radius": 0.0}, "radius"),
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": 1e-15}, "tolerance"),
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
        _case(**kw)


def test_column_state_equals_pma_at_uniform_temperature():
    """With T1 = T2 the steady state is the equal-force column, in closed form."""
    case = _case(t_hot=300.0, t_ref=250.0)
    radii = np.full(10, float(case.radius_at(300.0)))
    state = column_state(case, radii)
    ref = solve_pma(Chain.uniform(10, 1e-3, STAINLESS_304), 0.05, 300.0, 300.0, t_ref=250.0)
    assert state.force_N == pytest.approx(ref.force_N, rel=1e-12)
    assert np.allclose(state.overlaps_m, ref.overlaps_m, rtol=1e-12)
    assert np.allclose(state.conductance_W_K, ref.conductances_W_K, rtol=1e-12)
    # Hertz stiffness dF/dγ = 3F/(2γ)
    assert np.allclose(state.stiffness_N_m, 1.5 * ref.force_N / ref.overlaps_m)


def test_rigid_walls_are_stiffer_and_conduct_better():
    radii = np.full(10, 1e-3)
    same, rigid = column_state(_case(), radii), column_state(_case(wall="rigid"), radii)
    assert rigid.stiffness_N_m[0] > same.stiffness_N_m[0]
    assert rigid.conductance_W_K[0] > same.conductance_W_K[0]
    assert rigid.force_N > same.force_N


@settings(max_examples=30, deadline=None)
@given(
    strain=st.floats(0.001, 0.2),
    dt=st.floats(0.0, 1500.0),
    n=st.integers(1, 300),
    safety=st.floats(0.05, 0.95),
    every=st.integers(1, 50),
)
def test_numerics_respect_their_bounds(strain, dt, n, safety, every):
    case = _case(
        strain=strain, t_hot=300.0 + dt, n_particles=n, thermal_safety=safety, expansion_every=every
    )
    num = choose_numerics(case)
    # explicit integrator at a quarter of its bound 2/ω_max, heat update at `safety` of its
    assert num.timestep_s * num.omega_max_rad_s == pytest.approx(2 * case.timestep_safety)
    assert num.thermal_stability == pytest.approx(2 * safety)
    assert num.heat_capacity_J_kgK == pytest.approx(
        STAINLESS_304.heat_capacity * num.heat_capacity_scale
    )
    # drag critical for the lowest mode
    assert num.damping_kg_s == pytest.approx(2 * num.mass_kg * num.omega_min_rad_s)
    assert num.omega_min_rad_s < num.omega_max_rad_s
    assert num.window_steps % every == 0
    assert num.max_steps % num.window_steps == 0
    slowest = max(num.tau_thermal_s, num.tau_mechanical_s) / num.timestep_s
    assert num.window_steps >= min(0.5 * slowest, num.max_steps)
    assert num.initial_temperature_K.min() >= 300.0
    assert num.initial_temperature_K.max() <= 300.0 + dt


def test_lowest_mode_of_uniform_chain_is_analytic():
    """Equal springs k between fixed ends: ω_1 = 2 √(k/m) sin(π/(2(N+1)))."""
    case = _case(t_hot=300.0, wall="rigid")
    num = choose_numerics(case)
    state = column_state(case, np.full(10, 1e-3))
    # a rigid wall contact has R* = R and E* = E/(1−ν²): its stiffness is 2^{1/3}·... of the
    # pair contacts, so bracket the analytic uniform-chain values by the two stiffnesses
    k_lo, k_hi = float(state.stiffness_N_m[1]), float(state.stiffness_N_m[0])
    s = math.sin(math.pi / 22)
    assert 2 * math.sqrt(k_lo / num.mass_kg) * s <= num.omega_min_rad_s
    assert num.omega_min_rad_s <= 2 * math.sqrt(k_hi / num.mass_kg) * s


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
    # zero heat flow (T1 = T2): the floor keeps the relative measures finite
    m = convergence_metrics(10.0, 10.0, 0.0, 0.0, 10.0, 0.0, 1.0, 1e-3)
    assert m["heat_change"] == 0.0


def test_parse_requires_a_case_directory(tmp_path):
    with pytest.raises(DEMError, match="not a case"):
        parse_case(tmp_path)


def test_default_conductance_is_the_engines_own():
    assert DEMCase(engine="lammps", strain=0.01, t_cold=300.0, t_hot=400.0).conductance == (
        "batchelor-obrien"
    )
    assert DEMCase(engine="liggghts", strain=0.01, t_cold=300.0, t_hot=400.0).conductance == (
        "liggghts"
    )


def test_numpy_integers_become_python_integers():
    case = DEMCase(
        strain=0.01, t_cold=300.0, t_hot=400.0, n_particles=np.int64(4), max_steps=np.int32(1000)
    )
    assert type(case.n_particles) is int
    assert type(case.max_steps) is int
    json.dumps(case.to_dict())


def test_lammps_refuses_a_law_it_cannot_represent_before_writing(tmp_path):
    from analysis.dem.engines.lammps import write_case

    case = DEMCase(strain=0.01, t_cold=300.0, t_hot=400.0, conductance="liggghts")
    with pytest.raises(ParameterError, match="cannot represent it"):
        write_case(case, tmp_path / "case")
    assert not (tmp_path / "case").exists()


def test_check_engine_says_how_to_install(monkeypatch, tmp_path):
    from analysis.dem.case import EngineNotFoundError, check_engine

    check_engine("lammps")  # installed with the package
    monkeypatch.setenv("ALPHATILDE_LIGGGHTS", str(tmp_path / "missing"))
    with pytest.raises(EngineNotFoundError, match="apt-get update && apt-get install -y liggghts"):
        check_engine("liggghts")
