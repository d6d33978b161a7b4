"""What only YADE does: its native conductance laws, its native thermal model, the hook."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from analysis.contact import CONDUCTANCE_LAWS, CONDUCTANCE_SUMMARIES, conductance
from analysis.dem.api import check_case, simulate
from analysis.dem.case import DEMCase
from analysis.dem.engines.yade import ENGINE, native_reference, wall_radius
from analysis.dem.reference import reference
from analysis.models.pma import solve_pma
from analysis.report.crossengine import VALIDATION_CASES, cross_engine_table
from analysis.validation import ParameterError

T_COLD = 300.0

needs_yade = pytest.mark.skipif(
    shutil.which("yade") is None, reason=f"YADE is not installed; {ENGINE.install_hint}"
)


def _case(strain, dt, **kw):
    return DEMCase.lattice(strain=strain, t_cold=T_COLD, t_hot=T_COLD + dt, **kw)


def _thermal_cpp(k1, k2, r1, r2, pd, kern):
    """ThermalEngine::computeSolidSolidFluxes (pkg/pfv/Thermal.cpp, 2023.02a)."""
    d = r1 + r2 - pd
    big, small = max(r1, r2), min(r1, r2)
    if kern:
        rc = math.sqrt((-d + small - big) * (-d - small + big) * (-d + small + big)
                       * (d + small + big)) / (2.0 * d)  # fmt: skip
        return 2.0 * (k1 + k2) * rc * rc / d
    return 2.0 * (k1 + k2) * r1 * r2 / d


@pytest.mark.parametrize("law", ["yade", "yade-kern"])
@pytest.mark.parametrize(
    ("k1", "k2", "r1", "r2", "pd"),
    [(16.2, 16.2, 1e-3, 1e-3, 1e-5), (10.0, 30.0, 1e-3, 2e-3, 3e-5), (16.2, 16.2, 1e-3, 1e3, 2e-5)],
)
def test_native_laws_are_thermal_cpp(law, k1, k2, r1, r2, pd):
    mine = float(conductance(law, k1, k2, r1, r2, pd))
    assert mine == pytest.approx(_thermal_cpp(k1, k2, r1, r2, pd, law == "yade-kern"), rel=1e-9)


def test_native_law_is_far_from_the_paper():
    """Particle radii instead of the contact radius: 4.7x Batchelor-O'Brien on the chain."""
    h = conductance("yade", 16.2, 16.2, 1e-3, 1e-3, 1e-5)
    paper = conductance("batchelor-obrien", 16.2, 16.2, 1e-3, 1e-3, 1e-5)
    assert h / paper > 4.0


def test_native_mode_refuses_what_thermal_engine_lacks():
    with pytest.raises(ParameterError, match="'same'"):
        check_case(_case(0.05, 1000.0, conductance="yade", wall="rigid"), "yade")
    with pytest.raises(ParameterError, match="not"):
        check_case(_case(0.05, 1000.0, conductance="liggghts"), "yade")


@needs_yade
@pytest.mark.engine
def test_paper_mode_reaches_the_pma(tmp_path):
    case = check_case(_case(0.05, 1000.0), "yade")
    res = simulate(case, "yade", tmp_path)
    ref = reference(case)
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3


PAPER_CASES = [(0.005, 40.0), (0.005, 1000.0), (0.05, 40.0), (0.05, 1000.0)]


@needs_yade
@pytest.mark.engine
@pytest.mark.parametrize(("strain", "dt"), PAPER_CASES)
def test_native_mode_reaches_the_pma_under_yade_laws(strain, dt, tmp_path):
    """ThermalEngine with sphere walls, started from the linear temperature profile: the PMA
    under YADE's laws (exponential R(T), kno frozen at the initial radii, wall spheres)
    predicts F and Q to 1e-5, and both are far from the paper's steady state."""
    case = check_case(_case(strain, dt, conductance="yade"), "yade")
    res = simulate(case, "yade", tmp_path)
    ref = native_reference(case)
    assert wall_radius(case) == pytest.approx(1e3)
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    paper = reference(case.with_conductance("batchelor-obrien"))
    assert res.heat_W / paper.heat_W > 4.0


def test_native_reference_models_the_stiffness_frozen_at_the_initial_radii():
    """The frozen stiffness matters beyond the tolerance: kno of the reference radii (a
    uniform start at T_ref) instead of the initial ones moves F by more than 1e-5."""
    case = check_case(_case(0.05, 1000.0, conductance="yade"), "yade")
    ref = native_reference(case)
    at_ref = solve_pma(case.chain(), 0.05, T_COLD, T_COLD + 1000.0, conductance_law="yade",
                       radius_law="exponential", stiffness="frozen",
                       wall_radius=wall_radius(case))  # fmt: skip
    assert abs(at_ref.force_N / ref.force_N - 1.0) > 1e-5
    assert at_ref.heat_W == pytest.approx(ref.heat_W, rel=1e-3)


def test_every_law_has_the_summary_the_cross_engine_table_explains_it_by():
    assert tuple(CONDUCTANCE_SUMMARIES) == CONDUCTANCE_LAWS


@needs_yade
@pytest.mark.engine
def test_cross_engine_table_has_yade_columns_explained_by_its_laws(tmp_path):
    """YADE's native mode next to LAMMPS: the PMA under each engine's laws explains the
    YADE/LAMMPS ratios (Q about 3.75x at eps 0.05, dT 1000 K), and the row says why."""
    table = cross_engine_table(tmp_path, cases=VALIDATION_CASES[3:], conductance={"yade": "yade"})
    row = table.iloc[0]
    assert abs(row["yade_force_vs_pma"]) <= 1e-5
    assert abs(row["yade_heat_vs_pma"]) <= 1e-5
    assert 3.0 < row["yade_heat_ratio"] < 5.0
    assert abs(row["yade_heat_ratio_unexplained"]) <= 1e-5
    assert abs(row["yade_force_ratio_unexplained"]) <= 1e-5
    assert "YADE: ThermalEngine H = 2 (k1 + k2) R1 R2/d" in row["explanation"]
    assert "LAMMPS: H = 2 a k" in row["explanation"]
