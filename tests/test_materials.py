import dataclasses
import math

import numpy as np
import pytest

from analysis.materials import (
    STAINLESS_304,
    STAINLESS_304_T,
    Material,
    get_material,
    material_radius,
    thermal_radius_expression,
)
from analysis.models.pma import Chain, solve_pma
from analysis.properties import PropertyTable
from analysis.validation import ParameterError


def test_304ss_preset_matches_paper():
    # Paper Sec 2.3: E = 193 GPa, k = 15 W/mK, ν = 0.29, α = 17.3e-6 1/K
    m = get_material("304ss")
    assert (m.youngs_modulus, m.poisson_ratio, m.conductivity, m.expansion) == (
        193e9,
        0.29,
        15.0,
        17.3e-6,
    )


def test_normal_stiffness_eq12():
    # Eq 12: C_n = 4μ/(1 − ν) = 2E/(1 − ν²); hand value 2·193e9/(1 − 0.0841) = 4.21443e11 Pa
    m = STAINLESS_304
    assert m.normal_stiffness == pytest.approx(4.0 * m.shear_modulus / (1 - m.poisson_ratio))
    assert m.normal_stiffness == pytest.approx(4.214434e11, rel=1e-6)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("youngs_modulus", 0.0, "youngs_modulus must be > 0"),
        ("youngs_modulus", math.nan, "youngs_modulus must be finite"),
        ("poisson_ratio", 0.5, r"poisson_ratio must lie in \(-1, 0.5\)"),
        ("poisson_ratio", -1.0, r"poisson_ratio must lie in \(-1, 0.5\)"),
        ("conductivity", -1.0, "conductivity must be > 0"),
        ("expansion", math.inf, "expansion must be finite"),
        ("expansion", 1.0, r"material m: expansion must lie in \[-0.001, 0.001\] 1/K, got 1.0"),
        ("expansion", -2e-3, r"expansion must lie in \[-0.001, 0.001\] 1/K"),
        ("density", 0.0, "density must be > 0"),
        ("heat_capacity", 0.0, "heat_capacity must be > 0"),
        ("name", "bad name;", "material name"),
        ("youngs_modulus", True, "youngs_modulus must be a real number"),
        ("youngs_modulus", "1e9", "youngs_modulus must be a real number"),
    ],
)
def test_invalid_material_rejected(field, value, message):
    kwargs = dict(name="m", youngs_modulus=1e9, poisson_ratio=0.3, conductivity=1.0, expansion=1e-5)
    kwargs[field] = value
    with pytest.raises(ParameterError, match=message):
        Material(**kwargs)


def test_unknown_material_name():
    with pytest.raises(
        ParameterError, match="unknown material 'steel'; allowed: 304ss, 304ss-alpha-t, 304ss-t"
    ):
        get_material("steel")


def test_material_is_frozen():
    with pytest.raises(AttributeError):
        STAINLESS_304.youngs_modulus = 1.0  # type: ignore[misc]


def _flat(name, value, interpolation="pchip"):
    return PropertyTable(name, (250.0, 1500.0), (value, value), interpolation)


def test_flat_tables_reproduce_the_constant_material_to_1e12():
    # the T-dependent code path (properties inside the PMA iteration, tabulated strain)
    # in its constant-property limit equals the constant-property solver
    s = STAINLESS_304
    flat = dataclasses.replace(
        s,
        name="flat",
        conductivity_table=_flat("k", s.conductivity),
        youngs_modulus_table=_flat("E", s.youngs_modulus),
        poisson_ratio_table=_flat("nu", s.poisson_ratio),
        yield_strength_table=_flat("sy", 215e6),
        thermal_strain_table=PropertyTable(
            "eps", (250.0, 1500.0), (s.expansion * -50.0, s.expansion * 1200.0), "linear"
        ),
    )
    assert flat.temperature_dependent
    for eps in (0.005, 0.05):
        for dt in (40.0, 1000.0):
            a = solve_pma(Chain.uniform(10, 1e-3, s), eps, 300.0, 300.0 + dt)
            b = solve_pma(Chain.uniform(10, 1e-3, flat), eps, 300.0, 300.0 + dt)
            assert b.force_N == pytest.approx(a.force_N, rel=1e-12)
            assert b.heat_W == pytest.approx(a.heat_W, rel=1e-12)
            np.testing.assert_allclose(b.temperatures_K, a.temperatures_K, rtol=1e-12)


def test_304ss_t_equals_the_paper_at_300_K_and_is_monotone():
    m = get_material("304ss-t")
    assert float(m.conductivity_at(300.0)) == pytest.approx(15.0, rel=1e-12)
    assert float(m.youngs_modulus_at(300.0)) == pytest.approx(193e9, rel=1e-12)
    assert float(m.yield_strength_at(300.0)) == pytest.approx(215e6, rel=1e-12)
    t = np.linspace(300.0, 1370.0, 500)
    assert np.all(np.diff(m.conductivity_at(t)) > 0)
    assert np.all(np.diff(m.youngs_modulus_at(t)) < 0)
    assert np.all(np.diff(m.yield_strength_at(t)) <= 0)
    assert np.all(np.diff(m.thermal_strain(t - 300.0, 300.0, 300.0)) > 0)
    # EN 1993-1-2 Eq C.3 shape: k(1000 °C)/k(27 °C) = (14.6 + 12.7)/(14.6 + 0.340995)
    assert float(m.conductivity_at(1273.15)) / 15.0 == pytest.approx(27.3 / 14.940995, rel=1e-9)


def test_tabulated_radius_law_renders_as_an_engine_expression():
    m = STAINLESS_304_T
    text = thermal_radius_expression(
        "r0", "unused", "T", "300.0", strain_table=m.thermal_strain_table
    )
    for t in (300.0, 333.3, 650.0, 1000.0, 1299.9, 1400.0):
        value = eval(text.replace(">", " > "), {"r0": 1e-3, "T": t})
        expect = float(material_radius(m, 1e-3, t - 300.0, 300.0, 300.0))
        assert value == pytest.approx(expect, rel=1e-14, abs=1e-18)
    assert thermal_radius_expression("r0", "a", "T", "300.0") == "r0*(1.0+a*(T-300.0))"


def test_property_table_validates_and_refuses_to_extrapolate():
    with pytest.raises(ParameterError, match="strictly increasing"):
        PropertyTable("k", (300.0, 300.0), (1.0, 2.0))
    with pytest.raises(ParameterError, match="equal length"):
        PropertyTable("k", (300.0, 400.0), (1.0,))
    with pytest.raises(ParameterError, match="unknown interpolation"):
        PropertyTable("k", (300.0, 400.0), (1.0, 2.0), "cubic")
    table = PropertyTable("k", (300.0, 400.0), (1.0, 2.0))
    with pytest.raises(ParameterError, match=r"must lie in \[300, 400\] K"):
        table(401.0)
    with pytest.raises(ParameterError, match="conductivity_table values"):
        dataclasses.replace(
            STAINLESS_304, conductivity_table=PropertyTable("k", (1.0, 2.0), (0.0, 1.0))
        )
    with pytest.raises(ParameterError, match="linear interpolation"):
        dataclasses.replace(STAINLESS_304, thermal_strain_table=table)
    with pytest.raises(ParameterError, match="yield_strength must be > 0"):
        dataclasses.replace(STAINLESS_304, yield_strength=0.0)


def test_loads_outside_the_tables_are_refused():
    with pytest.raises(ParameterError, match="t_hot must lie in"):
        solve_pma(Chain.uniform(3, 1e-3, STAINLESS_304_T), 0.01, 300.0, 1500.0)
