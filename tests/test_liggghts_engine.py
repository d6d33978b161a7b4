"""Real LIGGGHTS 3.8 runs against the PMA under the `liggghts` conductance law."""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
import subprocess

import numpy as np
import pytest

from analysis.cli import main
from analysis.contact import conductance, harmonic_conductivity
from analysis.dem.case import (
    DEMCase,
    DEMError,
    EngineFailedError,
    EngineNotFoundError,
    UnconvergedError,
    choose_numerics,
    parse_case,
    run_case,
    simulate,
    write_case,
)
from analysis.dem.engines.liggghts import (
    ATOMS_FILE,
    INPUT_FILE,
    INSTALL_HINT,
    LIGGGHTS_ENV,
    RESULT_FILE,
    check_case,
    find_liggghts,
    render_input,
)
from analysis.dem.output import read_history, read_result
from analysis.materials import STAINLESS_304
from analysis.models.pma import Chain, solve_pma
from analysis.report.crossengine import VALIDATION_CASES, cross_engine_table
from analysis.validation import ParameterError

R_REF = 1e-3
T_COLD = 300.0
CHAIN = Chain.uniform(10, R_REF, STAINLESS_304)

needs_liggghts = pytest.mark.skipif(
    shutil.which("liggghts") is None,
    reason=f"LIGGGHTS is not installed; {INSTALL_HINT}",
)


def _case(strain, dt, **kw):
    return DEMCase(engine="liggghts", strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw)


def _pma(strain, dt, law="liggghts"):
    return solve_pma(CHAIN, strain, T_COLD, T_COLD + dt, conductance_law=law)


@pytest.fixture(scope="module")
def chain_case():
    return _case(0.005, 1000.0)


@pytest.fixture(scope="module")
def chain_run(chain_case, tmp_path_factory):
    workdir = tmp_path_factory.mktemp("liggghts_chain")
    return workdir, simulate(chain_case, workdir)


# --- the law, against the engine's own expressions (no engine needed) ----------------


def _engine_pair(k_i, k_j, r_i, r_j, gamma):
    """fix_heat_gran_conduction.cpp, post_force_eval, contact_area overlap."""
    r = r_i + r_j - gamma
    area = -math.pi / 4.0 * ((r - r_i - r_j) * (r + r_i - r_j) * (r - r_i + r_j) * (r + r_i + r_j))
    return 4.0 * k_i * k_j / (k_i + k_j) * math.sqrt(area / (r * r))


def _engine_wall(k_p, k_w, r_i, gamma):
    """fix_wall_gran.cpp, addHeatFlux, contact_area overlap."""
    r = r_i - gamma
    return 4.0 * k_p * k_w / (k_p + k_w) * math.sqrt((r_i * r_i - r * r) * math.pi)


@pytest.mark.parametrize(
    ("k_i", "k_j", "r_i", "r_j", "gamma"),
    [
        (15.0, 15.0, 1e-3, 1e-3, 1e-5),
        (15.0, 40.0, 1e-3, 2.5e-3, 3e-5),
        (5.0, 1.0, 2e-3, 7e-4, 1e-4),
    ],
)
def test_liggghts_law_is_the_engine_pair_formula(k_i, k_j, r_i, r_j, gamma):
    ref = _engine_pair(k_i, k_j, r_i, r_j, gamma)
    assert conductance("liggghts", k_i, k_j, r_i, r_j, gamma) == pytest.approx(ref, rel=1e-12)
    assert conductance("liggghts", k_j, k_i, r_j, r_i, gamma) == pytest.approx(ref, rel=1e-12)


def test_liggghts_law_at_walls_and_limits():
    for gamma in (1e-7, 1e-5, 3e-4):
        ref = _engine_wall(15.0, 15.0, 1e-3, gamma)
        assert conductance("liggghts", 15.0, 15.0, 1e-3, np.inf, gamma) == pytest.approx(ref)
        assert conductance("liggghts", 15.0, 15.0, np.inf, 1e-3, gamma) == pytest.approx(ref)
    # a perfectly conducting wall: 4 k sqrt(A); no overlap: no conduction
    ideal = conductance("liggghts", 15.0, np.inf, 1e-3, np.inf, 1e-5)
    assert ideal == pytest.approx(4.0 * 15.0 * math.sqrt(math.pi * 1e-5 * (2e-3 - 1e-5)))
    assert conductance("liggghts", 15.0, 15.0, 1e-3, 1e-3, -1e-6) == 0.0
    # centre inside the other sphere: the engine's pi min(R)^2
    assert conductance("liggghts", 15.0, 15.0, 1e-3, 3e-3, 1.5e-3) == pytest.approx(
        2.0 * harmonic_conductivity(15.0, 15.0) * math.sqrt(math.pi) * 1e-3
    )
    # small overlap: sqrt(2 pi) times the Hertz-radius law, between spheres and at a wall
    for r_n in (1e-3, np.inf):
        ratio = conductance("liggghts", 15.0, 15.0, 1e-3, r_n, 1e-9) / conductance(
            "batchelor-obrien", 15.0, 15.0, 1e-3, r_n, 1e-9
        )
        assert ratio == pytest.approx(math.sqrt(2.0 * math.pi), rel=1e-5)


def test_engine_case_maps_and_rejects():
    case = _case(0.05, 40.0)
    assert check_case(case).conductance == "liggghts"
    assert check_case(dataclasses.replace(case, conductance="liggghts")).conductance == "liggghts"
    with pytest.raises(ParameterError, match="only the 'liggghts' conductance"):
        check_case(dataclasses.replace(case, conductance="arithmetic"))
    with pytest.raises(ParameterError, match="wall 'rigid' is not supported"):
        check_case(dataclasses.replace(case, wall="rigid"))
    with pytest.raises(ParameterError, match="n_particles >= 2"):
        check_case(dataclasses.replace(case, n_particles=1))
    with pytest.raises(ParameterError, match="cannot run a case for engine 'lammps'"):
        check_case(dataclasses.replace(case, engine="lammps"))


def test_input_takes_only_validated_numbers():
    case = check_case(_case(0.05, 40.0))
    numerics = choose_numerics(case)
    text = render_input(case, numerics)
    assert "{{" not in text
    assert "}}" not in text
    assert "thermalConductivity peratomtype 15.0" in text
    assert f"thermalCapacity peratomtype {numerics.heat_capacity_J_kgK!r}" in text
    assert f"mass {numerics.mass_kg!r} diameter v_diameter mass {numerics.mass_kg!r}" in text
    assert text.count("property/atom Temp") == case.n_particles
    broken = dataclasses.replace(numerics, damping_kg_s=float("nan"))
    with pytest.raises(ParameterError, match="finite"):
        render_input(case, broken)
    injected = dataclasses.replace(numerics, window_steps="10\nshell rm -rf /")
    with pytest.raises(ParameterError, match="integers"):
        render_input(case, injected)


def test_missing_engine_says_how_to_install(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv(LIGGGHTS_ENV, str(tmp_path / "no-such-liggghts"))
    with pytest.raises(EngineNotFoundError, match=r"apt-get update && apt-get install -y liggghts"):
        simulate(_case(0.05, 40.0), tmp_path / "case")
    monkeypatch.delenv(LIGGGHTS_ENV)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(EngineNotFoundError, match=r"apt-get update && apt-get install -y liggghts"):
        find_liggghts()
    status = main(
        [
            "simulate",
            "--engine",
            "liggghts",
            "--strain",
            "0.05",
            "--t-cold",
            "300",
            "--t-hot",
            "340",
        ]
    )
    assert status == 1
    assert "apt-get update && apt-get install -y liggghts" in capsys.readouterr().err


# --- real LIGGGHTS runs ---------------------------------------------------------------


@pytest.mark.parametrize(("strain", "dt"), VALIDATION_CASES)
@pytest.mark.engine
@needs_liggghts
def test_chain_matches_pma_under_liggghts_law(strain, dt, tmp_path):
    res = simulate(_case(strain, dt), tmp_path)
    ref = _pma(strain, dt)
    assert res.converged
    assert res.engine == "liggghts"
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-4
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-4
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    assert np.max(np.abs(res.positions_m - ref.positions_m)) <= 1e-6 * R_REF
    assert np.allclose(res.radii_m, ref.radii_m, rtol=1e-8, atol=0.0)
    # the test can fail: the LAMMPS law is 2.5x off in heat
    assert abs(res.heat_W / _pma(strain, dt, "batchelor-obrien").heat_W - 1.0) > 1.0


@pytest.mark.parametrize("strain", [0.005, 0.05])
@pytest.mark.engine
@needs_liggghts
def test_zero_dt_forces_match_lammps(strain, tmp_path):
    lig = simulate(_case(strain, 0.0, tolerance=1e-9), tmp_path / "liggghts")
    lmp = simulate(
        DEMCase(engine="lammps", strain=strain, t_cold=T_COLD, t_hot=T_COLD, tolerance=1e-9),
        tmp_path / "lammps",
    )
    assert abs(lig.force_N / lmp.force_N - 1.0) <= 1e-6
    assert lig.heat_W == 0.0


@pytest.mark.engine
@needs_liggghts
def test_mass_change_from_radius_update_is_detected_and_handled(chain_run, tmp_path):
    workdir, res = chain_run
    meta = json.loads((workdir / "case.json").read_text())
    m_ref = meta["numerics"]["mass_kg"]
    atoms = read_history(workdir / ATOMS_FILE)
    # handled: the spheres expanded by up to 1.7 %, their masses stayed the reference mass
    assert atoms["radius"].max() / R_REF - 1.0 > 0.015
    assert np.max(np.abs(atoms["mass"] / m_ref - 1.0)) <= 1e-12
    # detected: the same input without the mass reset runs, LIGGGHTS rescales every mass
    # with R^3 at fixed density, and parse_case refuses the result
    case = _case(0.005, 1000.0)
    write_case(case, tmp_path)
    text = (tmp_path / INPUT_FILE).read_text()
    reset = f"diameter v_diameter mass {m_ref!r}"
    assert text.count(reset) == 3
    (tmp_path / INPUT_FILE).write_text(text.replace(reset, "diameter v_diameter"))
    run_case(tmp_path)
    grown = read_history(tmp_path / ATOMS_FILE)
    # the data file's densities give m_ref at the initial radii R_0, so m = m_ref (R/R_0)^3
    r_0 = case.radius_at(choose_numerics(check_case(case)).initial_temperature_K)
    ratio = (grown["radius"].to_numpy() / r_0[grown["id"].to_numpy() - 1]) ** 3
    assert np.allclose(grown["mass"], m_ref * ratio, rtol=1e-12)
    assert np.max(np.abs(grown["mass"] / m_ref - 1.0)) > 1e-4
    with pytest.raises(DEMError, match="LIGGGHTS changed particle masses"):
        parse_case(tmp_path)
    # (the steady state itself does not depend on the masses)
    grown_force = read_result(tmp_path / RESULT_FILE)["force_cold_N"]
    assert grown_force == pytest.approx(res.force_cold_N, rel=1e-6)


@pytest.mark.engine
@needs_liggghts
def test_bed_columns_equal_chain(chain_run, tmp_path):
    _, chain = chain_run
    bed = simulate(_case(0.005, 1000.0, columns=(4, 4)), tmp_path)
    assert bed.column_force_N.shape == (16,)
    assert np.max(np.abs(bed.column_force_N / chain.force_N - 1.0)) <= 1e-6
    assert np.max(np.abs(bed.column_heat_W / chain.heat_W - 1.0)) <= 1e-6
    assert np.max(np.abs(bed.temperatures_K - chain.temperatures_K)) <= 1e-6


@pytest.mark.engine
@needs_liggghts
def test_two_mpi_ranks_match_one(chain_run, tmp_path):
    _, one = chain_run
    two = simulate(_case(0.005, 1000.0, columns=(2, 2)), tmp_path, np=2)
    assert two.n_ranks == 2
    assert abs(two.force_N / one.force_N - 1.0) <= 1e-6
    assert abs(two.heat_W / one.heat_W - 1.0) <= 1e-6
    assert np.max(np.abs(two.temperatures_K - one.temperatures_K)) <= 1e-4
    assert two.column_spread["force"] <= 1e-9


@pytest.mark.engine
@needs_liggghts
def test_expansion_cadence_does_not_change_answer(chain_run, tmp_path):
    _, every10 = chain_run
    for every in (1, 25):
        other = simulate(_case(0.005, 1000.0, expansion_every=every), tmp_path / str(every))
        assert abs(other.force_N / every10.force_N - 1.0) <= 1e-6
        assert np.max(np.abs(other.temperatures_K - every10.temperatures_K)) <= 1e-4


@pytest.mark.engine
@needs_liggghts
def test_case_directory_reproduces_with_plain_liggghts(chain_run, tmp_path):
    workdir, res = chain_run
    for name in (INPUT_FILE, "data.liggghts"):
        (tmp_path / name).write_bytes((workdir / name).read_bytes())
    subprocess.run(
        [str(find_liggghts()), "-in", INPUT_FILE, "-log", "none", "-screen", "none"],
        cwd=tmp_path,
        check=True,
    )
    again = read_result(tmp_path / RESULT_FILE)
    assert again["steps"] == res.steps
    assert again["force_cold_N"] == pytest.approx(res.force_cold_N, rel=1e-12)
    assert (tmp_path / ATOMS_FILE).exists()


@pytest.mark.engine
@needs_liggghts
def test_structured_output_and_scaling_recorded(chain_run, chain_case):
    workdir, res = chain_run
    numerics = choose_numerics(check_case(chain_case))
    assert res.heat_capacity_scale == pytest.approx(numerics.heat_capacity_scale, rel=1e-12)
    assert res.timestep_s == pytest.approx(numerics.timestep_s, rel=1e-12)
    hist = res.history
    assert list(hist["step"]) == sorted(hist["step"])
    assert hist["step"].iloc[-1] == res.steps
    assert hist[["force_change", "heat_imbalance"]].iloc[-1].max() < chain_case.tolerance
    d = res.to_dict()
    json.dumps(d)
    for key in ("force_N", "heat_W", "temperatures_K", "positions_m", "steps", "wall_time_s"):
        assert key in d
    assert d["converged"] is True
    assert d["heat_capacity_scale"] == res.heat_capacity_scale
    assert json.loads((workdir / "case.json").read_text())["case"]["conductance"] == "liggghts"


@pytest.mark.engine
@needs_liggghts
def test_step_limit_raises_and_yields_no_result(tmp_path):
    write_case(_case(0.05, 40.0, max_steps=100), tmp_path)
    with pytest.raises(UnconvergedError, match="did not converge within"):
        run_case(tmp_path)
    assert not (tmp_path / ATOMS_FILE).exists()
    assert read_result(tmp_path / RESULT_FILE)["converged"] is False
    with pytest.raises(UnconvergedError):
        parse_case(tmp_path)


@pytest.mark.engine
@needs_liggghts
def test_excessive_strain_loses_atoms(tmp_path):
    write_case(_case(0.8, 40.0), tmp_path)
    with pytest.raises(EngineFailedError, match="Lost atoms"):
        run_case(tmp_path)
    assert not (tmp_path / RESULT_FILE).exists()


@pytest.mark.engine
@needs_liggghts
def test_cross_engine_table(tmp_path):
    table = cross_engine_table(tmp_path, csv=tmp_path / "cross.csv", cases=VALIDATION_CASES[2:])
    assert (tmp_path / "cross.csv").read_text().startswith("strain,delta_T_K,")
    for _, row in table.iterrows():
        for eng in ("lammps", "liggghts"):
            assert abs(row[f"{eng}_force_vs_pma"]) <= 1e-5
            assert abs(row[f"{eng}_heat_vs_pma"]) <= 1e-5
        # LIGGGHTS conducts about sqrt(2 pi) times more; the laws explain all of it
        assert 2.4 < row["heat_ratio"] < math.sqrt(2.0 * math.pi)
        assert abs(row["heat_ratio_unexplained"]) <= 1e-5
        assert abs(row["force_ratio_unexplained"]) <= 1e-5


def test_an_explicit_foreign_conductance_law_is_refused():
    from analysis.dem.engines.liggghts import check_case

    case = DEMCase(
        engine="liggghts", strain=0.01, t_cold=300.0, t_hot=400.0, conductance="batchelor-obrien"
    )
    with pytest.raises(
        ParameterError, match="LIGGGHTS computes only the 'liggghts' conductance law"
    ):
        check_case(case)
