import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.dem.api import simulate
from analysis.dem.case import DEMCase
from analysis.dem.reference import case_record
from analysis.materials import STAINLESS_304
from analysis.models.alpha_tilde import alpha_tilde_eq22, alpha_tilde_eq23
from analysis.models.effective_medium import packing_fraction
from analysis.models.solve import MODELS, Setup, solve_model
from analysis.readings import ALTERNATIVES, Readings
from analysis.report.dem_tables import (
    VALIDATION_COLUMNS,
    RecordError,
    dem_tables,
    dem_validation,
    read_records,
)
from analysis.report.tables import (
    alpha_tilde_table,
    alternatives,
    displacement_profiles,
    grid,
    model_curves,
    ratio_map,
    readings_sensitivity,
)
from analysis.validation import ParameterError


@pytest.fixture
def setup(steel):
    return Setup(steel, 6, 1e-3, 300.0, 300.0)


def test_setup_validates_and_names_the_parameter(steel):
    with pytest.raises(ParameterError, match="radius must be > 0 m"):
        Setup(steel, 10, -1e-3, 300.0, 300.0)
    with pytest.raises(ParameterError, match="t_cold must be > 0 K"):
        Setup(steel, 10, 1e-3, -5.0, 300.0)
    with pytest.raises(ParameterError, match="n_particles must be an integer >= 1"):
        Setup(steel, 0, 1e-3, 300.0, 300.0)


def test_setup_from_config():
    s = Setup.from_config(
        {
            "material": "304ss",
            "n_particles": 4,
            "radius": 2e-3,
            "t_cold": 310.0,
            "t_ref": 290.0,
            "readings": {"modulus": "lambda+mu", "coordination": 5.0},
        }
    )
    assert s.material is STAINLESS_304
    assert (s.n_particles, s.radius, s.t_cold, s.t_ref) == (4, 2e-3, 310.0, 290.0)
    assert s.readings == Readings(modulus="lambda+mu", coordination=5.0)
    assert s.initial_length == pytest.approx(16e-3)
    assert s.cross_section == pytest.approx(16e-6)
    with pytest.raises(ParameterError, match="unknown modulus"):
        Setup.from_config({**s.__dict__, "material": "304ss", "readings": {"modulus": "x"}})


def test_grid():
    np.testing.assert_array_equal(grid({"min": 0.0, "max": 1.0, "n": 3}), [0.0, 0.5, 1.0])
    with pytest.raises(ParameterError, match="n must be an integer >= 1"):
        grid({"min": 0.0, "max": 1.0, "n": 0})


def test_model_curves_are_solve_model_values(setup):
    strains, loads = [0.005, 0.02, 0.05], [0.0, 300.0, 1000.0]
    table = model_curves(setup, strains, loads, [40.0, 1000.0], [0.005, 0.05])
    assert len(table) == 3 * (2 * 3 + 2 * 3)
    assert set(table["sweep"]) == {"strain", "thermal_load"}
    for row in table.sample(12, random_state=1).itertuples():
        r = solve_model(
            row.model,
            row.strain,
            300.0,
            300.0 + row.delta_T_K,
            n_particles=6,
            radius=1e-3,
            t_ref=300.0,
        )
        assert row.force_N == r.force_N
        assert row.heat_W == r.heat_W
        assert row.stress_Pa == r.stress_Pa
        assert row.t_hot_K == row.t_cold_K + row.delta_T_K


def test_ratio_map_matches_point_solutions(setup):
    table = ratio_map(setup, [0.004, 0.03], [0.0, 200.0, 1000.0])
    assert len(table) == 6
    for row in table.itertuples():
        sol = {m: setup.solve(m, row.strain, row.delta_T_K) for m in MODELS}
        assert row.force_pma_N == sol["pma"].force_N
        assert row.force_cma_N == pytest.approx(sol["cma"].force_N, rel=1e-12)
        assert row.force_icma_N == pytest.approx(sol["icma"].force_N, rel=1e-12)
        assert row.heat_cma_W == pytest.approx(sol["cma"].heat_W, rel=1e-12, abs=0.0)
        assert row.force_ratio_cma == pytest.approx(sol["cma"].force_N / sol["pma"].force_N)
        if row.delta_T_K == 0.0:
            assert np.isnan(row.heat_ratio_cma)
            assert np.isnan(row.heat_ratio_icma)
        else:
            assert row.heat_ratio_icma == pytest.approx(sol["icma"].heat_W / sol["pma"].heat_W)


def test_displacement_profiles(setup):
    table = displacement_profiles(setup, [(0.005, 1000.0)])
    assert len(table) == 3 * setup.n_particles
    pma = setup.solve("pma", 0.005, 1000.0)
    rows = table[table["model"] == "pma"].sort_values("particle")
    np.testing.assert_array_equal(rows["displacement_m"], pma.displacements_m)
    np.testing.assert_allclose(rows["initial_position_m"], (2 * np.arange(1, 7) - 1) * 1e-3)
    assert (rows["displacement_m"] < 0).all()


def test_alpha_tilde_table_uses_eq22_and_eq23(setup, steel):
    eps = np.array([0.001, 0.01, 0.05])
    table = alpha_tilde_table(setup, eps, [40.0, 1000.0])
    assert set(table["form"]) == {"eq22", "eq23"}
    row = table[(table["form"] == "eq23") & (table["delta_T_K"] == 1000.0)].iloc[-1]
    expected = alpha_tilde_eq23(
        row.stress_Pa,
        800.0,
        300.0,
        steel.expansion,
        steel.normal_stiffness,
        packing_fraction(0.05),
    )
    assert row.alpha_tilde_per_K == pytest.approx(float(expected), rel=1e-14)
    e22 = table[table["form"] == "eq22"]
    assert np.all(e22["alpha_ratio"] > 0.6)  # (3/5)α plus a positive stress term
    lowest = alpha_tilde_eq22(0.0, 320.0, 300.0, steel.expansion, steel.normal_stiffness, 0.5)
    assert float(lowest) / steel.expansion == pytest.approx(0.6)
    # Eq 23 is the first-order form of Eq 22: they agree closely along these states
    e23 = table[table["form"] == "eq23"]
    np.testing.assert_allclose(e23["alpha_ratio"], e22["alpha_ratio"], rtol=1e-5)


def test_alternatives_skip_the_current_reading():
    base = Readings()
    labels = [label for label, _ in alternatives(base)]
    assert len(labels) == len(ALTERNATIVES)
    rigid = Readings(wall="rigid")
    labels = dict(alternatives(rigid))
    assert "wall=rigid" not in labels
    assert labels["modulus=lambda+mu"] == Readings(wall="rigid", modulus="lambda+mu")


def test_readings_sensitivity_changes_only_what_a_reading_touches(setup):
    table = readings_sensitivity(setup, [(0.005, 1000.0), (0.05, 0.0)])
    assert len(table) == len(ALTERNATIVES) * 3 * 2
    pf = table[table["reading"] == "packing_fraction=compacted"]
    assert (pf[pf["model"] == "pma"]["force_change"] == 0.0).all()
    assert (pf[pf["model"] == "cma"]["force_change"] > 0.0).all()
    cond = table[(table["reading"] == "conductance=eq8-printed") & (table["delta_T_K"] > 0)]
    # Eq 8 as printed quarters the contact conductance of every contact
    assert cond[cond["model"] == "pma"]["heat_change"].iloc[0] == pytest.approx(-0.75)
    assert (cond[cond["model"] != "pma"]["heat_change"] == 0.0).all()
    assert table[table["delta_T_K"] == 0.0]["heat_change"].isna().all()


def test_empty_dem_tables_have_headers():
    cases, particles = dem_tables([])
    assert cases.empty
    assert particles.empty
    assert list(cases.columns[:4]) == ["engine", "case", "strain", "delta_T_K"]
    table = dem_validation(cases, particles, Readings())
    assert table.empty
    assert list(table.columns) == list(VALIDATION_COLUMNS)


@pytest.fixture(scope="module")
def lammps_record(tmp_path_factory):
    case = DEMCase.lattice(n_particles=4, strain=0.01, t_cold=300.0, t_hot=800.0)
    workdir = tmp_path_factory.mktemp("record")
    result = simulate(case, "lammps", workdir)
    record = json.loads(json.dumps(case_record(workdir, "eps0.01_dT500", result)))
    return result, record


@pytest.mark.engine
def test_dem_tables_and_validation_from_a_real_lammps_run(lammps_record, tmp_path: Path):
    result, record = lammps_record
    cases, particles = dem_tables([("record.json", record)])
    assert len(cases) == 1
    assert len(particles) == 4
    row = cases.iloc[0]
    assert row["delta_T_K"] == 500.0
    assert row["stress_Pa"] == pytest.approx(result.force_N / 4e-6)
    assert row["force_pma_N"] == pytest.approx(result.force_N, rel=1e-5)
    assert bool(row["converged"])
    # the CSV round trip the workflow uses keeps every value
    tmp = tmp_path / "c.csv"
    cases.to_csv(tmp, index=False)
    pd.testing.assert_frame_equal(pd.read_csv(tmp), cases)
    table = dem_validation(cases, particles, Readings())
    v = table.iloc[0]
    assert v["conductance"] == v["reference_law"] == "batchelor-obrien"
    assert v["reference_model"] == "linear R(T), current Hertz stiffness, flat walls"
    for col in ("err_force", "err_heat", "err_temperature", "err_position"):
        assert v[col] < 1e-4, col
    assert v["force_ratio_cma_dem"] == pytest.approx(v["force_cma_N"] / v["force_dem_N"])


def _spoil(record, path, value):
    spoiled = json.loads(json.dumps(record))
    *keys, last = path
    target = spoiled
    for k in keys:
        target = target[k]
    if isinstance(target[last], list):
        target[last] = [value] * len(target[last])
    else:
        target[last] = value
    return spoiled


@pytest.mark.engine
@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        (("result", "converged"), False, "not converged"),
        (("result", "force_N"), float("nan"), "force_N is not a finite"),
        (("result", "force_cold_N"), float("nan"), "force_cold_N is not a finite"),
        (("result", "heat_hot_W"), None, "heat_hot_W is not a finite"),
        (("result", "radii_m"), float("inf"), r"result.radii_m\[0\] is not a finite"),
        (("result", "temperatures_K"), float("nan"), r"result.temperatures_K\[0\] is not a finite"),
        (("reference", "heat_W"), float("nan"), "reference.heat_W is not a finite"),
        (("lattice", "layer_x_m"), float("nan"), "layer_x_m"),
        (("lattice", "force_per_column_N"), "1.0", "force_per_column_N"),
        (("case", "loads"), {}, "not a complete DEM record"),
    ],
)
def test_dem_tables_refuse_records_with_a_bad_field(lammps_record, path, value, match):
    _, record = lammps_record
    with pytest.raises(RecordError, match=f"record.json: .*{match}"):
        dem_tables([("record.json", _spoil(record, path, value))])


def test_unreadable_records_are_named_with_the_recovery(tmp_path):
    path = tmp_path / "record.json"
    path.write_text('{"case_id": ')
    with pytest.raises(RecordError, match=r"record.json: not a readable DEM record .* delete it"):
        read_records([path])


def test_validity_columns_are_pma_validity(setup):
    from analysis.models.pma import solve_pma
    from analysis.models.validity import pma_validity
    from analysis.report.tables import VALIDITY_COLUMNS

    curves = model_curves(setup, [0.005, 0.05], [40.0], [1000.0], [0.005])
    ratio = ratio_map(setup, [0.005, 0.05], [0.0, 1000.0])
    profiles = displacement_profiles(setup, [(0.05, 1000.0)])
    alpha = alpha_tilde_table(setup, [0.005, 0.05], [1000.0])
    sens = readings_sensitivity(setup, [(0.05, 1000.0)])
    for table in (curves, ratio, profiles, alpha, sens):
        assert set(VALIDITY_COLUMNS) <= set(table.columns)
    for table in (curves, ratio, profiles, alpha):
        for row in table.drop_duplicates(["strain", "delta_T_K"]).itertuples():
            t2 = setup.t_cold + row.delta_T_K
            r = solve_pma(setup.chain, row.strain, setup.t_cold, t2, t_ref=setup.t_ref)
            block = pma_validity(r, setup.chain, setup.t_cold, t2)
            for key in VALIDITY_COLUMNS:
                assert getattr(row, key) == block[key], key
    # an alternative wall model has its own validity
    rigid = sens[sens["reading"] == "wall=rigid"].iloc[0]
    t2 = setup.t_cold + 1000.0
    r = solve_pma(setup.chain, 0.05, setup.t_cold, t2, t_ref=setup.t_ref, wall="rigid")
    block = pma_validity(r, setup.chain, setup.t_cold, t2, wall="rigid")
    assert rigid["max_pressure_to_yield_ratio"] == block["max_pressure_to_yield_ratio"]


def test_material_effect_is_zero_for_the_same_material_and_measures_304ss_t(setup):
    from analysis.materials import get_material
    from analysis.report.tables import alpha_tilde_at, material_effect

    loads = [(0.005, 40.0), (0.05, 1000.0)]
    same = material_effect(setup, setup.material, loads)
    for q in ("force", "heat", "alpha_tilde"):
        np.testing.assert_array_equal(same[f"{q}_change"], 0.0)
    # with constant properties α̃ is Eq 22 with the scalars at the PMA stress
    row = same.iloc[1]
    pma = setup.solve("pma", 0.05, 1000.0)
    t_mean = setup.t_cold + 500.0
    eq22 = alpha_tilde_eq22(
        pma.stress_Pa,
        t_mean,
        setup.t_ref,
        setup.material.expansion,
        setup.material.normal_stiffness,
        packing_fraction(0.05, "printed"),
    )
    assert row["alpha_tilde_per_K"] == pytest.approx(float(eq22), rel=1e-12)
    assert alpha_tilde_at(setup.material, setup, 0.05, t_mean, pma.stress_Pa) == pytest.approx(
        float(eq22), rel=1e-12
    )
    tdep = material_effect(setup, get_material("304ss-t"), loads).set_index("delta_T_K")
    # hot: the modulus falls (F down), the conductivity rises (Q up)
    assert tdep.loc[1000.0, "force_change"] < -0.2
    assert tdep.loc[1000.0, "heat_change"] > 0.2
    assert abs(tdep.loc[40.0, "force_change"]) < 0.02
    assert tdep.loc[1000.0, "force_N"] == pytest.approx(
        setup.with_readings(setup.readings).solve("pma", 0.05, 1000.0).force_N
        * (1 + tdep.loc[1000.0, "force_change"])
    )
