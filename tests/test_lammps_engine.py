"""What only LAMMPS does: its modulus and conductivity mapping, rigid walls, blow-ups."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.dem.api import check_case, run_case, simulate, write_case
from analysis.dem.case import DEMCase
from analysis.dem.engines.lammps import ENGINE, effective_conductivity
from analysis.dem.errors import EngineFailedError
from analysis.dem.numerics import choose_numerics
from analysis.dem.reference import reference
from analysis.validation import ParameterError

T_COLD = 300.0


def _case(strain, dt, **kw):
    return check_case(
        DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw), "lammps"
    )


@pytest.mark.engine
def test_rigid_wall_matches_pma_rigid(tmp_path):
    case = _case(0.005, 1000.0, wall="rigid")
    res = simulate(case, "lammps", tmp_path)
    ref, same = reference(case), reference(_case(0.005, 1000.0))
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    # the wall model matters far more than the tolerance, so the test can tell them apart
    assert abs(ref.force_N / same.force_N - 1.0) > 1e-2


@pytest.mark.engine
def test_numerical_blow_up_fails_loudly(tmp_path):
    # an input whose explicit heat update is far beyond its stability bound (the heat
    # capacity edited down by 10^6 in the written input) must end as an engine failure
    write_case(_case(0.05, 1000.0), tmp_path, "lammps")
    path = tmp_path / ENGINE.files.input
    lines = path.read_text().splitlines()
    (i,) = [k for k, ln in enumerate(lines) if ln.startswith("fix             heat all heat/flow")]
    *head, capacity = lines[i].split()
    lines[i] = " ".join([*head, repr(float(capacity) * 1e-6)])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(EngineFailedError, match="numerically unstable"):
        run_case(tmp_path)
    assert not (tmp_path / ENGINE.files.atoms).exists()


def test_moduli_and_conductivities_are_mapped_onto_lammps():
    case = _case(0.05, 40.0)
    values = ENGINE.template_values(case, choose_numerics(case))
    assert values["pairs"][0]["k"] == "15.0"
    # rigid wall: E_eff = E/(1 - ν²) is passed as Emod = 2E, and k = 2 k_particle
    rigid = _case(0.05, 40.0, wall="rigid")
    wall = ENGINE.template_values(rigid, choose_numerics(rigid))["walls"][0]
    assert wall["emod"] == "386000000000.0"
    assert wall["k"] == "30.0"
    assert ENGINE.laws == ("batchelor-obrien", "eq8-printed", "arithmetic")


def test_a_law_lammps_cannot_represent_is_refused_before_writing(tmp_path):
    with pytest.raises(ParameterError, match="cannot represent it"):
        effective_conductivity("liggghts", 15.0, 15.0)
    case = DEMCase.lattice(strain=0.01, t_cold=300.0, t_hot=400.0, conductance="liggghts")
    with pytest.raises(ParameterError, match="cannot represent it"):
        write_case(case, tmp_path / "case", "lammps")
    assert not (tmp_path / "case").exists()


def test_mdr_chain_input_is_typed_and_bad_chains_are_refused(tmp_path):
    from analysis.dem.engines.lammps import MDRChain, write_mdr_chain
    from analysis.materials import Material, get_material

    path = write_mdr_chain(MDRChain(0.005, 300.0, 340.0, n_particles=3), tmp_path)
    text = path.read_text()
    assert "{{" not in text
    assert "{%" not in text
    assert "newton          off" in text
    assert " mdr 193000000000.0 0.29 215000000.0 0.0 0.0 1.0 " in text  # E, ν, Y = σ_y
    assert text.count("wall/gran/region granular mdr") == 2
    assert "d_Ro v_r_thermal" in text  # the additive rule moves mdr's Ro with R_th(T)
    assert (
        "d_Ro"
        not in write_mdr_chain(MDRChain(0.005, 300.0, 340.0, expansion="none"), tmp_path / "none")
        .read_text()
        .split("write_dump")[0]
    )
    elastic = Material("elastic", 193e9, 0.29, 15.0, 17.3e-6)  # σ_y = inf: never yields
    for kwargs, match in (
        ({"material": elastic}, "finite yield_strength"),
        ({"material": get_material("304ss-t")}, "constant-property"),
        ({"expansion": "thermal"}, "allowed: additive, reset, none"),
        ({"load_times": 0.0}, "load_times"),
    ):
        with pytest.raises(ParameterError, match=match):
            MDRChain(0.005, 300.0, 340.0, **kwargs)
    with pytest.raises(ParameterError, match="strain"):
        MDRChain(1.5, 300.0, 340.0)


@pytest.mark.engine
def test_mdr_chain_runs_between_the_pma_thornton_and_hertz_forces(tmp_path):
    """A 3-sphere chain at ε = 0.005, ΔT = 40 K in LAMMPS's mdr model: it completes, its
    force is finite and lies where measured (3.33× the PMA's thornton force with rigid
    walls, 0.17× Hertz's; N = 10 gives 3.35×), heating loads it further, and its heat flow
    is the PMA's under thornton (same a = √(R* γ); +0.08 % measured)."""
    from analysis.dem.engines.lammps import MDRChain, simulate_mdr_chain
    from analysis.materials import STAINLESS_304
    from analysis.models.pma import Chain, solve_pma

    res = simulate_mdr_chain(MDRChain(0.005, 300.0, 340.0, n_particles=3), tmp_path)
    chain = Chain.uniform(3, 1e-3, STAINLESS_304)
    kw = {"wall": "rigid"}
    thornton = solve_pma(chain, 0.005, 300.0, 340.0, normal_law="thornton", **kw)
    hertz = solve_pma(chain, 0.005, 300.0, 340.0, **kw)
    assert np.isfinite(res.force_N)
    assert res.force_N > 0.0
    assert 3.0 < res.force_N / thornton.force_N < 3.7
    assert res.force_N < 0.2 * hertz.force_N
    assert abs(res.force_cold_N / res.force_hot_N - 1.0) < 1e-5
    assert 1.03 < res.force_N / res.loaded_force_N < 1.08
    assert abs(res.heat_W / thornton.heat_W - 1.0) < 5e-3
    # mdr grows the apparent radius of plastic spheres beyond their reference radius Ro
    assert np.all(res.radii_m > res.reference_radii_m)
    assert np.all(res.reference_radii_m > 1e-3)  # Ro follows R_th(T) > R_ref when heated
