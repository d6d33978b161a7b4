"""What only LIGGGHTS does: its conduction law, its mass handling, LAMMPS beside it."""

from __future__ import annotations

import json
import math
import shutil

import numpy as np
import pytest

from analysis.contact import conductance, harmonic_conductivity
from analysis.dem.api import check_case, parse_case, run_case, simulate, write_case
from analysis.dem.case import DEMCase
from analysis.dem.engines.liggghts import ENGINE
from analysis.dem.errors import DEMError
from analysis.dem.numerics import choose_numerics
from analysis.dem.output import read_history, read_result
from analysis.report.crossengine import VALIDATION_CASES, cross_engine_table

R_REF = 1e-3
T_COLD = 300.0

needs_liggghts = pytest.mark.skipif(
    shutil.which("liggghts") is None,
    reason=f"LIGGGHTS is not installed; {ENGINE.install_hint}",
)


def _case(strain, dt, **kw):
    return check_case(
        DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw), "liggghts"
    )


@pytest.fixture(scope="module")
def chain_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("liggghts_chain")
    return workdir, simulate(_case(0.005, 1000.0), "liggghts", workdir)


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


@pytest.mark.parametrize("strain", [0.005, 0.05])
@pytest.mark.engine
@needs_liggghts
def test_zero_dt_forces_match_lammps(strain, tmp_path):
    lig = simulate(_case(strain, 0.0, tolerance=1e-9), "liggghts", tmp_path / "liggghts")
    lammps = DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD, tolerance=1e-9)
    lmp = simulate(lammps, "lammps", tmp_path / "lammps")
    assert abs(lig.force_N / lmp.force_N - 1.0) <= 1e-6
    assert lig.heat_W == 0.0


@pytest.mark.engine
@needs_liggghts
def test_mass_change_from_radius_update_is_detected_and_handled(chain_run, tmp_path):
    workdir, res = chain_run
    meta = json.loads((workdir / "case.json").read_text())
    m_ref = meta["numerics"]["mass_kg"]
    atoms = read_history(workdir / ENGINE.files.atoms)
    # handled: the spheres expanded by up to 1.7 %, their masses stayed the reference mass
    assert atoms["radius"].max() / R_REF - 1.0 > 0.015
    assert np.max(np.abs(atoms["mass"] / m_ref - 1.0)) <= 1e-12
    # detected: the same input without the mass reset runs, LIGGGHTS rescales every mass
    # with R^3 at fixed density, and parse_case refuses the result
    case = _case(0.005, 1000.0)
    write_case(case, tmp_path, "liggghts")
    text = (tmp_path / ENGINE.files.input).read_text()
    reset = "diameter v_diameter mass v_mass"
    assert text.count(reset) == 3
    assert text.count(f"property/atom mref {m_ref!r}") == 10
    (tmp_path / ENGINE.files.input).write_text(text.replace(reset, "diameter v_diameter"))
    run_case(tmp_path)
    grown = read_history(tmp_path / ENGINE.files.atoms)
    # the data file's densities give m_ref at the initial radii R_0, so m = m_ref (R/R_0)^3
    r_0 = case.radius_at(choose_numerics(case).initial_temperature_K)
    ratio = (grown["radius"].to_numpy() / r_0[grown["id"].to_numpy() - 1]) ** 3
    assert np.allclose(grown["mass"], m_ref * ratio, rtol=1e-12)
    assert np.max(np.abs(grown["mass"] / m_ref - 1.0)) > 1e-4
    with pytest.raises(DEMError, match="LIGGGHTS changed particle masses"):
        parse_case(tmp_path)
    # (the steady state itself does not depend on the masses)
    grown_force = read_result(tmp_path / ENGINE.files.result)["force_cold_N"]
    assert grown_force == pytest.approx(res.force_cold_N, rel=1e-6)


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
        assert 2.4 < row["liggghts_heat_ratio"] < math.sqrt(2.0 * math.pi)
        assert abs(row["liggghts_heat_ratio_unexplained"]) <= 1e-5
        assert abs(row["liggghts_force_ratio_unexplained"]) <= 1e-5


def test_the_engine_refuses_what_it_cannot_represent():
    """One law, `same` walls, no particle reaching both walls."""
    from analysis.validation import ParameterError

    assert ENGINE.laws == ("liggghts",)
    with pytest.raises(ParameterError, match="only the 'liggghts' conductance"):
        _case(0.05, 40.0, conductance="arithmetic")
    with pytest.raises(ParameterError, match="wall 'rigid' is not supported"):
        _case(0.05, 40.0, wall="rigid")
    with pytest.raises(ParameterError, match="n_particles >= 2"):
        _case(0.05, 40.0, n_particles=1)
