import pytest

from analysis.models.solve import solve_model
from analysis.readings import ALTERNATIVES, DEFAULT_READINGS, Readings
from analysis.validation import ParameterError


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("conductance", "fourier"),
        ("wall", "soft"),
        ("packing_fraction", "dense"),
        ("modulus", "lambda"),
        ("eq18_temperature", "mean"),
        ("alpha_tilde", "eq24"),
        ("continuum_length", "final"),
    ],
)
def test_unknown_reading_rejected(field, value):
    with pytest.raises(ParameterError, match=f"unknown {field} '{value}'"):
        Readings(**{field: value})


def test_coordination_must_be_positive():
    with pytest.raises(ParameterError, match="coordination must be > 0"):
        Readings(coordination=0.0)


@pytest.mark.parametrize(("field", "value"), ALTERNATIVES)
def test_every_alternative_moves_some_model(field, value):
    # the arithmetic mean equals the harmonic one for equal conductivities: it shows only
    # against a wall of another conductivity
    base = DEFAULT_READINGS.with_(wall="rigid") if value == "arithmetic" else DEFAULT_READINGS
    alt = base.with_(**{field: value})
    moved = False
    for model in ("pma", "cma", "icma"):
        a = solve_model(model, 0.005, 300.0, 1300.0, readings=base)
        b = solve_model(model, 0.005, 300.0, 1300.0, readings=alt)
        moved |= abs(b.force_N / a.force_N - 1) > 1e-8 or abs(b.heat_W / a.heat_W - 1) > 1e-8
    assert moved, f"{field}={value} changes nothing"


def test_eq8_printed_quarters_the_heat_of_a_uniform_chain():
    a = solve_model("pma", 0.005, 300.0, 1300.0)
    b = solve_model("pma", 0.005, 300.0, 1300.0, readings=Readings(conductance="eq8-printed"))
    assert b.heat_W == pytest.approx(a.heat_W / 4, rel=1e-12)
    assert b.force_N == pytest.approx(a.force_N, rel=1e-12)


def test_compacted_packing_fraction_scales_cma_stress():
    a = solve_model("cma", 0.05, 300.0, 300.0)
    b = solve_model("cma", 0.05, 300.0, 300.0, readings=Readings(packing_fraction="compacted"))
    assert b.stress_Pa / a.stress_Pa == pytest.approx(1 / 0.95**2)
