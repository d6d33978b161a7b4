import numpy as np
import pytest

from analysis.models.solve import Setup
from analysis.readings import Readings
from analysis.report.claims import (
    CLAIMS,
    ClaimLoads,
    Evidence,
    claims_by_readings,
    claims_table,
    eq26_reduces_to_eq16,
    icma_heat_is_6pct,
    icma_heat_within_6pct,
    verdict_matrix_markdown,
)
from analysis.validation import ParameterError


@pytest.fixture
def setup(steel):
    return Setup(steel, 10, 1e-3, 300.0, 300.0)


@pytest.fixture
def loads():
    return ClaimLoads(
        strains=np.linspace(0.001, 0.05, 15),
        thermal_loads=np.linspace(0.0, 1000.0, 11),
        low_strain=0.005,
        high_strain=0.05,
        low_thermal_load=40.0,
        high_thermal_load=1000.0,
        map_strains=np.linspace(0.001, 0.05, 8),
        map_thermal_loads=np.linspace(0.0, 1000.0, 6),
    )


def test_claim_loads_validate():
    good = {
        "strains": [0.01, 0.02],
        "thermal_loads": [0.0, 10.0],
        "low_strain": 0.01,
        "high_strain": 0.02,
        "low_thermal_load": 1.0,
        "high_thermal_load": 2.0,
        "map_strains": [0.01, 0.02],
        "map_thermal_loads": [0.0, 1.0],
    }
    ClaimLoads(**good)
    with pytest.raises(ParameterError, match="strains must hold"):
        ClaimLoads(**{**good, "strains": [0.01, 1.5]})
    with pytest.raises(ParameterError, match="map_thermal_loads must hold"):
        ClaimLoads(**{**good, "map_thermal_loads": [-1.0, 1.0]})
    with pytest.raises(ParameterError, match="low_strain < high_strain"):
        ClaimLoads(**{**good, "low_strain": 0.03})


def test_from_config_takes_panel_values_and_grids():
    curves = {
        "strain": {"min": 0.001, "max": 0.05, "n": 5},
        "thermal_load": {"min": 0.0, "max": 1000.0, "n": 3},
        "figure_strains": [0.05, 0.005],
        "figure_thermal_loads": [40.0, 1000.0],
    }
    grid_map = {
        "strain": {"min": 0.01, "max": 0.02, "n": 2},
        "thermal_load": curves["thermal_load"],
    }
    loads = ClaimLoads.from_config(curves, grid_map)
    assert (loads.low_strain, loads.high_strain) == (0.005, 0.05)
    np.testing.assert_array_equal(loads.map_strains, [0.01, 0.02])
    assert loads.strains.size == 5


def test_claims_under_the_default_readings(setup, loads):
    table = claims_table(setup, loads).set_index("claim")
    assert len(table) == len(CLAIMS)
    assert table.index.is_unique
    for column in ("source", "statement", "measure", "criterion"):
        assert table[column].str.len().min() > 3
    # Eq 26 reduces to Eq 16 at T1 = T2 = T_ref (to round-off)
    assert table.loc["eq26_to_eq16", "found"] < 1e-12
    assert table.loc["eq22_vs_eq23", "found"] < 1e-3
    # the high-thermal, low-strain corner: CMA over-predicts the force by tens of percent
    assert table.loc["discrepancy_force_high_dT_low_eps", "holds"]
    assert 0.3 < table.loc["discrepancy_force_high_dT_low_eps", "found"] < 1.5
    better = table.loc["icma_force_better_high_dT_low_eps"]
    assert better["found"] < better["compared_to"]
    assert better["holds"]
    assert table["holds"].map(type).eq(bool).all()


def test_verdict_follows_the_number(setup, loads):
    r = icma_heat_within_6pct(Evidence(setup, loads))
    assert r.holds == (r.found <= 0.06)
    assert r.found > 0.0


@pytest.mark.parametrize(
    "readings",
    [Readings(), Readings(modulus="lambda+mu"), Readings(eq18_temperature="printed")],
)
def test_eq26_to_eq16_holds_under_every_reading(setup, loads, readings):
    r = eq26_reduces_to_eq16(Evidence(setup.with_readings(readings), loads))
    assert r.holds
    assert r.found < 1e-12


def test_claims_by_readings_marks_changed_verdicts(setup, loads):
    base = claims_table(setup, loads)
    table = claims_by_readings(setup, loads, base)
    readings = list(dict.fromkeys(table["reading"]))
    assert readings[0] == "default"
    assert len(readings) == 1 + 10
    assert len(table) == len(readings) * len(CLAIMS)
    default = table[table["reading"] == "default"]
    assert not default["verdict_changed"].any()
    verdict = dict(zip(base["claim"], base["holds"], strict=True))
    expected = table["holds"] != table["claim"].map(verdict)
    assert (table["verdict_changed"] == expected).all()
    # the (λ + μ) reading of the 1D law loses the Improved-CMA's advantage in Fig 4b
    flip = table[
        (table["reading"] == "modulus=lambda+mu")
        & (table["claim"] == "icma_force_better_high_dT_low_eps")
    ]
    assert flip["verdict_changed"].item()
    # a continuum-only reading leaves every PMA-only number unchanged
    same = table[table["reading"] == "alpha_tilde=eq23"].set_index("claim")["found"]
    ref = default.set_index("claim")["found"]
    assert same["continuum_differs_zero_dT"] == ref["continuum_differs_zero_dT"]


def test_memo_reuses_pma_solutions_across_continuum_readings(setup, loads):
    memo: dict = {}
    claims_table(setup, loads, memo)
    pma = sum(1 for k in memo if k[0] == "pma")
    claims_table(setup.with_readings(Readings(packing_fraction="compacted")), loads, memo)
    assert sum(1 for k in memo if k[0] == "pma") == pma
    claims_table(setup.with_readings(Readings(wall="rigid")), loads, memo)
    assert sum(1 for k in memo if k[0] == "pma") == 2 * pma


def test_verdict_matrix_markdown(setup, loads):
    table = claims_by_readings(setup, loads)
    text = verdict_matrix_markdown(table)
    lines = text.strip().splitlines()
    assert lines[0].startswith("| claim | default | conductance=eq8-printed")
    assert len(lines) == 2 + len(CLAIMS)
    assert all(line.count("|") == 2 + 11 for line in lines)
    assert "(changed)" in text


def test_claims_state_their_conditions_and_use_the_paper_case(steel, loads):
    small = Setup(steel, 3, 1e-3, 300.0, 300.0)
    paper = claims_table(small, loads).set_index("claim")
    assert (paper["n_particles"] == 10).all()
    assert paper["judged_on"].eq("paper case (N = 10)").all()
    assert paper["wall"].eq("same").all()
    assert paper["readings"].eq("default").all()
    own = claims_table(small, loads, paper_case=False).set_index("claim")
    assert (own["n_particles"] == 3).all()
    assert own["judged_on"].str.contains("not the paper's").all()
    rigid = claims_table(small.with_readings(Readings(wall="rigid")), loads)
    assert rigid["wall"].eq("rigid").all()
    assert rigid["readings"].eq("wall=rigid").all()


def test_six_percent_reported_both_ways(setup, loads):
    ev = Evidence(setup, loads)
    bound, value = icma_heat_within_6pct(ev), icma_heat_is_6pct(ev)
    assert bound.found == value.found == pytest.approx(0.0297, abs=5e-4)
    assert bound.holds
    assert not value.holds


def test_hidden_cases_are_exposed(setup, loads):
    table = claims_table(setup, loads).set_index("claim")
    # Fig 4a: under 1 % of the panel's largest force, but tens of percent locally at ε = 0.001
    panel = table.loc["icma_overlaps_cma_low_dT"]
    local = table.loc["icma_overlaps_cma_low_dT_local"]
    assert panel["holds"]
    assert not local["holds"]
    assert local["found"] > 10 * panel["found"]
    # the CMA force is closer to the PMA at low ΔT (ε = 0.005) and everywhere at ε = 0.05
    low = table.loc["icma_force_closer_pointwise_eps_0.005"]
    assert 0.0 < low["found"] < 1.0
    assert "100" in low["measure"]
    assert table.loc["icma_force_closer_pointwise_eps_0.05", "found"] == 0.0
    elastic = table.loc["elastic_share_of_map"]
    assert elastic["found"] == 0.0
    assert not elastic["holds"]


def test_limit_shares_count_the_map_points_inside(setup, loads):
    from analysis.report.tables import validity_row

    table = claims_table(setup, loads).set_index("claim")
    rows = [validity_row(setup, e, t) for e in loads.map_strains for t in loads.map_thermal_loads]
    for claim, flag in (
        ("elastic_share_of_map", "elastic"),
        ("small_contact_share_of_map", "small_contact"),
        ("low_biot_share_of_map", "low_biot"),
    ):
        assert table.loc[claim, "found"] == pytest.approx(np.mean([r[flag] for r in rows]))
    # on the paper's chain a few low-strain points have small contacts and low Biot
    assert 0.0 < table.loc["small_contact_share_of_map", "found"] < 1.0
    assert 0.0 < table.loc["low_biot_share_of_map", "found"] < 1.0
    assert table.loc["small_contact_share_of_map", "material"] == "304ss"


def test_claims_under_a_temperature_dependent_material_do_not_reuse_constant_solutions(
    setup, loads
):
    from dataclasses import replace

    from analysis.materials import get_material

    small = ClaimLoads(
        strains=np.array([0.005, 0.05]),
        thermal_loads=np.array([0.0, 1000.0]),
        low_strain=0.005,
        high_strain=0.05,
        low_thermal_load=40.0,
        high_thermal_load=1000.0,
        map_strains=np.array([0.005, 0.05]),
        map_thermal_loads=np.array([0.0, 1000.0]),
    )
    memo: dict = {}
    const = claims_table(setup, small, memo).set_index("claim")
    tdep = claims_table(replace(setup, material=get_material("304ss-t")), small, memo)
    tdep = tdep.set_index("claim")
    assert tdep["material"].eq("304ss-t").all()
    assert list(tdep.index) == list(const.index)
    # E(T) and k(T) move the PMA at ΔT = 1000 K, so the heat claim's number moves
    name = "icma_pma_heat_max_6pct"
    assert abs(tdep.loc[name, "found"] - const.loc[name, "found"]) > 0.01
