"""Real LAMMPS runs (PyPI wheel) against the PMA under the same contact laws."""

from __future__ import annotations

import dataclasses
import json
import subprocess

import numpy as np
import pytest

from analysis.dem.case import (
    DEMCase,
    EngineFailedError,
    EngineNotFoundError,
    UnconvergedError,
    choose_numerics,
    parse_case,
    run_case,
    simulate,
    write_case,
)
from analysis.dem.engines.lammps import (
    ATOMS_FILE,
    INPUT_FILE,
    LMP_ENV,
    RESULT_FILE,
    effective_conductivity,
    find_lmp,
    render_input,
)
from analysis.dem.output import read_result
from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain, solve_pma
from analysis.validation import ParameterError

pytestmark = pytest.mark.engine

R_REF = 1e-3
T_COLD = 300.0
CHAIN = Chain.uniform(10, R_REF, STAINLESS_304)


def _pma(strain, dt, wall="same"):
    return solve_pma(CHAIN, strain, T_COLD, T_COLD + dt, wall=wall)


@pytest.fixture(scope="module")
def chain_case():
    return DEMCase(strain=0.005, t_cold=T_COLD, t_hot=T_COLD + 1000.0)


@pytest.fixture(scope="module")
def chain_run(chain_case, tmp_path_factory):
    workdir = tmp_path_factory.mktemp("chain")
    return workdir, simulate(chain_case, workdir)


@pytest.mark.parametrize("strain", [0.005, 0.05])
@pytest.mark.parametrize("dt", [40.0, 1000.0])
def test_chain_matches_pma(strain, dt, tmp_path):
    case = DEMCase(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt)
    res = simulate(case, tmp_path)
    ref = _pma(strain, dt)
    assert res.converged
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    assert np.max(np.abs(res.positions_m - ref.positions_m)) <= 1e-6 * R_REF
    assert np.allclose(res.radii_m, ref.radii_m, rtol=1e-8, atol=0.0)
    # both walls carry the same force and heat within the tolerance
    assert abs(res.force_cold_N - res.force_hot_N) <= 1e-6 * res.force_N
    assert abs(res.heat_cold_W - res.heat_hot_W) <= 1e-6 * res.heat_W


def test_rigid_wall_matches_pma_rigid(tmp_path):
    case = DEMCase(strain=0.005, t_cold=T_COLD, t_hot=T_COLD + 1000.0, wall="rigid")
    res = simulate(case, tmp_path)
    ref, same = _pma(0.005, 1000.0, wall="rigid"), _pma(0.005, 1000.0)
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    # the wall model matters far more than the tolerance, so the test can tell them apart
    assert abs(ref.force_N / same.force_N - 1.0) > 1e-2


def test_bed_columns_equal_chain(chain_run, tmp_path):
    _, chain = chain_run
    case = DEMCase(strain=0.005, t_cold=T_COLD, t_hot=T_COLD + 1000.0, columns=(4, 4))
    bed = simulate(case, tmp_path)
    assert bed.column_force_N.shape == (16,)
    assert np.max(np.abs(bed.column_force_N / chain.force_N - 1.0)) <= 1e-6
    assert np.max(np.abs(bed.column_heat_W / chain.heat_W - 1.0)) <= 1e-6
    assert np.max(np.abs(bed.temperatures_K - chain.temperatures_K)) <= 1e-6


def test_two_mpi_ranks_match_one(chain_run, chain_case, tmp_path):
    _, one = chain_run
    two = simulate(chain_case, tmp_path, np=2)
    assert two.n_ranks == 2
    assert abs(two.force_N / one.force_N - 1.0) <= 1e-9
    assert abs(two.heat_W / one.heat_W - 1.0) <= 1e-9
    assert np.max(np.abs(two.temperatures_K - one.temperatures_K)) <= 1e-9


def test_expansion_cadence_does_not_change_answer(chain_run, tmp_path):
    _, every10 = chain_run
    case = DEMCase(strain=0.005, t_cold=T_COLD, t_hot=T_COLD + 1000.0, expansion_every=1)
    every1 = simulate(case, tmp_path)
    assert abs(every1.force_N / every10.force_N - 1.0) <= 1e-6
    assert np.max(np.abs(every1.temperatures_K - every10.temperatures_K)) <= 1e-4
    assert np.max(np.abs(every1.positions_m - every10.positions_m)) <= 1e-7 * R_REF


def test_case_directory_reproduces_with_plain_lmp(chain_run, tmp_path):
    workdir, res = chain_run
    for name in ("in.lammps", "data.lammps"):
        (tmp_path / name).write_bytes((workdir / name).read_bytes())
    subprocess.run(
        [str(find_lmp()), "-in", INPUT_FILE, "-log", "none", "-screen", "none"],
        cwd=tmp_path,
        check=True,
    )
    again = read_result(tmp_path / RESULT_FILE)
    assert again["steps"] == res.steps
    assert again["force_cold_N"] == pytest.approx(res.force_cold_N, rel=1e-12)
    assert (tmp_path / ATOMS_FILE).exists()


def test_structured_output_and_scaling_recorded(chain_run, chain_case):
    workdir, res = chain_run
    numerics = choose_numerics(chain_case)
    assert res.heat_capacity_scale == pytest.approx(numerics.heat_capacity_scale, rel=1e-12)
    assert res.timestep_s == pytest.approx(numerics.timestep_s, rel=1e-12)
    assert res.steps % numerics.window_steps == 0
    hist = res.history
    assert list(hist["step"]) == sorted(hist["step"])
    assert hist["step"].iloc[-1] == res.steps
    assert hist[["force_change", "heat_imbalance"]].iloc[-1].max() < chain_case.tolerance
    d = res.to_dict()
    json.dumps(d)
    for key in ("force_N", "heat_W", "temperatures_K", "positions_m", "steps", "wall_time_s"):
        assert key in d
    assert d["converged"] is True
    text = (workdir / INPUT_FILE).read_text()
    assert "{{" not in text
    assert "fix             heat all heat/flow" in text


def test_step_limit_raises_and_yields_no_result(tmp_path):
    case = DEMCase(strain=0.05, t_cold=T_COLD, t_hot=T_COLD + 40.0, max_steps=100)
    write_case(case, tmp_path)
    with pytest.raises(UnconvergedError, match="did not converge within"):
        run_case(tmp_path)
    assert not (tmp_path / ATOMS_FILE).exists()
    assert read_result(tmp_path / RESULT_FILE)["converged"] is False
    with pytest.raises(UnconvergedError):
        parse_case(tmp_path)


def test_excessive_strain_loses_atoms(tmp_path):
    case = DEMCase(strain=0.8, t_cold=T_COLD, t_hot=T_COLD + 40.0)
    write_case(case, tmp_path)
    with pytest.raises(EngineFailedError, match="Lost atoms"):
        run_case(tmp_path)
    assert not (tmp_path / RESULT_FILE).exists()


def test_numerical_blow_up_fails_loudly(tmp_path):
    # an input whose explicit heat update is far beyond its stability bound (the heat
    # capacity edited down by 10^6 in the written input) must end as an engine failure
    case = DEMCase(strain=0.05, t_cold=T_COLD, t_hot=T_COLD + 1000.0)
    write_case(case, tmp_path)
    path = tmp_path / INPUT_FILE
    lines = path.read_text().splitlines()
    (i,) = [k for k, ln in enumerate(lines) if ln.startswith("fix             heat all heat/flow")]
    *head, capacity = lines[i].split()
    lines[i] = " ".join([*head, repr(float(capacity) * 1e-6)])
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(EngineFailedError, match="numerically unstable"):
        run_case(tmp_path)
    assert not (tmp_path / ATOMS_FILE).exists()


def test_missing_engine_says_how_to_install(tmp_path, monkeypatch):
    monkeypatch.setenv(LMP_ENV, str(tmp_path / "no-such-lmp"))
    case = DEMCase(strain=0.05, t_cold=T_COLD, t_hot=T_COLD + 40.0)
    with pytest.raises(EngineNotFoundError, match=r"pip install 'lammps\[mpi\]'"):
        simulate(case, tmp_path / "case")


def test_input_takes_only_validated_numbers():
    case = DEMCase(strain=0.05, t_cold=T_COLD, t_hot=T_COLD + 40.0)
    text = render_input(case, choose_numerics(case))
    assert "heat radius 15.0" in text
    # rigid wall: E_eff = E/(1 - ν²) is passed as Emod = 2E, and k = 2 k_particle
    rigid = DEMCase(strain=0.05, t_cold=T_COLD, t_hot=T_COLD + 40.0, wall="rigid")
    text = render_input(rigid, choose_numerics(rigid))
    assert "hertz/material 386000000000.0 0.0 0.29" in text
    assert "heat radius 30.0" in text
    assert effective_conductivity("batchelor-obrien", 15.0, 30.0) == pytest.approx(20.0)
    broken = dataclasses.replace(choose_numerics(case), timestep_s=float("nan"))
    with pytest.raises(ParameterError, match="finite"):
        render_input(case, broken)
