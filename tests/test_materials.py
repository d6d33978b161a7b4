import math

import pytest

from analysis.materials import STAINLESS_304, Material, get_material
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
    with pytest.raises(ParameterError, match="unknown material 'steel'; allowed: 304ss"):
        get_material("steel")


def test_material_is_frozen():
    with pytest.raises(AttributeError):
        STAINLESS_304.youngs_modulus = 1.0  # type: ignore[misc]
