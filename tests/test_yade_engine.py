"""What only YADE does: its native conductance laws, its native thermal model, the hook."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from analysis.contact import CONDUCTANCE_LAWS, CONDUCTANCE_SUMMARIES, LawModel, conductance
from analysis.dem.api import check_case, simulate
from analysis.dem.case import DEMCase
from analysis.dem.engines.yade import ENGINE, wall_axes
from analysis.dem.numerics import choose_numerics, contact_state
from analysis.dem.reference import case_record, formed_radii, reference
from analysis.geometry.network import ContactNetwork
from analysis.models.pma import solve_pma
from analysis.readings import Readings
from analysis.report.crossengine import VALIDATION_CASES, cross_engine_table
from analysis.report.dem_tables import ValidationError, dem_tables, dem_validation, judge_validation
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
    with pytest.raises(ParameterError, match="path 'quasi-static' is not supported there"):
        check_case(_case(0.05, 1000.0, conductance="yade", path="quasi-static"), "yade")
    # 10^6 R_ref wall spheres reach every column: off their axis a column sees a curved wall
    with pytest.raises(ParameterError, match="reach every column"):
        check_case(_case(0.005, 40.0, conductance="yade", columns=(2, 2)), "yade")


def test_kern_walls_are_one_sphere_of_the_particle_radius_per_column():
    case = check_case(_case(0.005, 40.0, conductance="yade-kern", columns=(2, 3)), "yade")
    assert case.wall_radius == pytest.approx(1e-3)
    axes = wall_axes(case)
    assert len(axes) == 6
    assert sorted(axes) == sorted(map(tuple, case.packing.positions[::10, 1:]))


def test_the_reference_is_the_pma_under_the_laws_the_case_runs():
    """One mechanism for every law: a LIGGGHTS-law case gets the PMA under that law with the
    paper's model, a native YADE case the PMA under YADE's law model (exponential R(T),
    kno frozen at the initial radii, wall spheres)."""
    liggghts = check_case(_case(0.05, 1000.0), "liggghts")
    ref = reference(liggghts)
    assert (ref.law, ref.law_model) == ("liggghts", LawModel().describe())
    paper = solve_pma(liggghts.chain(), 0.05, T_COLD, T_COLD + 1000.0, conductance_law="liggghts")
    assert ref.force_N == paper.force_N
    for law, factor in (("yade", 1e6), ("yade-kern", 1.0)):
        case = check_case(_case(0.05, 1000.0, conductance=law), "yade")
        ref = reference(case)
        assert ref.law == law
        walls = f"wall spheres of {factor:g} R_ref"
        assert ref.law_model == f"exponential R(T), frozen Hertz stiffness, {walls}"
        native = solve_pma(case.chain(), 0.05, T_COLD, T_COLD + 1000.0, conductance_law=law,
                           radius_law="exponential", stiffness="frozen",
                           wall_radius=factor * 1e-3, frozen_radii=formed_radii(case))  # fmt: skip
        assert ref.force_N == native.force_N
        assert ref.heat_W == native.heat_W


def test_numerics_follow_the_walls_of_the_law():
    """A Kern wall sphere conducts ~1/R_w: the contact states the time step, heat capacity,
    damping, step limit and heat floor come from have the law model's wall spheres (R_ref
    here: a quarter of the flat-wall conductance), and the heat floor is the reference's
    heat flow at 1 K."""
    case = check_case(_case(0.005, 40.0, conductance="yade-kern"), "yade")
    num = choose_numerics(case)
    x, r0 = case.packing.positions, case.radius_at(num.initial_temperature_K)
    state = contact_state(case, ContactNetwork.build(case.packing, x, r0), x, r0)
    wall = state.j < 0
    r, gamma, k = r0[state.i[wall]], state.overlap_m[wall], case.laws.material.conductivity
    sphere = conductance("yade-kern", k, k, r, case.wall_radius, gamma)
    assert np.allclose(state.conductance_W_K[wall], sphere, rtol=1e-12, atol=0.0)
    assert np.all(sphere < 0.5 * conductance("yade-kern", k, k, r, np.inf, gamma))
    assert 0.5 < num.heat_floor_W / (reference(case).heat_W / 40.0) < 2.0  # the heat at 1 K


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
#: YADE's native laws: ThermalEngine's default conductance and its Kern variant.
NATIVE_LAWS = ["yade", "yade-kern"]


@needs_yade
@pytest.mark.engine
@pytest.mark.parametrize("law", NATIVE_LAWS)
@pytest.mark.parametrize(("strain", "dt"), PAPER_CASES)
def test_native_mode_reaches_the_pma_under_yade_laws(strain, dt, law, tmp_path):
    """ThermalEngine with sphere walls, started from the linear temperature profile: the PMA
    under YADE's laws (exponential R(T), kno frozen at the initial radii, wall spheres)
    predicts F and Q to 1e-5, and both are far from the paper's steady state (the default
    law conducts 4 to 15 times the paper's heat, the Kern law 0.13 to 0.45 times)."""
    case = check_case(_case(strain, dt, conductance=law), "yade")
    res = simulate(case, "yade", tmp_path)
    ref = reference(case)
    assert case.wall_radius == pytest.approx(1e3 if law == "yade" else 1e-3)
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3
    paper = reference(case.with_conductance("batchelor-obrien"))
    ratio = res.heat_W / paper.heat_W
    assert ratio > 4.0 if law == "yade" else 0.1 < ratio < 0.5


@needs_yade
@pytest.mark.engine
def test_kern_bed_of_columns_reaches_the_tiled_pma(tmp_path):
    """2 x 2 columns, each on its own wall spheres (ThermalEngine's wall totals over the four
    bodies of a side equal the per-contact sums): every column is the PMA chain."""
    case = check_case(_case(0.005, 40.0, conductance="yade-kern", n_particles=3, columns=(2, 2)),
                      "yade")  # fmt: skip
    res = simulate(case, "yade", tmp_path)
    ref = reference(case)
    assert abs(res.force_N / ref.force_N - 1.0) <= 1e-5
    assert abs(res.heat_W / ref.heat_W - 1.0) <= 1e-5
    assert np.max(np.abs(res.temperatures_K - ref.temperatures_K)) <= 1e-3


@needs_yade
@pytest.mark.engine
def test_a_native_record_validates_against_the_pma_under_its_laws(tmp_path):
    """The record of a native YADE case holds the PMA under YADE's laws: the validation
    table names that law and passes at 1e-5; the paper's PMA in its place (what the record
    held before) fails the validation, naming the law."""
    case = check_case(_case(0.05, 40.0, conductance="yade"), "yade")
    result = simulate(case, "yade", tmp_path)
    record = case_record(tmp_path, "eps0.05_dT40", result)
    assert record["reference"]["law"] == "yade"
    cases, particles = dem_tables([("record.json", record)])
    table = judge_validation(dem_validation(cases, particles, Readings()), 1e-5)
    row = table.iloc[0]
    assert row["reference_law"] == "yade"
    assert row["reference_model"].startswith("exponential R(T), frozen Hertz stiffness")
    assert row["err_force"] <= 1e-5
    assert row["err_heat"] <= 1e-5
    assert not row["flagged"]
    paper = reference(case.with_conductance("batchelor-obrien"))
    cases = cases.assign(heat_pma_W=paper.heat_W)
    with pytest.raises(ValidationError, match=r"heat: DEM \S+ W vs PMA \(yade law\)"):
        judge_validation(dem_validation(cases, particles, Readings()), 1e-5)


def test_native_reference_models_the_stiffness_frozen_at_the_initial_radii():
    """The frozen stiffness matters beyond the tolerance: kno of the reference radii (a
    uniform start at T_ref) instead of the initial ones moves F by more than 1e-5."""
    case = check_case(_case(0.05, 1000.0, conductance="yade"), "yade")
    ref = reference(case)
    at_ref = solve_pma(case.chain(), 0.05, T_COLD, T_COLD + 1000.0, conductance_law="yade",
                       radius_law="exponential", stiffness="frozen",
                       wall_radius=case.wall_radius)  # fmt: skip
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
